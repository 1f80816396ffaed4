"""The shared process helpers (:mod:`rh_lab.processes`) with the test suite's settings:
children run from the working tree, with it and rtctree's stubs (for rtexit) first on
their path."""
import os
import sys

from rh_lab import processes
from rh_lab.processes import NamingService, free_port, port_open, wait_until

__all__ = ["BIN", "REPO", "RTCTREE_STUBS", "NamingService", "Process", "Processes", "child_env",
           "free_port", "port_open", "rtshell", "wait_until"]

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RTCTREE_STUBS = processes.rtctree_stubs()
BIN = os.path.dirname(sys.executable)


def child_env(**extra):
    """Environment for child processes: the working tree first on sys.path, loopback ORBs."""
    return processes.child_env([REPO, RTCTREE_STUBS], **extra)


class Process(processes.Process):
    """A child process of the working tree."""

    def __init__(self, argv, env=None, cwd=None, **kwargs):
        super().__init__(argv, env=env or child_env(), cwd=cwd or REPO, **kwargs)


class Processes(processes.Processes):
    """Child processes of the working tree, stopped together (stop_all)."""

    def __init__(self):
        super().__init__(env=child_env(), cwd=REPO)


def rtshell(command, *args, timeout=60, check=True):
    """Run an rtshell command (a real client nobody here wrote); its CompletedProcess."""
    return processes.rtshell(command, *args, timeout=timeout, check=check, env=child_env(),
                             cwd=REPO)

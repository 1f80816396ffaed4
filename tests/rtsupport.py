"""Real processes for integration tests: omniNames on a free loopback port, component
processes, rtshell commands. Everything binds 127.0.0.1 and is ended by PID."""
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

import jeteve_omniorb
import rtctree

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OMNINAMES = os.path.join(os.path.dirname(jeteve_omniorb.__file__), "bin", "omniNames")
RTCTREE_STUBS = os.path.join(os.path.dirname(rtctree.__file__), "rtc")
BIN = os.path.dirname(sys.executable)


def free_port():
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def wait_until(predicate, timeout=10.0, interval=0.02, what="condition"):
    """Poll predicate() until it returns a truthy value; AssertionError after timeout s."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError("timed out after %.1f s waiting for %s" % (timeout, what))
        time.sleep(interval)


def port_open(port, host="127.0.0.1"):
    try:
        with socket.create_connection((host, port), timeout=0.2):
            return True
    except OSError:
        return False


def child_env(**extra):
    """Environment for child processes: the working tree first on sys.path, loopback ORBs."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [REPO, RTCTREE_STUBS] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["RTCTREE_ORB_ARGS"] = "-ORBendPoint;giop:tcp:127.0.0.1:"
    env["PYTHONUNBUFFERED"] = "1"
    env.update({k: str(v) for k, v in extra.items()})
    return env


class Process:
    """A child process in its own process group, output captured to a file."""

    def __init__(self, argv, env=None, cwd=None, name="proc"):
        self.argv = list(argv)
        self.log = tempfile.NamedTemporaryFile(prefix=name + "-", suffix=".log", delete=False)
        self.popen = subprocess.Popen(self.argv, stdout=self.log, stderr=subprocess.STDOUT,
                                      stdin=subprocess.DEVNULL, env=env or child_env(),
                                      cwd=cwd or REPO, start_new_session=True)

    @property
    def pid(self):
        return self.popen.pid

    def output(self):
        with open(self.log.name, encoding="utf-8", errors="replace") as f:
            return f.read()

    def alive(self):
        return self.popen.poll() is None

    def stop(self, sig=signal.SIGTERM, timeout=10.0):
        """Signal our process group (the PID we started), then SIGKILL it if it lingers."""
        if self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, sig)
            except ProcessLookupError:
                pass
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.popen.pid, signal.SIGKILL)
                self.popen.wait(timeout)
        self.log.close()
        return self.popen.returncode


class Processes:
    """Starts child processes and stops them all, newest first, by their PIDs."""

    def __init__(self):
        self._started = []

    def start(self, argv, **kwargs):
        proc = Process(argv, **kwargs)
        self._started.append(proc)
        return proc

    def stop_all(self):
        while self._started:
            self._started.pop().stop()


class NamingService:
    """omniNames (the real binary, not its Python wrapper) on a free loopback port."""

    def __init__(self, port=None):
        self.port = port or free_port()
        self.logdir = tempfile.mkdtemp(prefix="omninames-")
        self.process = None

    def start(self):
        self.process = Process([OMNINAMES, "-start", str(self.port), "-logdir", self.logdir,
                                "-ORBendPoint", "giop:tcp:127.0.0.1:%d" % self.port],
                               name="omniNames")
        wait_until(lambda: port_open(self.port) or not self.process.alive(), 10,
                   what="omniNames on port %d" % self.port)
        if not self.process.alive():
            raise RuntimeError("omniNames failed:\n" + self.process.output())
        return self

    @property
    def address(self):
        return "127.0.0.1:%d" % self.port

    def stop(self):
        if self.process:
            self.process.stop()


def rtshell(command, *args, timeout=60, check=True):
    """Run an rtshell command (a real client nobody here wrote); return CompletedProcess."""
    result = subprocess.run([os.path.join(BIN, command)] + [str(a) for a in args],
                            capture_output=True, text=True, env=child_env(), cwd=REPO,
                            timeout=timeout)
    if check and result.returncode != 0:
        raise AssertionError("%s %s failed (%d):\n%s%s" % (
            command, " ".join(map(str, args)), result.returncode, result.stdout, result.stderr))
    return result

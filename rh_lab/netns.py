"""Several "hosts" on one Linux machine: network namespaces on a private bridge.

Each host is a namespace with its loopback and one veth to a bridge of its own, an
address from 198.18.0.0/24 (the range reserved for benchmarking networks) and no route
out; the bridge has no address, so the machine's own network and the namespaces never
meet. Names carry this process's id and a counter, so runs in parallel do not collide,
and :meth:`Lab.close` removes everything it made (processes first, by PID).

Needs root (or CAP_NET_ADMIN and CAP_SYS_ADMIN) and the ``ip`` command:

    with Lab(["a", "b"]) as lab:
        naming = lab["a"].start(["omniNames", ...], "/tmp/ns.log")
        lab["b"].link_down(); ...; lab["b"].link_up()

Used by the multi-host tests and by ``bench --netns``.
"""
from __future__ import annotations

import itertools
import os
import shutil
import subprocess

from rh_lab.processes import Process

SUBNET = "198.18.0.0/24"
PREFIX_LEN = 24
CONTROLLER = "198.18.0.254"
_labs = itertools.count()


class NetnsError(RuntimeError):
    """A namespace, bridge or veth could not be made (why: ip's own message)."""


def ip(*args, check=True):
    """Run ``ip ARGS``; its stdout. NetnsError with ip's message when it fails."""
    binary = shutil.which("ip")
    if binary is None:
        raise NetnsError("the ip command (iproute2) is not installed")
    result = subprocess.run([binary] + list(args), capture_output=True, text=True, timeout=30)
    if check and result.returncode:
        raise NetnsError("ip %s: %s" % (" ".join(args), (result.stderr or result.stdout).strip()))
    return result.stdout


def address(index):
    """The address of the host number ``index`` (0 -> 198.18.0.1)."""
    if not 0 <= index < 253:
        raise ValueError("at most 253 hosts on the lab's /24")
    return "198.18.0.%d" % (index + 1)


class Host:
    """One namespace: its address, the processes started in it, its link to the bridge."""

    def __init__(self, lab, name, index):
        self.name = name
        self.address = address(index)
        self.namespace = "rh%s-%s" % (lab.tag, name)
        self.veth = "rh%s%d" % (lab.tag, index)          # the bridge's end of the link
        self.children = []

    def command(self, argv):
        """``argv`` run inside this host's namespace."""
        return ["ip", "netns", "exec", self.namespace] + [str(a) for a in argv]

    def start(self, argv, log_path, env=None, cwd=None, append=False):
        """Start a process in this host (its own process group, output to ``log_path``);
        the Process, stopped with the host or by :meth:`Lab.close`."""
        child = Process(self.command(argv), env=env, cwd=cwd, log_path=log_path,
                        append=append)
        self.children.append(child)
        return child

    def run(self, argv, env=None, cwd=None, timeout=60):
        """Run a command in this host to its end; the CompletedProcess (text output)."""
        return subprocess.run(self.command(argv), capture_output=True, text=True, env=env,
                              cwd=cwd, timeout=timeout, stdin=subprocess.DEVNULL)

    def link_down(self):
        """Cut the host's cable: its interface keeps its address, nothing gets through."""
        ip("link", "set", self.veth, "down")

    def link_up(self):
        ip("link", "set", self.veth, "up")

    def kill(self):
        """Kill every process of the host at once (SIGKILL, as a power cut would); the
        killed Processes, for :meth:`restart`."""
        killed = [child for child in self.children if child.alive()]
        for child in killed:
            child.kill()
        self.children = [child for child in self.children if child not in killed]
        return killed

    def restart(self, children):
        """Start the given (killed) processes again, with the same command, log
        (appended), environment and directory; the new Processes."""
        prefix = len(self.command([]))
        return [self.start(child.argv[prefix:], child.log_path, env=child.env, cwd=child.cwd,
                           append=True) for child in children]

    def stop(self):
        """Stop the host's processes, newest first (SIGTERM, then SIGKILL)."""
        while self.children:
            self.children.pop().stop()


class Lab:
    """Hosts named ``names`` (addresses 198.18.0.1, .2, ... in that order) on a private
    bridge. Use as a context manager, or call :meth:`close` (also after a failed start).

    ``controller``: the bridge gets :data:`CONTROLLER`, so that this process (in the
    machine's own namespace) can call the hosts directly, as the bench's control client
    does; the hosts still have no route beyond their /24."""

    def __init__(self, names, controller=False):
        self.controller = controller
        self.tag = "%dx%d" % (os.getpid(), next(_labs))
        self.bridge = "rhb%s" % self.tag
        self.hosts = {name: Host(self, name, i) for i, name in enumerate(names)}
        self._made = []   # (kind, name) of what exists, for close()

    def __getitem__(self, name):
        return self.hosts[name]

    def create(self):
        ip("link", "add", self.bridge, "type", "bridge")
        self._made.append(("link", self.bridge))
        if self.controller:
            ip("addr", "add", "%s/%d" % (CONTROLLER, PREFIX_LEN), "dev", self.bridge)
        ip("link", "set", self.bridge, "up")
        for host in self.hosts.values():
            ip("netns", "add", host.namespace)
            self._made.append(("netns", host.namespace))
            peer = host.veth + "p"
            ip("link", "add", host.veth, "type", "veth", "peer", "name", peer)
            self._made.append(("link", host.veth))
            ip("link", "set", host.veth, "master", self.bridge)
            ip("link", "set", peer, "netns", host.namespace)
            inside = ["-n", host.namespace]
            ip(*inside, "link", "set", peer, "name", "eth0")
            ip(*inside, "addr", "add", "%s/%d" % (host.address, PREFIX_LEN), "dev", "eth0")
            ip(*inside, "link", "set", "eth0", "up")
            ip(*inside, "link", "set", "lo", "up")
            ip("link", "set", host.veth, "up")
        return self

    def close(self):
        """Stop every process, then remove the veths, namespaces and bridge (each at
        most once; what is already gone is not an error)."""
        for host in self.hosts.values():
            host.stop()
        while self._made:
            kind, name = self._made.pop()
            if kind == "netns":
                ip("netns", "delete", name, check=False)
            else:
                ip("link", "delete", name, check=False)

    def remaining(self):
        """The namespaces and links of this lab that exist now (none after close())."""
        names = set(ip("netns", "list", check=False).split())
        links = {line.split(":")[1].strip().split("@")[0]
                 for line in ip("-o", "link", "show", check=False).splitlines()}
        ours = {self.bridge} | {h.veth for h in self.hosts.values()}
        return sorted((names & {h.namespace for h in self.hosts.values()}) | (links & ours))

    def __enter__(self):
        try:
            return self.create()
        except BaseException:
            self.close()
            raise

    def __exit__(self, *exc):
        self.close()


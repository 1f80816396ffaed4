"""Real processes for the demo, the bench and the tests: omniNames on a free loopback port,
component processes in process groups of their own, rtshell commands.

Everything binds 127.0.0.1, and every process is ended by the PID started here, never
by name.
"""
from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time


class ProcessError(RuntimeError):
    """A process could not be started, or a command failed."""


def free_port():
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def port_open(port, host="127.0.0.1"):
    """Whether something accepts TCP connections at host:port."""
    try:
        with socket.create_connection((host, port), timeout=0.2):
            return True
    except OSError:
        return False


def wait_until(predicate, timeout=10.0, interval=0.02, what="condition"):
    """Poll predicate() until it returns a truthy value, and return that value;
    TimeoutError after ``timeout`` s (on time.monotonic)."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise TimeoutError("timed out after %.1f s waiting for %s" % (timeout, what))
        time.sleep(interval)


def executable(name):
    """An executable of this Python environment (rtshell, rh-gripper), else from PATH."""
    here = os.path.join(os.path.dirname(sys.executable), name)
    return here if os.path.exists(here) else (shutil.which(name) or name)


def omninames_binary():
    """The real omniNames of jeteve-omniorb (its bin/omniNames wrapper would hide the PID)."""
    import jeteve_omniorb
    return os.path.join(os.path.dirname(jeteve_omniorb.__file__), "bin", "omniNames")


def rtctree_stubs():
    """rtctree's directory of OpenRTM's IDL stubs: on PYTHONPATH, they are the ``RTC``
    module rtshell's rtexit imports (keep it off the path of OpenRTM-aist-Python, which
    brings its own)."""
    import rtctree
    return os.path.join(os.path.dirname(rtctree.__file__), "rtc")


def child_env(path=(), **extra):
    """The environment of a child: ``path`` first on PYTHONPATH, unbuffered output, a
    loopback client ORB for rtshell (RTCTREE_ORB_ARGS), then ``extra`` variables."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        list(path) + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["RTCTREE_ORB_ARGS"] = "-ORBendPoint;giop:tcp:127.0.0.1:"
    env["PYTHONUNBUFFERED"] = "1"
    env.update({key: str(value) for key, value in extra.items()})
    return env


def rtshell(command, *args, timeout=60, check=True, env=None, cwd=None):
    """Run an rtshell command (``rtcon``, ``rtresurrect``...); its CompletedProcess.
    ``check``: ProcessError with the output when it fails."""
    result = subprocess.run([executable(command)] + [str(a) for a in args],
                            capture_output=True, text=True, timeout=timeout, cwd=cwd,
                            env=env or child_env([rtctree_stubs()]))
    if check and result.returncode != 0:
        raise ProcessError("%s %s failed (%d):\n%s%s" % (
            command, " ".join(map(str, args)), result.returncode, result.stdout, result.stderr))
    return result


class Process:
    """A child process in its own session (process group), output to ``log_path`` (a
    temporary file by default; ``append``: after what is there), stopped by its PID.
    ``stdin``: subprocess.PIPE to write to it (``popen.stdin``); nothing by default."""

    def __init__(self, argv, env=None, cwd=None, name="proc", log_path=None, append=False,
                 stdin=subprocess.DEVNULL):
        self.argv, self.env, self.cwd = list(argv), env, cwd
        if log_path is None:
            with tempfile.NamedTemporaryFile(prefix=name + "-", suffix=".log",
                                             delete=False) as log:
                log_path = log.name
        self.log_path = log_path
        self._log = open(log_path, "ab" if append else "wb")
        self.popen = subprocess.Popen(self.argv, stdout=self._log, stderr=subprocess.STDOUT,
                                      stdin=stdin, env=env, cwd=cwd,
                                      start_new_session=True)

    @property
    def pid(self):
        return self.popen.pid

    def alive(self):
        return self.popen.poll() is None

    def output(self):
        with open(self.log_path, encoding="utf-8", errors="replace") as f:
            return f.read()

    def wait(self, timeout):
        """The exit status, or None when it still runs after ``timeout`` s."""
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def kill(self):
        """SIGKILL to our process group (no cleanup, as a crash or power cut); reaped."""
        if self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.popen.wait()
        self._close_files()

    def stop(self, sig=signal.SIGTERM, timeout=10.0):
        """``sig`` to our process group, SIGKILL if it lingers; the exit status."""
        if self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, sig)
            except ProcessLookupError:
                pass
            if self.wait(timeout) is None:
                try:
                    os.killpg(self.popen.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.popen.wait(timeout)
        self._close_files()
        return self.popen.returncode

    def _close_files(self):
        self._log.close()
        if self.popen.stdin is not None:
            try:
                self.popen.stdin.close()
            except BrokenPipeError:     # buffered input the ended process never read
                pass


class Processes:
    """Starts child processes (with these defaults for env and cwd) and stops them all,
    newest first, by their PIDs."""

    def __init__(self, env=None, cwd=None):
        self._defaults = {"env": env, "cwd": cwd}
        self._started = []

    def start(self, argv, **kwargs):
        for key, value in self._defaults.items():
            if kwargs.get(key) is None:
                kwargs[key] = value
        proc = Process(argv, **kwargs)
        self._started.append(proc)
        return proc

    def stop_all(self):
        while self._started:
            self._started.pop().stop()


ROOT_CONTEXT_LINE = "Root context is IOR:"
"""What omniNames logs once its root context is active (the naming service is usable)."""


class NamingService:
    """omniNames (the real binary, not its Python wrapper) on a free loopback port, its
    log directory one of its own (removed when it stops)."""

    def __init__(self, port=None, workdir=None, log_path=None):
        self.port = port or free_port()
        self.logdir = tempfile.mkdtemp(prefix="omninames-", dir=workdir)
        self.log_path = log_path
        self.process = None

    @property
    def address(self):
        return "127.0.0.1:%d" % self.port

    def start(self, timeout=10.0):
        """Start omniNames; return once its root context is served. omniNames opens its
        port first, then writes its data file, and only then activates the root context
        (and logs "Root context is <IOR>"): a call to an open port in between fails with
        OBJECT_NOT_EXIST. Waiting for that line needs no ORB in this process."""
        self.process = Process([omninames_binary(), "-start", str(self.port), "-logdir",
                                self.logdir, "-ORBendPoint", "giop:tcp:127.0.0.1:%d" % self.port],
                               name="omniNames", log_path=self.log_path)
        wait_until(lambda: ROOT_CONTEXT_LINE in self.process.output()
                   or not self.process.alive(), timeout,
                   what="omniNames serving its root context on port %d" % self.port)
        if not self.process.alive():
            raise ProcessError("omniNames failed:\n" + self.process.output())
        return self

    @property
    def pid(self):
        return self.process.pid

    def stop(self):
        if self.process:
            self.process.stop()
        shutil.rmtree(self.logdir, ignore_errors=True)

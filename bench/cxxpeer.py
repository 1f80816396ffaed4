"""The C++ OpenRTM-aist programs (``bench/cxx``): where their build is, and the peer's
recordings.

The peer (``bench/cxx/bench_peer.cpp``) is the same component as :mod:`bench.peer`, on
OpenRTM-aist C++ 1.2 or 2.x, built by ``bench/cxx/build.sh`` against an OpenRTM installed by
the user (nothing of OpenRTM is in this repository). It is opt-in: ``python -m bench
--peer cxx``; without a build the bench says how to make one.

Beside the peer are the C++ side of the put floor and a C++ consumer of com_tool_ctrl
(``bench/cxx/tool_client.cpp``, for tests/test_cxx_service_client.py).

``RH_BENCH_CXX_PEER`` names another build of the peer's executable; the other programs
are looked for beside it.
"""
import os

import numpy as np

from bench.procs import REPO

BUILD_DIR = os.path.join(REPO, "bench", "cxx", "build")
ENV_KEY = "RH_BENCH_CXX_PEER"
MAGIC = b"RHBPEER1"
_NAME_BYTES = 32


def executable():
    """The peer's executable: ``$RH_BENCH_CXX_PEER`` or the build directory's."""
    return os.environ.get(ENV_KEY) or os.path.join(BUILD_DIR, "bench-peer-cxx")


def floor_executable():
    """bench/cxx/floor.cpp's executable, beside the peer's."""
    return os.path.join(os.path.dirname(executable()), "bench-floor-cxx")


def tool_client_executable():
    """bench/cxx/tool_client.cpp's executable (a C++ consumer of com_tool_ctrl, for the
    interop tests), beside the peer's."""
    return os.path.join(os.path.dirname(executable()), "bench-tool-client-cxx")


def missing_reason(*programs):
    """Why the C++ programs (default: the peer and the floor's side) cannot run (a
    sentence for the user), or None when they can."""
    for path in programs or (executable(), floor_executable()):
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            break
    else:
        return None
    return ("bench/cxx's C++ OpenRTM-aist programs are not built (no executable %s): build "
            "them with bench/cxx/build.sh [OPENRTM_PREFIX] against an OpenRTM-aist C++ 1.2 "
            "or 2.x installation (default prefix /opt/openrtm-cxx; docs/benchmarks.md)" % path)


def describe():
    """What the build says of itself (build.sh writes it beside the executable)."""
    info = {"executable": executable()}
    path = os.path.join(os.path.dirname(executable()), "build-info.txt")
    try:
        with open(path, encoding="utf-8") as f:
            for line in f:
                key, sep, value = line.partition("=")
                if sep:
                    info[key.strip()] = value.strip()
    except OSError:
        pass
    return info


def argv(conf, out, jointnum):
    """The command line of one peer process."""
    return [executable(), "--out", out, "--jointnum", str(jointnum), "-f", conf]


def load(path):
    """{name: int64 array} of a recordings file the C++ peer wrote (the keys of
    :func:`bench.peer.BenchPeer.arrays` and ``bad``); ValueError if it is not one."""
    with open(path, "rb") as f:
        data = f.read()
    if not data.startswith(MAGIC):
        raise ValueError("%s: not a recordings file of the C++ peer" % path)
    out, pos = {}, len(MAGIC)
    while pos < len(data):
        name = data[pos:pos + _NAME_BYTES].rstrip(b"\0").decode("ascii")
        count = int(np.frombuffer(data, "<i8", 1, pos + _NAME_BYTES)[0])
        pos += _NAME_BYTES + 8
        if count < 0 or pos + 8 * count > len(data):
            raise ValueError("%s: array %s is cut short" % (path, name))
        out[name] = np.frombuffer(data, "<i8", count, pos).copy()
        pos += 8 * count
    return out

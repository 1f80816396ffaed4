"""Shared fixtures: a real naming service, cleanup of every process a test starts, the ORBs
of the test process, RTSE's observer stubs; and the tiers (markers ``pure`` and
``integration``, by directory).

Nothing here imports omniORB at collection: the pure tier (tests/pure/) runs without it, so
the helpers that need it (rtsupport, corba_peer, rtse_client, rh_client) are imported in
the fixtures.
"""
import os
import pathlib
import shutil
import signal
import tempfile

import pytest

import hypothesis_profiles  # noqa: F401  (registers the profiles --hypothesis-profile names)

PURE_TIER = pathlib.Path(__file__).resolve().parent / "pure"

# The suite tests the component on the project's runtime, in this process and in every
# child (they inherit it); the opt-in tests run OpenRTM-aist-Python in an interpreter of
# its own (openrtm_mixed.env_for). Left to choose by itself, an OpenRTM_aist installed in
# this venv would be picked, and its own stubs of the OpenRTM IDL would replace rtctree's
# here (remote exceptions then arrive as classes the tests do not catch).
if not os.environ.get("RH_RTM_RUNTIME", "").strip():
    os.environ["RH_RTM_RUNTIME"] = "embedded"


@pytest.hookimpl(tryfirst=True)   # before ``-m`` selects by marker
def pytest_configure(config):
    """Started as a background job of a script (``cmd &``, nohup), the suite inherits SIGINT
    ignored, and so would every process it starts: rh-demo and rh-port would then ignore
    the Ctrl-C that the tests send them. A handled signal is reset to the default at exec,
    so handling it here gives the children OpenRTM's and Python's usual Ctrl-C."""
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def pytest_collection_modifyitems(items):
    """Tests under tests/pure/ are the ``pure`` tier, every other one ``integration``."""
    for item in items:
        pure = item.path.resolve().is_relative_to(PURE_TIER)
        item.add_marker(pytest.mark.pure if pure else pytest.mark.integration)


@pytest.fixture(scope="session", autouse=True)
def unix_socket_directory():
    """omniORB's Unix-domain sockets (rtc.conf publishes ``giop:unix:``) in a directory of
    this session, removed at its end: omniORB reads ``ORBunixTransportDirectory`` from the
    environment, which every child inherits, so the sockets of processes a test kills do
    not pile up in /tmp/omni-$USER."""
    path = tempfile.mkdtemp(prefix="omni-unix-")
    os.environ["ORBunixTransportDirectory"] = path
    yield path
    del os.environ["ORBunixTransportDirectory"]
    shutil.rmtree(path, ignore_errors=True)


@pytest.fixture(scope="session")
def naming_service():
    """One omniNames for the session, on a free loopback port."""
    import rtsupport
    service = rtsupport.NamingService().start()
    yield service
    service.stop()


@pytest.fixture
def start_system(naming_service, tmp_path):
    """``start_system(group, **System options)``: a started rh_lab System of those members
    on the session's naming service, in the test's directory; stopped after the test."""
    from rh_lab import system as rhsystem
    started = []

    def start(group, **options):
        system = rhsystem.System(workdir=str(tmp_path), naming=naming_service.address,
                                 start_naming=False, group=group, **options)
        started.append(system)
        return system.start()
    yield start
    for system in reversed(started):
        system.stop()


@pytest.fixture
def fresh_naming_service():
    """An omniNames of this test's own (for tests that restart or inspect it)."""
    import rtsupport
    service = rtsupport.NamingService().start()
    yield service
    service.stop()


@pytest.fixture
def processes():
    """Start child processes with processes.start(argv, ...); all are stopped at teardown."""
    import rtsupport
    started = rtsupport.Processes()
    yield started
    started.stop_all()


@pytest.fixture(scope="module")
def orb():
    """rh_client's ORB (the one rh-gripper and the system launcher use)."""
    from rh_client.orb import get_orb
    return get_orb()


# ---- the reliability tests: the test process as a plain omniORBpy peer (corba_peer) -------

@pytest.fixture(scope="module")
def client_orb():
    """The test process's ORB for one module, destroyed after the module's processes."""
    import corba_peer
    from rh_client.orb import shutdown_orb
    yield corba_peer.orb()
    shutdown_orb()


@pytest.fixture(scope="module")
def naming(client_orb):
    """An omniNames of the module's own: instance names cannot clash with other modules'."""
    import rtsupport
    service = rtsupport.NamingService().start()
    yield service
    service.stop()


@pytest.fixture(scope="module")
def module_processes(client_orb):
    """Processes that live for the whole module, stopped (by PID) before its ORB goes."""
    import rtsupport
    started = rtsupport.Processes()
    yield started
    started.stop_all()


# ---- the RTSE tests (rtse_client) ------------------------------------------------------------

@pytest.fixture(scope="session")
def observer_stubs(tmp_path_factory):
    """OpenRTM's ComponentObserver (stubs, skeletons), generated once by omniidl."""
    import rtse_client
    return rtse_client.compile_observer_stubs(tmp_path_factory.mktemp("observer-idl"))

"""Shared fixtures: a real naming service and cleanup of every process a test starts."""
import os
import shutil
import tempfile

import pytest

import rtsupport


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
    service = rtsupport.NamingService().start()
    yield service
    service.stop()


@pytest.fixture
def fresh_naming_service():
    """An omniNames of this test's own (for tests that restart or inspect it)."""
    service = rtsupport.NamingService().start()
    yield service
    service.stop()


@pytest.fixture
def processes():
    """Start child processes with processes.start(argv, ...); all are stopped at teardown."""
    started = rtsupport.Processes()
    yield started
    started.stop_all()

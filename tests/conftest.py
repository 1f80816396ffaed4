"""Shared fixtures: a real naming service and cleanup of every process a test starts."""
import pytest

import rtsupport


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

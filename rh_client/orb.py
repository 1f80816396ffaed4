"""The ORB of a client process (rh-gripper, the demo, the bench, the tests): one per
process, on loopback, root POA active; servants of the client (taps) live in its POA."""
from __future__ import annotations

import os
import sys
import threading

import omniORB
from omniORB import CORBA

ORB_ARGS = ["-ORBendPoint", "giop:tcp:127.0.0.1:", "-ORBclientCallTimeOutPeriod", "5000"]

_orb_lock = threading.Lock()
_orb = None


def get_orb(extra_args=()):
    """The process's ORB (created once, loopback endpoint) with its root POA active.

    omniORB has one ORB per process: when other code destroyed it, a new one is made.
    ``extra_args`` (omniORB options, later ones win) count only when it is created.
    """
    global _orb
    with _orb_lock:
        if _orb is None or omniORB.orb is not _orb:
            _orb = CORBA.ORB_init(["rh_client"] + ORB_ARGS + list(extra_args), CORBA.ORB_ID)
            _orb.resolve_initial_references("RootPOA")._get_the_POAManager().activate()
        return _orb


def shutdown_orb():
    """Destroy the ORB get_orb() made (idempotent). Needed before the interpreter exits:
    omniORB aborts the process when its threads outlive it."""
    global _orb
    with _orb_lock:
        if _orb is not None:
            try:
                if omniORB.orb is _orb:
                    _orb.destroy()
            finally:
                _orb = None


def activate(orb, servant):
    """Activate ``servant`` in the root POA; its object reference."""
    poa = orb.resolve_initial_references("RootPOA")
    poa.activate_object(servant)
    return poa.servant_to_reference(servant)


def deactivate(orb, servant):
    """Deactivate ``servant``; one not active (or gone with the ORB) is ignored."""
    try:
        poa = orb.resolve_initial_references("RootPOA")
        poa.deactivate_object(poa.servant_to_id(servant))
    except CORBA.Exception:
        pass


def exit_process(status):
    """End a command: flush stdio and leave without interpreter finalization.

    omniORB can abort the process ("terminate called without an active exception") when
    Python finalizes while a peer's call to one of our servants is still being torn down,
    even after the ORB was destroyed (seen with servants that peers called).
    Call only after every connection was released and the ORB destroyed.
    """
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(status)

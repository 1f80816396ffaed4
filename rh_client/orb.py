"""The ORB of a client process (rh-gripper, the demo, the bench, the tests): one per
process, root POA active; servants of the client (taps) live in its POA. It listens on
and publishes one address: loopback, or the one :func:`endpoint_for` picks for a naming
service on another host."""
from __future__ import annotations

import ipaddress
import os
import socket
import sys
import threading

import omniORB
from omniORB import CORBA

LOOPBACK = "127.0.0.1"
ORB_ARGS = ["-ORBclientCallTimeOutPeriod", "5000"]

_orb_lock = threading.Lock()
_orb = None


def endpoint_for(naming):
    """The address this process's ORB should listen on and publish, for a naming service
    at ``host:port``: 127.0.0.1 when that is on this host's loopback, otherwise the local
    address of the route to it, which is where the naming service's peers can call back
    (a tap's InPort, pushed to by a component on another host). No packet is sent: a UDP
    socket's connect() only picks the route. 127.0.0.1 when there is no route at all
    (then the naming service is unreachable anyway, and says so)."""
    host, _, port = naming.rpartition(":")
    host = (host or naming).strip("[]")
    try:
        infos = socket.getaddrinfo(host, int(port) if port.isdigit() else 2809,
                                   socket.AF_INET, socket.SOCK_DGRAM)
    except (OSError, ValueError):
        return LOOPBACK
    target = infos[0][4]
    if ipaddress.ip_address(target[0]).is_loopback:
        return LOOPBACK
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        try:
            sock.connect(target)
        except OSError:
            return LOOPBACK
        return sock.getsockname()[0]


def get_orb(extra_args=(), endpoint=LOOPBACK):
    """The process's ORB with its root POA active, listening on and publishing
    ``endpoint`` (an address, see :func:`endpoint_for`).

    omniORB has one ORB per process: when other code destroyed it, a new one is made.
    ``extra_args`` (omniORB options, later ones win) and ``endpoint`` count only when it
    is created.
    """
    global _orb
    with _orb_lock:
        if _orb is None or omniORB.orb is not _orb:
            args = ["-ORBendPoint", "giop:tcp:%s:" % endpoint] + ORB_ARGS + list(extra_args)
            _orb = CORBA.ORB_init(["rh_client"] + args, CORBA.ORB_ID)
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


def command_main(run, argv=None, *args):
    """A command's ``main``: ``run(argv, *args)``'s exit status; run as the command itself
    (``argv`` None) the process then ends in :func:`exit_process`."""
    status = run(argv, *args)
    if argv is None:
        exit_process(status)
    return status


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

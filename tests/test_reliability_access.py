"""Who may command motion: CORBA has no login, so whoever reaches a port can close the
gripper. OpenRTM's ``corba.args`` go to omniORB unchanged, so omniORB's own access rules
(``-ORBserverTransportRule``) and the endpoint choice (``corba.endpoints``) decide who can
connect at all. Shown with two loopback addresses: every client here connects from
127.0.0.1 (also when it dials 127.0.0.2), and a raw socket can pick its source address.

The configurations are those of docs/reliability.md: local-only (``localhost``), and the
lab network one, where 127.0.0.2 stands in for the lab subnet."""
import socket
import struct

import pytest
from omniORB import CORBA
from rtctree.rtc import RTC

import gripper_logic as gl
import rtsupport
from rtsupport import free_port, rtshell
from test_reliability_support import (  # noqa: F401  (fixtures)
    WRAPPER, Component, client_orb, naming, resolve, service)

DEFAULT_ARGS = "-ORBclientCallTimeOutPeriod 10000 -ORBinConScanPeriod 0"   # OpenRTM's
LOCAL_ONLY = DEFAULT_ARGS + ' -ORBserverTransportRule "localhost tcp"' \
                            ' -ORBserverTransportRule "* none"'
LAB_STAND_IN = DEFAULT_ARGS + ' -ORBserverTransportRule "localhost tcp"' \
                              ' -ORBserverTransportRule "127.0.0.2/255.255.255.255 tcp"' \
                              ' -ORBserverTransportRule "* none"'
LOCAL_ONLY_WITH_UNIX = DEFAULT_ARGS + ' -ORBserverTransportRule "localhost unix,tcp"' \
                                      ' -ORBserverTransportRule "* none"'
ONLY_127_0_0_2 = DEFAULT_ARGS + ' -ORBserverTransportRule "127.0.0.2/255.255.255.255 tcp"' \
                                ' -ORBserverTransportRule "* none"'


def giop_probe(port, source, host="127.0.0.1"):
    """Send a GIOP 1.0 LocateRequest from ``source`` to ``host:port``: "answered" when the
    ORB replies (a LocateReply), "refused" when it closes or resets the connection,
    "unreachable" when nothing listens there."""
    with socket.socket() as sock:
        sock.settimeout(5.0)
        sock.bind((source, 0))
        try:
            sock.connect((host, port))
        except ConnectionRefusedError:
            return "unreachable"
        body = struct.pack("<II", 7, 1) + b"x"      # request id 7, object key "x"
        try:
            sock.sendall(b"GIOP\x01\x00\x01\x03" + struct.pack("<I", len(body)) + body)
            reply = sock.recv(64)
        except ConnectionResetError:
            return "refused"
    if not reply:
        return "refused"
    assert reply[:4] == b"GIOP" and reply[7] == 4, reply   # a LocateReply
    assert struct.unpack("<I", reply[12:16])[0] == 7
    return "answered"


def _start(processes, naming, tmp_path, args, endpoint_host="127.0.0.1", unix=False):
    port = free_port()
    endpoints = "%s:%d" % (endpoint_host, port) + (", giop:unix:" if unix else "")
    comp = Component(processes, tmp_path, naming, WRAPPER, wait=False, extra=[
        "corba.endpoints: %s" % endpoints, "corba.args: %s" % args])
    comp.wait_for(r"RH_HandCtrlWrapper0 registered as")   # its client side is not restricted
    comp.orb_port = port
    return comp


def _can_command(comp):
    """Whether an ordinary omniORBpy client (source 127.0.0.1) reaches the component and
    its service; "refused" with the CORBA exception's name otherwise."""
    try:
        comp.lookup()
        assert comp.activate() == RTC.RTC_OK
        conn, svc = service(comp.port("ComRHHandWrap"))
        try:
            assert svc.get_mode() == gl.Mode.STANDBY
        finally:
            conn.close()
            comp.deactivate()
        return "answered"
    except (CORBA.COMM_FAILURE, CORBA.TRANSIENT) as err:
        return "refused: %s" % type(err).__name__


def test_corba_args_reach_the_orb():
    from rtmlite.managerconfig import orb_args
    from rtmlite.properties import Properties
    conf = Properties()
    conf.setProperty("corba.args", LOCAL_ONLY)
    conf.setProperty("corba.endpoints", "127.0.0.1:")
    conf.setProperty("corba.endpoint", "")
    args = orb_args(conf)
    assert args[-2:] == ["-ORBendPoint", "giop:tcp:127.0.0.1:"]
    assert args[:-2] == ["-ORBclientCallTimeOutPeriod", "10000", "-ORBinConScanPeriod", "0",
                         "-ORBserverTransportRule", "localhost tcp",
                         "-ORBserverTransportRule", "* none"]


@pytest.mark.parametrize("args, from_1, from_2, client", [
    (DEFAULT_ARGS, "answered", "answered", "answered"),          # no rule: anyone
    (LOCAL_ONLY, "answered", "refused", "answered"),             # this machine only
    (LAB_STAND_IN, "answered", "answered", "answered"),          # + the "lab" address
    (ONLY_127_0_0_2, "refused", "answered", "refused: COMM_FAILURE"),   # not us
], ids=["no-rule", "local-only", "lab", "only-127.0.0.2"])
def test_server_transport_rules_decide_who_may_connect(processes, naming, tmp_path, args,
                                                       from_1, from_2, client):
    comp = _start(processes, naming, tmp_path, args)
    assert giop_probe(comp.orb_port, "127.0.0.1") == from_1
    assert giop_probe(comp.orb_port, "127.0.0.2") == from_2
    assert _can_command(comp) == client
    refused = client != "answered"
    result = rtshell("rtcat", comp.path(), check=False, timeout=60)
    assert (result.returncode != 0) == refused, (result.stdout, result.stderr)
    assert comp.process.alive() and "Traceback" not in comp.output()


@pytest.mark.parametrize("args, client", [
    (LOCAL_ONLY_WITH_UNIX, "answered"),
    (LOCAL_ONLY, "refused: COMM_FAILURE"),     # the rule must name unix as well
], ids=["unix-and-tcp-rule", "tcp-only-rule"])
def test_local_only_with_the_unix_endpoint_of_the_projects_rtc_conf(processes, naming, tmp_path,
                                                                    args, client):
    """The project's rtc.conf publishes giop:unix: too, which omniORB clients on this host
    (this one, rtshell) choose: a local-only rule has to admit unix, and TCP from another
    address stays refused."""
    comp = _start(processes, naming, tmp_path, args, unix=True)
    assert giop_probe(comp.orb_port, "127.0.0.1") == "answered"
    assert giop_probe(comp.orb_port, "127.0.0.2") == "refused"
    assert _can_command(comp) == client
    result = rtshell("rtcat", comp.path(), check=False, timeout=60)
    assert (result.returncode == 0) == (client == "answered"), (result.stdout, result.stderr)
    assert comp.process.alive() and "Traceback" not in comp.output()


def test_the_endpoint_decides_where_it_listens(processes, naming, tmp_path):
    """Bound to 127.0.0.1, nothing answers at another address of the machine."""
    comp = _start(processes, naming, tmp_path, DEFAULT_ARGS)
    assert giop_probe(comp.orb_port, "127.0.0.2", host="127.0.0.2") == "unreachable"
    assert giop_probe(comp.orb_port, "127.0.0.2", host="127.0.0.1") == "answered"
    with pytest.raises(ConnectionRefusedError):
        socket.create_connection(("127.0.0.2", comp.orb_port), timeout=5.0).close()
    assert resolve(naming.address, comp.instance) is not None
    rtsupport.wait_until(lambda: _can_command(comp) == "answered", 5.0, what="the service")

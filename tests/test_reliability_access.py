"""Who may command motion: CORBA has no login, so whoever reaches a port can close the
gripper. OpenRTM's ``corba.args`` go to omniORB unchanged, so omniORB's own access rules
(``-ORBserverTransportRule``) and the endpoint choice (``corba.endpoints``) decide who can
connect at all. Shown with two loopback addresses: every client here connects from
127.0.0.1 (also when it dials 127.0.0.2), and a raw socket can pick its source address.

The configurations are those of docs/reliability.md: local-only (``localhost``), and the
lab network one, where 127.0.0.2 stands in for the lab subnet."""
import os
import re
import socket
import struct
import subprocess
import sys

import pytest
from omniORB import CORBA
from rtctree.rtc import RTC

import gripper_logic as gl
import rtsupport
from corba_peer import WRAPPER, Component, orb, resolve, service
from rh_lab import rtcconf
from rh_lab.processes import omninames_binary
from rtsupport import free_port, rtshell

CATIOR = os.path.join(os.path.dirname(omninames_binary()), "catior")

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
    """A GIOP LocateRequest from ``source`` to ``host:port`` (see _locate); "unreachable"
    when nothing listens there."""
    with socket.socket() as sock:
        sock.settimeout(5.0)
        sock.bind((source, 0))
        try:
            sock.connect((host, port))
        except ConnectionRefusedError:
            return "unreachable"
        return _locate(sock)


def unix_probe(path):
    """A GIOP LocateRequest on the Unix-domain socket ``path`` (see _locate)."""
    with socket.socket(socket.AF_UNIX) as sock:
        sock.settimeout(5.0)
        sock.connect(path)
        return _locate(sock)


def _locate(sock):
    """Send a GIOP 1.0 LocateRequest on a connected socket: "answered" when the ORB replies
    (a LocateReply), "refused" when it closes or resets the connection (before or after
    the request got through)."""
    body = struct.pack("<II", 7, 1) + b"x"      # request id 7, object key "x"
    try:
        sock.sendall(b"GIOP\x01\x00\x01\x03" + struct.pack("<I", len(body)) + body)
        reply = sock.recv(64)
    except (ConnectionResetError, BrokenPipeError):
        return "refused"
    if not reply:
        return "refused"
    assert reply[:4] == b"GIOP" and reply[7] == 4, reply   # a LocateReply
    assert struct.unpack("<I", reply[12:16])[0] == 7
    return "answered"


def _start(processes, naming, tmp_path, args, endpoint_host="127.0.0.1", unix_directory=None):
    """The wrapper with these ORB args; ``unix_directory``: also rtc.conf's ``giop:unix:``
    endpoint, its socket in that directory (ORBunixTransportDirectory)."""
    port = free_port()
    if unix_directory:
        args += " " + rtcconf.UNIX_ENDPOINT_ARGS
    env = {"ORBunixTransportDirectory": unix_directory} if unix_directory else None
    comp = Component(processes, tmp_path, naming, WRAPPER, wait=False, env=env, extra=[
        "corba.endpoints: %s:%d" % (endpoint_host, port), "corba.args: %s" % args])
    comp.wait_for(r"RH_HandCtrlWrapper0 registered as")   # its client side is not restricted
    comp.orb_port = port
    return comp


def _published_unix_socket(comp):
    """The Unix-domain address in the component's IOR (omniORB's TAG_OMNIORB_UNIX_TRANS,
    read by omniORB's catior): (host name, socket path)."""
    ior = orb().object_to_string(resolve(comp.naming.address, comp.instance))
    listing = subprocess.run([CATIOR, ior], capture_output=True, text=True, timeout=30,
                             check=True).stdout
    match = re.search(r"TAG_OMNIORB_UNIX_TRANS (\S+) (\S+)", listing)
    assert match, listing
    return match.group(1), match.group(2)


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


FRESH_CLIENT = """
import sys
from omniORB import CORBA
from rtctree.rtc import RTC
orb = CORBA.ORB_init(["fresh-client"], CORBA.ORB_ID)
try:
    orb.string_to_object(sys.argv[1])._narrow(RTC.RTObject).get_owned_contexts()
except CORBA.SystemException as err:
    sys.exit("refused: %s" % type(err).__name__)
print("answered")
"""


def _fresh_client(comp, rule):
    """One call on the component from a new omniORBpy process whose clientTransportRule
    is ``rule`` (omniORB reads ``ORBclientTransportRule`` from the environment; omniORB's
    default is ``* unix,ssl,tcp``): "answered" or "refused: <exception>"."""
    ior = orb().object_to_string(resolve(comp.naming.address, comp.instance))
    result = subprocess.run([sys.executable, "-c", FRESH_CLIENT, ior], capture_output=True,
                            text=True, timeout=60, cwd=rtsupport.REPO,
                            env=rtsupport.child_env(ORBclientTransportRule=rule))
    return (result.stdout + result.stderr).strip()


def test_local_only_rule_naming_unix_admits_every_client_on_the_host(
        processes, naming, tmp_path, unix_socket_directory):
    """The project's rtc.conf publishes giop:unix: too. omniORB puts it in the IOR with this
    host's name, and omniORB clients with the same host name try it first: with
    ``"localhost unix,tcp"`` both transports are admitted, so every client gets through;
    TCP from another address stays refused."""
    comp = _start(processes, naming, tmp_path, LOCAL_ONLY_WITH_UNIX,
                  unix_directory=unix_socket_directory)
    host, path = _published_unix_socket(comp)
    assert host == socket.gethostname()
    assert unix_probe(path) == "answered"
    assert giop_probe(comp.orb_port, "127.0.0.1") == "answered"
    assert giop_probe(comp.orb_port, "127.0.0.2") == "refused"
    assert _can_command(comp) == "answered"
    assert _fresh_client(comp, "* unix") == "answered"
    assert _fresh_client(comp, "* tcp") == "answered"
    result = rtshell("rtcat", comp.path(), check=False, timeout=60)
    assert result.returncode == 0, (result.stdout, result.stderr)
    assert comp.process.alive() and "Traceback" not in comp.output()


def test_tcp_only_rule_with_the_unix_endpoint_refuses_unix_and_so_fails_at_random(
        processes, naming, tmp_path, unix_socket_directory, monkeypatch):
    """With ``"localhost tcp"`` alone, omniORB accepts each Unix-domain connection and
    then closes it unanswered. A default omniORB client on this host tries the Unix
    address first; if its request is out before the close, the call fails with
    COMM_FAILURE (completion MAYBE: omniORB does not resend it); if the close comes
    first, the send fails (completion NO) and omniORB resends the call over TCP, which is
    answered. Which one comes first is timing, and each new connection starts from the
    Unix address again. Only what does not depend on it is asserted exactly."""
    comp = _start(processes, naming, tmp_path, LOCAL_ONLY, unix_directory=unix_socket_directory)
    host, path = _published_unix_socket(comp)
    assert host == socket.gethostname()
    assert unix_probe(path) == "refused"
    assert giop_probe(comp.orb_port, "127.0.0.1") == "answered"
    assert giop_probe(comp.orb_port, "127.0.0.2") == "refused"
    assert _fresh_client(comp, "* unix") == "refused: COMM_FAILURE"
    assert _fresh_client(comp, "* tcp") == "answered"
    monkeypatch.setenv("ORBclientTransportRule", "* tcp")
    result = rtshell("rtcat", comp.path(), check=False, timeout=60)
    assert result.returncode == 0, (result.stdout, result.stderr)
    assert _can_command(comp) in ("answered", "refused: COMM_FAILURE")    # the race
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

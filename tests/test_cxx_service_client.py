"""Opt-in: com_tool_ctrl called from C++ OpenRTM-aist, as a C++ user's component calls it.

The client (bench/cxx/tool_client.cpp, built by hand against OpenRTM-aist C++ 1.2 or 2.x)
holds a consumer of com_tool_ctrl on its CorbaPort; it resolves the component's provider
from the connector profile with OpenRTM's own C++ code. It joins the demo system (the
component, the RH unit and RMRC stand-ins, wired and active) and is connected by rtcon
(the provider's old-form descriptor, matched by instance name) or with RTSystemEditor's
properties (strict, and the explicit mapping to the new-form descriptor). Skipped, with
the reason, when the client is not built."""
import subprocess

import pytest
from rtctree.rtc import RTC

import rtsupport
from bench import cxxpeer, procs
from corba_peer import nv
from rh_client import codes
from rh_client.naming import Naming
from rh_client.ports import find_port
from rh_lab import system as rhsystem

pytestmark = pytest.mark.skipif(
    cxxpeer.missing_reason(cxxpeer.tool_client_executable()) is not None,
    reason=str(cxxpeer.missing_reason(cxxpeer.tool_client_executable())))

WRAPPER = rhsystem.WRAPPER
CLIENT = "ToolCtrlClient0"
PORT = "ComRHHandWrap"
C, M, R = codes.Condition, codes.Mode, codes.Result


class ToolClient:
    """The C++ client's process: :meth:`call` writes an operation to its stdin and returns
    what it printed for it (an int, or "NIL" / "EXCEPTION <name>")."""

    def __init__(self, processes, conf, instance):
        self.process = processes.start([cxxpeer.tool_client_executable(), "--instance", instance,
                                        "-f", conf], stdin=subprocess.PIPE, name="tool-client")
        self._answered = 0

    def results(self):
        return [line.split(" ", 2) for line in self.process.output().splitlines()
                if line.startswith("RESULT ")]

    def call(self, operation):
        self.process.popen.stdin.write(operation.encode() + b"\n")
        self.process.popen.stdin.flush()
        rtsupport.wait_until(lambda: len(self.results()) > self._answered
                             or not self.process.alive(), 20,
                             what="the C++ client's answer to " + operation)
        assert self.process.alive(), self.process.output()
        _, name, value = self.results()[self._answered]
        self._answered += 1
        assert name == operation
        return int(value) if value.lstrip("-").isdigit() else value

    def wait_for(self, operation, expected, timeout=20.0):
        rtsupport.wait_until(lambda: self.call(operation) == expected, timeout, interval=0.05,
                             what="%s = %s through the C++ client" % (operation, expected))


@pytest.fixture
def system(naming_service, tmp_path):
    """The demo system, wired and active (the RH unit holds a 30 mm object)."""
    with rhsystem.System(workdir=str(tmp_path / "system"), naming=naming_service.address,
                         start_naming=False) as running:
        yield running


def start_client(system, processes, tmp_path, instance="com_tool_ctrl"):
    conf = procs.write_rtc_conf(str(tmp_path / "client.conf"), system.naming, 1000.0,
                                component=False)
    client = ToolClient(processes, conf, instance)
    path = "/%s/%s.rtc" % (system.naming, CLIENT)
    rtsupport.wait_until(lambda: rtsupport.rtshell("rtls", path, check=False).returncode == 0
                         or not client.process.alive(), 30, interval=0.2,
                         what="the C++ client in the naming service")
    assert client.process.alive(), client.process.output()
    return client, path


def test_rtcon_then_every_operation_as_the_component_answers_it(system, processes, tmp_path):
    client, path = start_client(system, processes, tmp_path)
    assert client.call("get_mode") == "NIL"                 # not connected yet
    rtsupport.rtshell("rtcon", "%s:%s" % (path, PORT), "%s:%s" % (system.path_of(WRAPPER), PORT))
    client.wait_for("get_cond", C.OPEN)
    assert client.call("get_mode") == M.STANDBY
    assert client.call("gripper_close") == R.OK
    assert client.call("get_mode") == M.CLOSING
    client.wait_for("get_mode", M.STANDBY)
    assert client.call("get_cond") == C.CLOSED              # the unit's 30 mm object
    assert client.call("gripper_close") == R.OK             # closed already: nothing to do
    assert client.call("gripper_open") == R.OK
    assert client.call("get_mode") == M.OPENING
    assert client.call("gripper_stop") == R.OK
    assert client.call("get_mode") == M.STANDBY
    assert client.call("get_cond") == C.INTERRUPTED
    assert client.call("gripper_open") == R.OK
    client.wait_for("get_cond", C.OPEN)
    assert client.call("gripper_grab") == "UNKNOWN"         # the client's own refusal
    rtsupport.rtshell("rtdis", path)
    assert client.call("get_cond") == "NIL"                 # disconnect released it


def test_while_the_component_is_inactive_calls_fail_then_work_again(system, processes,
                                                                    tmp_path):
    client, path = start_client(system, processes, tmp_path)
    wrapper = system.path_of(WRAPPER)
    rtsupport.rtshell("rtcon", "%s:%s" % (path, PORT), "%s:%s" % (wrapper, PORT))
    client.wait_for("get_cond", C.OPEN)
    rtsupport.rtshell("rtdeact", wrapper)
    assert client.call("gripper_close") == "EXCEPTION OBJECT_NOT_EXIST"
    assert client.call("get_mode") == "EXCEPTION OBJECT_NOT_EXIST"
    rtsupport.rtshell("rtact", wrapper)
    client.wait_for("get_cond", C.OPEN)                     # the same reference, served again
    assert client.call("get_mode") == M.STANDBY             # the refused close did not run


def rtse_connect(orb, system, properties, first=CLIENT):
    """Connect the client's port and the component's as RTSystemEditor's service dialog
    does, from the port of ``first`` (where the user began to draw); the code, the
    connector id and the two ports, ``first``'s first."""
    naming = Naming(orb, system.naming)
    order = (CLIENT, WRAPPER) if first == CLIENT else (WRAPPER, CLIENT)
    ports = [find_port(naming.find_component(name)[1], PORT) for name in order]
    profile = RTC.ConnectorProfile("%s_%s" % (PORT, PORT), "", ports,
                                   [nv("port.connection.strictness", "strict")]
                                   + [nv(k, v) for k, v in properties.items()])
    code, made = ports[0].connect(profile)
    return code, made.connector_id, ports


@pytest.mark.parametrize("first", [CLIENT, WRAPPER])
def test_rtse_mapping_names_the_new_form_descriptor(orb, system, processes, tmp_path, first):
    """A consumer whose instance name differs from the provider's: rtcon refuses it, RTSE
    maps it to the provider's new-form descriptor, which the C++ consumer resolves, whichever
    port the connection is made from."""
    client, path = start_client(system, processes, tmp_path, instance="tool")
    refused = rtsupport.rtshell("rtcon", "%s:%s" % (path, PORT),
                                "%s:%s" % (system.path_of(WRAPPER), PORT), check=False)
    assert refused.returncode != 0 and "Interfaces do not match" in refused.stdout + refused.stderr
    code, _, ports = rtse_connect(orb, system, {}, first)
    assert code != RTC.RTC_OK                               # strict: nothing for "tool"
    assert [len(port.get_connector_profiles()) for port in ports] == [0, 0]   # no half left
    assert client.call("get_mode") == "NIL"
    code, connector_id, ports = rtse_connect(orb, system, {
        "%s.port.%s.required.com_tool_ctrl.tool" % (CLIENT, PORT):
            "%s.port.%s.provided.com_tool_ctrl.com_tool_ctrl" % (WRAPPER, PORT)}, first)
    assert code == RTC.RTC_OK
    client.wait_for("get_cond", C.OPEN)
    assert client.call("gripper_close") == R.OK
    client.wait_for("get_mode", M.STANDBY)
    assert client.call("get_cond") == C.CLOSED
    assert ports[1].disconnect(connector_id) == RTC.RTC_OK     # RTSE: on the other port
    assert client.call("get_cond") == "NIL"

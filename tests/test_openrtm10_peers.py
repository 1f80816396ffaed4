"""OpenRTM 1.0 peers under stock rtshell: rtcon copies the source port's
``dataport.data_type`` and refuses the connection unless the destination lists that exact
string. An OpenRTM 1.0 port advertises the IDL type name (``TimedDoubleSeq``), 1.1+ the
repository id. With ``port.data_type_form: openrtm1`` (the one setting a 1.0 user adds to
rtc.conf) the component's OutPorts advertise the 1.0 name and its InPorts both forms.

The 1.0 peers are the demo's stand-ins on rtmlite, configured to advertise what OpenRTM
1.0 advertises on their OutPorts; on the component's OutPort → peer InPort links the test
checks the connector carries ``TimedDoubleSeq``, the only string a real 1.0 InPort lists.
Real processes, real omniNames, real rtcon/rtact, then a grasp through com_tool_ctrl."""

import pytest

import rtsupport
from rh_client import codes
from rh_client.gripper import Gripper
from rh_client.naming import Naming
from rh_client.ports import find_port
from rh_lab import system as rhsystem

WRAPPER, UNIT, RMRC = rhsystem.WRAPPER, rhsystem.UNIT, rhsystem.RMRC
OPENRTM1 = {"port.data_type_form": "openrtm1"}
REPO_ID, TYPE_NAME = "IDL:RTC/TimedDoubleSeq:1.0", "TimedDoubleSeq"


def launched(naming_service, tmp_path, forms):
    """The demo's three components, started but not wired; forms: {instance: rtc.conf keys}."""
    system = rhsystem.System(workdir=str(tmp_path), naming=naming_service.address, start_naming=False,
                             group=rhsystem.members(pattern="zero"), extra_conf=forms)
    try:
        system.launch()
        system.wait_registered()
    except BaseException:
        system.stop()
        raise
    return system


def port_props(orb, system, instance, port):
    ref = find_port(Naming(orb, system.naming).find_component(instance)[1], port)
    profile = ref.get_port_profile()
    return {nv.name: nv.value.value() for nv in profile.properties}, profile


def rtcon(system, src, sport, dst, dport, check=True):
    return system.rtshell("rtcon", "%s:%s" % (system.path_of(src), sport),
                          "%s:%s" % (system.path_of(dst), dport), check=check)


@pytest.fixture
def openrtm10_system(naming_service, tmp_path):
    system = launched(naming_service, tmp_path, {WRAPPER: OPENRTM1, UNIT: OPENRTM1, RMRC: OPENRTM1})
    yield system
    system.stop()


def test_rtcon_wires_all_four_ports_with_10_peers_and_the_grasp_runs(orb, openrtm10_system):
    system = openrtm10_system
    assert port_props(orb, system, UNIT, "ThPos")[0]["dataport.data_type"] == TYPE_NAME      # as 1.0
    assert port_props(orb, system, WRAPPER, "Th")[0]["dataport.data_type"] == TYPE_NAME
    assert port_props(orb, system, WRAPPER, "ThPos")[0]["dataport.data_type"] == "%s,%s" % (TYPE_NAME, REPO_ID)
    for src, sport, dst, dport in rhsystem.LINKS:       # rtcon OUT IN, as users write it
        rtcon(system, src, sport, dst, dport)
    for src, sport, dst, dport in rhsystem.LINKS:
        _, profile = port_props(orb, system, dst, dport)
        (connector,) = profile.connector_profiles
        props = {nv.name: nv.value.value() for nv in connector.properties}
        assert props["dataport.data_type"] == TYPE_NAME, (src, sport)
    system.rtshell("rtact", *[system.path_of(i) for i in (WRAPPER, UNIT, RMRC)])
    gripper = Gripper(orb, system.naming, WRAPPER)
    try:
        rtsupport.wait_until(lambda: gripper.call("get_cond") == codes.Condition.OPEN, 15.0,
                             what="OPEN (ThPos arriving)")
        assert gripper.call("gripper_close") == codes.Result.OK
        rtsupport.wait_until(lambda: gripper.call("get_mode") == codes.Mode.STANDBY, 20.0,
                             interval=0.01, what="the grasp to end")
        assert gripper.call("get_cond") == codes.Condition.CLOSED
    finally:
        gripper.close()


def test_with_the_setting_a_2x_outport_still_connects_and_without_it_10_is_refused(orb, naming_service,
                                                                                   tmp_path):
    """RMRC stand-in as a 2.x peer, RH unit stand-in as a 1.0 peer."""
    system = launched(naming_service, tmp_path, {WRAPPER: OPENRTM1, UNIT: OPENRTM1})
    try:
        assert port_props(orb, system, RMRC, "JointVel")[0]["dataport.data_type"] == REPO_ID
        rtcon(system, RMRC, "JointVel", WRAPPER, "JointVel")          # 2.x OutPort -> InPort
        rtcon(system, UNIT, "ThPos", WRAPPER, "ThPos")                # 1.0 OutPort -> InPort
        refused = rtcon(system, WRAPPER, "Th", RMRC, "Th", check=False)   # 1.0 name -> 2.x InPort
        assert refused.returncode != 0 and "Incompatible" in refused.stdout + refused.stderr
    finally:
        system.stop()
    default = launched(naming_service, tmp_path / "default", {UNIT: OPENRTM1})
    try:
        refused = rtcon(default, UNIT, "ThPos", WRAPPER, "ThPos", check=False)
        assert refused.returncode != 0 and "Incompatible" in refused.stdout + refused.stderr
        rtcon(default, RMRC, "JointVel", WRAPPER, "JointVel")
    finally:
        default.stop()


def test_an_unknown_form_is_an_error_and_the_default_applies(orb, naming_service, tmp_path):
    system = launched(naming_service, tmp_path, {WRAPPER: {"port.data_type_form": "short"}})
    try:
        assert port_props(orb, system, WRAPPER, "Th")[0]["dataport.data_type"] == REPO_ID
        assert "port.data_type_form 'short' is not one of repository_id, openrtm1" in \
            system.children[WRAPPER].output()
    finally:
        system.stop()

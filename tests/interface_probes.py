"""Checks of RH_HandCtrlWrapper's interfaces beyond the spec on a running system:
RTC::Gripper with its GripperState OutPort and JARA's ManipulatorCommonInterface_Middle,
called from this (omniORBpy) process the way an OpenRTM application that knows only them
would, and rh-gripper's ``move`` and ``close --expect`` built on them. Each ``check_*``
takes any running system (``naming``, ``path_of``), so the rtmlite and the
OpenRTM-aist-Python tests run them unchanged."""
import io

import omniORB
import pytest
from rtctree.rtc import RTC, OpenRTM, OpenRTM__POA

from rh_client import codes
from rh_client.orb import get_orb
from rh_client.ports import Connection, Samples, connect_service, find_port
from rh_idl import JARA_ARM, RTC as RH_RTC
from rh_tools import rh_gripper as gripper_tool
from system_probes import MAX_WIDTH, OBJECT, WRAPPER, component, service, tap, wait_standby

TOLERANCE = 0.0005
GRIPPER = ("Gripper", "RTC::Gripper", "Gripper")
MCI = ("ManipulatorCommonInterface_Middle", "JARA_ARM::ManipulatorCommonInterface_Middle",
       "ManipulatorCommonInterface_Middle")
GRIPPER_OPS = ("openGripper", "closeGripper", "moveGripper")


class Provider:
    """A provider of the wrapper's service port, connected the standard way; closes it."""

    def __init__(self, orb, system, port, type_name, instance, interface):
        self.connection, obj = connect_service(
            orb, find_port(component(orb, system, WRAPPER), port), type_name, instance,
            name="interfaces_e2e")
        self.ref = obj._narrow(interface)

    def close(self):
        self.connection.close()


class _StateInPort(OpenRTM__POA.InPortCdr):
    """Receives RTC::GripperState samples (push, corba_cdr) and records their status."""

    def __init__(self):
        self.little = True
        self.states = Samples(pick=lambda state: state.status)

    def put(self, data):
        self.states(omniORB.cdrUnmarshal(RTC._tc_GripperState, data, self.little))
        return OpenRTM.PORT_OK


class StateTap:
    """The wrapper's GripperState OutPort, tapped as a data-flow peer would."""

    def __init__(self, orb, system):
        self._orb = orb
        self.servant = _StateInPort()
        poa = orb.resolve_initial_references("RootPOA")
        self._id = poa.activate_object(self.servant)
        port = find_port(component(orb, system, WRAPPER), "GripperState")
        self.connection = Connection(port, "gripper_state_tap", {
            "dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr",
            "dataport.subscription_type": "new", "dataport.data_type": "IDL:RTC/GripperState:1.0",
            "dataport.serializer.cdr.endian": "little",
            "dataport.corba_cdr.inport_ior": orb.object_to_string(
                poa.id_to_reference(self._id))})
        self.states = self.servant.states

    def close(self):
        self.connection.close()
        self._orb.resolve_initial_references("RootPOA").deactivate_object(self._id)


def changes(before, states):
    """The distinct successive states after ``before``, the state the command found
    (repeats of the periodic write dropped). A sample written before the command can still
    arrive after the tap was cleared (through the publisher's thread, late under load)."""
    out = []
    for state in states:
        if out[-1:] != [state] and (out or state != before):
            out.append(state)
    return out


def status_tap(orb, system):
    return tap(orb, system, WRAPPER, "GripperStatus")


def final_status(samples, reason):
    """The first STANDBY GripperStatus with ``reason`` (waits for it)."""
    return samples.wait(lambda v: [s[2] for s in v if s[2][0] == codes.Mode.STANDBY
                                   and s[2][4] == reason],
                        timeout=20.0, what="a motion ended with %s" % reason.name)[0]


def ensure_open(orb, system):
    gripper = service(orb, system)
    try:
        if gripper.call("get_cond") != codes.Condition.OPEN:
            assert gripper.call("gripper_open") == codes.Result.OK
            wait_standby(gripper)
        assert gripper.call("get_cond") == codes.Condition.OPEN
    finally:
        gripper.close()


# ---- RTC::Gripper ---------------------------------------------------------------------

def check_rtc_gripper(orb, system):
    ensure_open(orb, system)
    gripper = Provider(orb, system, *GRIPPER, RH_RTC.Gripper)
    states = StateTap(orb, system)
    status_tap_, status = status_tap(orb, system)
    try:
        geometry = gripper.ref.GetGeometry()
        assert geometry.interior.size.w == pytest.approx(MAX_WIDTH)     # the stroke
        assert geometry.exterior.size.w > geometry.interior.size.w
        assert geometry.interior.size.l > 0 and geometry.interior.size.h > 0
        states.states.wait(lambda v: v and v[-1] == RTC.GRIPPER_STATE_OPEN, what="OPEN")
        states.states.clear()
        gripper.ref.Close()
        states.states.wait(lambda v: RTC.GRIPPER_STATE_CLOSED in v, timeout=20.0,
                           what="GripperState CLOSED")
        seen = states.states.values()
        assert changes(RTC.GRIPPER_STATE_OPEN, seen) == [RTC.GRIPPER_STATE_MOVING,
                                                         RTC.GRIPPER_STATE_CLOSED], seen
        grasp = final_status(status, codes.Reason.OBJECT_GRASPED)
        assert grasp[3] == pytest.approx(OBJECT, abs=2e-4)               # held width
        states.states.clear()
        gripper.ref.Open()
        states.states.wait(lambda v: RTC.GRIPPER_STATE_OPEN in v, timeout=20.0,
                           what="GripperState OPEN")
        seen = states.states.values()
        assert changes(RTC.GRIPPER_STATE_CLOSED, seen) == [RTC.GRIPPER_STATE_MOVING,
                                                           RTC.GRIPPER_STATE_OPEN], seen
        assert final_status(status, codes.Reason.COMPLETED)[2] >= MAX_WIDTH - TOLERANCE
    finally:
        for part in (status_tap_, states, gripper):
            part.close()


def _value_of(descriptor):
    """A valid placeholder value of an omniORBpy type descriptor (for the arm operations'
    in parameters, which the component must answer without using)."""
    tc = omniORB.tcInternal
    if isinstance(descriptor, int):
        return 0.0 if descriptor in (tc.tv_double, tc.tv_float) else 0
    kind = descriptor[0]
    if kind == tc.tv_alias:
        return _value_of(descriptor[3])
    if kind == tc.tv_sequence:
        return []
    if kind == tc.tv_array:
        return [_value_of(descriptor[1]) for _ in range(descriptor[2])]
    if kind == tc.tv_struct:
        return descriptor[1](*[_value_of(d) for d in descriptor[5::2]])
    raise AssertionError("no placeholder for %r" % (descriptor,))


def operations():
    """Every operation of ManipulatorCommonInterface_Middle: {name: in-parameter descriptors}."""
    iface = JARA_ARM.ManipulatorCommonInterface_Middle
    return {name[3:]: getattr(iface, name)[0] for name in dir(iface) if name.startswith("_d_")}


def check_mci(orb, system):
    ensure_open(orb, system)
    mci = Provider(orb, system, *MCI, JARA_ARM.ManipulatorCommonInterface_Middle).ref
    status_tap_, status = status_tap(orb, system)
    gripper = service(orb, system)
    try:
        arm = {name: ins for name, ins in operations().items() if name not in GRIPPER_OPS}
        assert len(arm) == 32
        for name, ins in sorted(arm.items()):
            answer = getattr(mci, name)(*[_value_of(d) for d in ins])
            answer = answer[0] if isinstance(answer, tuple) else answer
            assert answer.id == JARA_ARM.NOT_IMPLEMENTED, (name, answer)
            assert "RMRC" in answer.comment, (name, answer)
        assert gripper.call("get_mode") == codes.Mode.STANDBY    # none of them moved it

        # beyond 100 %: refused, and nothing moves (over the next periodic status writes)
        status.clear()
        answer = mci.moveGripper(150)
        assert answer.id == JARA_ARM.VALUE_ERR and "150" in answer.comment
        quiet = status.wait(lambda v: v if len(v) >= 5 else None, what="5 status writes")
        assert all(s[2][0] == codes.Mode.STANDBY for s in quiet)
        assert all(s[2][2] >= MAX_WIDTH - TOLERANCE for s in quiet)

        # 50 % of 70 mm: 35 mm, above the 30 mm object
        status.clear()
        assert mci.moveGripper(50).id == JARA_ARM.OK
        assert gripper.call("get_mode") == codes.Mode.CLOSING
        wait_standby(gripper)
        reached = final_status(status, codes.Reason.COMPLETED)
        assert reached[2] == pytest.approx(0.035, abs=TOLERANCE)
        assert reached[1] == codes.Condition.INTERRUPTED and reached[3] == 0.0
        # 20 %: 14 mm, below the object: a grasp at 30 mm
        status.clear()
        assert mci.moveGripper(20).id == JARA_ARM.OK
        wait_standby(gripper)
        grasp = final_status(status, codes.Reason.OBJECT_GRASPED)
        assert grasp[1] == codes.Condition.CLOSED
        assert grasp[3] == pytest.approx(OBJECT, abs=2e-4)
        assert mci.openGripper().id == JARA_ARM.OK
        wait_standby(gripper)
        assert gripper.call("get_cond") == codes.Condition.OPEN
        assert mci.closeGripper().id == JARA_ARM.OK
        wait_standby(gripper)
        assert gripper.call("get_cond") == codes.Condition.CLOSED
    finally:
        gripper.close()
        status_tap_.close()


def rh_gripper(system, *args):
    out = io.StringIO()
    status = gripper_tool.main(["--naming", system.naming, "--component", WRAPPER] + list(args),
                      orb=get_orb(), out=out)
    return status, out.getvalue()


def check_rh_gripper_move_and_expect(orb, system):
    ensure_open(orb, system)
    status, output = rh_gripper(system, "move", "35mm", "--wait")
    assert status == gripper_tool.EXIT["ok"], output
    assert "moveGripper(50) -> 0" in output and "(COMPLETED, width 0.035" in output, output
    status, output = rh_gripper(system, "close", "--expect", "3cm", "--epsilon", "1mm")
    assert status == gripper_tool.EXIT["ok"], output
    assert "holding an object of 0.03" in output, output
    status, output = rh_gripper(system, "move", "0.07", "--wait")
    assert status == gripper_tool.EXIT["ok"] and "OPEN after" in output, output
    status, output = rh_gripper(system, "close", "--expect", "20mm", "--epsilon", "1mm")
    assert status == gripper_tool.EXIT["mismatch"], output
    assert "outside" in output, output
    status, output = rh_gripper(system, "move", "80mm")            # beyond max_width
    assert status == gripper_tool.EXIT["refused"] and "moveGripper(114) -> -3" in output, output


def port_names(orb, system):
    rtc = component(orb, system, WRAPPER)
    return sorted(p.get_port_profile().name.split(".", 1)[1] for p in rtc.get_ports())


SPEC_PORTS = ["ComRHHandWrap", "GripperStatus", "JointGripVel", "JointVel", "Th", "ThPos"]


ALL_PORTS = sorted(SPEC_PORTS + ["Gripper", "GripperState", "ManipulatorCommonInterface_Middle"])

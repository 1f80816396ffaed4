"""manager.components.preconnect and manager.components.preactivation (OpenRTM 1.1+'s
rtc.conf keys), with real processes: one rtcd hosting the whole system (the wrapper,
RHUnitSim, the RMRC stand-in) wired and activated at launch; and an rtcd whose entries
name a peer in another process by naming path (``rtcname://`` as OpenRTM 2.x, rtshell's
``/host:port/…rtc:Port``), with the errors each line may meet."""
import os
import subprocess
import sys

from rtctree.rtc import RTC

import rtsupport
from corba_peer import EMBEDDED, RMRC, UNIT, WRAPPER, Component, resolve
from rh_lab import rtcconf

RH_GRIPPER = os.path.join(rtsupport.BIN, "rh-gripper")
LINES = [
    # OpenRTM's example form, every setting spelled out
    "RHUnitSim0.ThPos?port=RH_HandCtrlWrapper0.ThPos&dataflow_type=push"
    "&interface_type=corba_cdr&subscription_type=flush",
    "RH_HandCtrlWrapper0.JointGripVel?port=RHUnitSim0.JointGripVel&subscription_type=flush",
    "RMRCStandIn0.JointVel?port=RH_HandCtrlWrapper0.JointVel",      # the defaults: push, corba_cdr
    "RH_HandCtrlWrapper0.Th?port0=RMRCStandIn0.Th&subscription_type=new",
]


def _ports(rtc):
    return {p.get_port_profile().name.split(".", 1)[1]: p for p in rtc.get_ports()}


def _connectors(rtc, port):
    return _ports(rtc)[port].get_connector_profiles()


def test_one_rtcd_hosting_the_system_wires_and_activates_it_at_launch(processes, naming,
                                                                     tmp_path):
    keys = rtcconf.loopback_keys(naming.address, rate=250)
    keys.update({
        "manager.modules.load_path": "%s, %s" % (rtsupport.REPO,
                                                 os.path.join(rtsupport.REPO, "rh_sim")),
        "manager.modules.preload": "RH_HandCtrlWrapper.py, RHUnitSim.py, RMRCStandIn.py",
        "manager.components.precreate": "%s, %s, %s" % (WRAPPER, UNIT, RMRC),
        "Manipulator.RH_HandCtrlWrapper.config_file": os.path.join(rtsupport.REPO,
                                                                   "RH_HandCtrlWrapper.conf"),
        "Simulator.RHUnitSim.conf.default.object_width": "0.03",
        "manager.components.preconnect": ", ".join(LINES),
        "manager.components.preactivation": "RHUnitSim0, RH_HandCtrlWrapper0, RMRCStandIn0",
    })
    conf = rtcconf.write(str(tmp_path / "rtc-system.conf"), keys)
    process = processes.start([sys.executable, "-m", "rtmlite.rtcd", "-f", conf],
                              env=dict(EMBEDDED), name="system")
    rtsupport.wait_until(lambda: "RMRCStandIn0 activated" in process.output()
                         or not process.alive(), 30, what="the preactivation")
    output = process.output()
    assert "ERROR" not in output, output
    for line in LINES:
        assert "manager.components.preconnect: %s: connected" % line in output
    wrapper, unit = resolve(naming.address, WRAPPER + "0"), resolve(naming.address, UNIT + "0")
    for rtc in (wrapper, unit, resolve(naming.address, RMRC + "0")):
        ec = rtc.get_owned_contexts()[0]
        assert ec.get_component_state(rtc) == RTC.ACTIVE_STATE
    (jgv,) = _connectors(wrapper, "JointGripVel")
    assert jgv.name == LINES[1]           # OpenRTM names the connector with the entry
    assert [c.connector_id for c in _connectors(unit, "JointGripVel")] == [jgv.connector_id]
    listed = rtsupport.rtshell("rtcat", "-l", "/%s/%s0.rtc" % (naming.address, WRAPPER)).stdout
    assert listed.count("Connected to") >= 4, listed      # the four ports, as rtcon wires them
    closed = subprocess.run([RH_GRIPPER, "--naming", naming.address, "close", "--wait"],
                            env=rtsupport.child_env(), capture_output=True, text=True,
                            timeout=60)
    assert closed.returncode == 0 and "OBJECT_GRASPED" in closed.stdout, closed


def test_entries_naming_a_peer_by_path_and_each_error_on_its_own_line(processes, naming,
                                                                      tmp_path):
    """RMRC in a process of its own; the wrapper's rtcd wires it by naming path and
    activates it. A bad entry is logged on its own line and the others go ahead; an
    entry whose second connection fails leaves neither."""
    rmrc = Component(processes, tmp_path, naming, RMRC)
    at = naming.address
    lines = [
        "rtcname://%s/RMRCStandIn0.JointVel?port=RH_HandCtrlWrapper0.JointVel" % at,
        "RH_HandCtrlWrapper0.Th?port=/%s/RMRCStandIn0.rtc:Th" % at,
        "RH_HandCtrlWrapper0.ThPos?port=NoSuch0.Out",
        "rtcname://%s/*/RMRCStandIn0.Nope?port=RH_HandCtrlWrapper0.ThPos" % at,
        # the first connection (to RMRC's Th, an InPort) works, the second (to an OutPort)
        # cannot: the first is undone
        "RH_HandCtrlWrapper0.GripperStatus?port=rtcname://%s/RMRCStandIn0.Th"
        "&port=rtcname://%s/RMRCStandIn0.JointVel" % (at, at),
    ]
    extra = ["manager.components.preconnect: " + ", ".join(lines),
             "manager.components.preactivation: RH_HandCtrlWrapper0, "
             "rtcname://%s/RMRCStandIn0, NoSuch0" % at]
    wrapper = Component(processes, tmp_path, naming, WRAPPER, extra=extra)
    wrapper.wait_for(r"preactivation: NoSuch0: no component NoSuch0 in this manager")
    output = wrapper.output()
    for line in lines[:2]:
        assert "preconnect: %s: connected" % line in output, output
    assert "preconnect: %s: no component NoSuch0 in this manager; not connected" % lines[2] \
        in output, output
    assert "preconnect: %s: rtcname://%s/*/RMRCStandIn0 has no port RMRCStandIn0.Nope; " \
        "not connected" % (lines[3], at) in output, output
    assert "preconnect: %s: connecting the ports failed (BAD_PARAMETER); undoing the 1 made " \
        "for this entry" % lines[4] in output, output
    assert "preactivation: rtcname://%s/RMRCStandIn0 activated" % at in output
    assert rmrc.state() == RTC.ACTIVE_STATE and wrapper.state() == RTC.ACTIVE_STATE
    assert wrapper.connector_count("GripperStatus") == 0         # nothing half-wired
    assert [c.name for c in rmrc.port("Th").get_connector_profiles()] == [lines[1]]
    assert [c.name for c in rmrc.port("JointVel").get_connector_profiles()] == [lines[0]]
    assert wrapper.connector_count("ThPos") == 0

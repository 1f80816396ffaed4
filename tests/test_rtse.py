"""The demo system driven the way RTSystemEditor drives it, with plain omniORBpy (RTSE
itself cannot run here): its poll (every component, 20 Hz here instead of 1 Hz) runs in a
thread through every step and must never raise (RTSE drops a component from its diagram
on any exception in it); connections drawn from the OutPort and from the InPort with
RTSE's properties, lines matched by IOR; Apply with hidden sets, wstring values and a
refused value; a ComponentObserver attached (a servant of OpenRTM's interface, stubs
generated here from its operation) that sees heartbeats and state changes; the saved
system (docs/system.xml) restored the RTSE way; activation through get_owned_contexts()[0].

Components run on rtmlite (rtmlite-rtcd processes, as the demo). The RTSE facts used are
listed in the docstrings of the helpers below and of tests/rtse_client.py (the poll,
Apply and the observer, shared with test_rtse_openrtm).
"""
import os
import signal
import sys
import time

import pytest
from rtctree.rtc import RTC, SDOPackage

import rtsupport
from corba_peer import nv, nv_dict
from rh_client.naming import Naming
from rh_lab import system as rhsystem
from rtse_client import (
    Poll,
    apply,
    line_drawn,
    make_observer,
    port_of,
    rtse_connector_properties,
    rtse_observer_profile,
)

WRAPPER, UNIT, RMRC = rhsystem.WRAPPER, rhsystem.UNIT, rhsystem.RMRC
INSTANCES = (WRAPPER, UNIT, RMRC)
SYSTEM_XML = os.path.join(rtsupport.REPO, "docs", "system.xml")


# ---- the system ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def rtse(tmp_path_factory, naming_service, observer_stubs, orb):
    """The demo's three components, started and unwired; the poll running; an RTSE
    observer attached to each."""
    system = rhsystem.System(workdir=str(tmp_path_factory.mktemp("rtse")), naming=naming_service.address,
                             start_naming=False)
    poll = None
    try:
        system.launch()
        system.wait_registered()
        naming = Naming(orb, system.naming)
        components = {name: naming.find_component(name)[1] for name in INSTANCES}
        poll = Poll(components)
        poll.start()
        _, skeletons = observer_stubs
        observers, ids = {}, {}
        poa = orb.resolve_initial_references("RootPOA")
        for name, rtc in components.items():
            conf = rtc.get_configuration()
            # RTSE's probe: true (or an exception) would make it take the component for 1.0
            assert conf.add_service_profile(SDOPackage.ServiceProfile("", "", [], None)) is False
            observer = make_observer(skeletons)
            poa.activate_object(observer)
            profile = rtse_observer_profile(observer._this())
            assert conf.add_service_profile(profile) is True
            observers[name], ids[name] = observer, profile.id
        yield {"system": system, "orb": orb, "rtcs": components, "poll": poll, "observers": observers,
               "ids": ids, "poa": poa}
    finally:
        if poll is not None:
            poll.stop()
        system.stop()


# ---- the steps ----------------------------------------------------------------------------

def test_drawing_each_connection_from_the_outport_and_from_the_inport(rtse):
    orb, rtcs, poll = rtse["orb"], rtse["rtcs"], rtse["poll"]
    start_round = poll.rounds
    for from_inport in (False, True):
        for src, sport, dst, dport in rhsystem.LINKS:
            out_port, in_port = port_of(rtcs[src], sport), port_of(rtcs[dst], dport)
            out_props = nv_dict(out_port.get_port_profile().properties)
            in_props = nv_dict(in_port.get_port_profile().properties)
            ports = [in_port, out_port] if from_inport else [out_port, in_port]
            name = "%s_%s" % ((dport, sport) if from_inport else (sport, dport))
            cp = RTC.ConnectorProfile(name, "", ports, rtse_connector_properties(out_props, in_props))
            code, _ = ports[0].connect(cp)
            assert code == RTC.RTC_OK, (src, sport, from_inport)
            connector_id = line_drawn(orb, out_port, in_port)
            assert connector_id, "no line drawn for %s.%s -> %s.%s" % (src, sport, dst, dport)
            assert ports[1].disconnect(connector_id) == RTC.RTC_OK      # RTSE: on the target port
            assert line_drawn(orb, out_port, in_port) is None
    poll.check(since_round=start_round)
    wrapper = rtse["observers"][WRAPPER]
    for hint in ("CONNECT:RH_HandCtrlWrapper0.Th", "DISCONNECT:RH_HandCtrlWrapper0.ThPos"):
        rtsupport.wait_until(lambda hint=hint: wrapper.seen("PORT_PROFILE", hint), 5.0, what=hint)


def test_apply_with_hidden_sets_wstring_values_and_a_refused_value(rtse):
    rtc, poll = rtse["rtcs"][WRAPPER], rtse["poll"]
    start_round = poll.rounds
    conf = rtc.get_configuration()
    current = {s.id: nv_dict(s.configuration_data) for s in conf.get_configuration_sets()}
    edited = dict(current)
    edited["default"] = dict(current["default"], grip_vel="0.02", length_unit="m")
    for set_id, changes in (("__widget__", {"grip_vel": "slider.0.001"}),
                            ("__constraints__", {"grip_vel": "0<=x<=0.05"}),
                            ("__type__", {"grip_vel": "double"}),
                            ("__description__", {"grip_vel": "把持速度 [m/s]"})):    # not ASCII: wstring
        edited[set_id] = dict(current.get(set_id, {}), **changes)
    apply(conf, edited, "default")
    after = {s.id: nv_dict(s.configuration_data) for s in conf.get_configuration_sets()}
    assert after["default"]["grip_vel"] == "0.02"
    assert after["__widget__"] == edited["__widget__"] and after["__type__"] == edited["__type__"]
    assert after["__description__"]["grip_vel"] == "把持速度 [m/s]"
    assert conf.get_active_configuration_set().id == "default"
    # a refused value: InvalidParameter from set_configuration_set_values (RTSE reports
    # the update as failed), nothing stored, the poll unaffected
    with pytest.raises(SDOPackage.InvalidParameter) as err:
        apply(conf, dict(edited, default=dict(edited["default"], grip_vel="fast")), "default")
    assert "grip_vel" in err.value.description
    assert nv_dict(conf.get_configuration_set("default").configuration_data)["grip_vel"] == "0.02"
    observer = rtse["observers"][WRAPPER]
    for hint in ("SET_CONFIG_SET: default", "SET_CONFIG_SET: __widget__",
                 "ADD_CONFIG_SET: __description__", "ACTIVATE_CONFIG_SET: default"):
        rtsupport.wait_until(lambda hint=hint: observer.seen("CONFIGURATION", hint), 5.0,
                             what=hint)
    poll.check(since_round=start_round)


def restore(orb, rtcs, path):
    """RTSE's restore of an RTSProfile: components matched by id and instance name; each
    data connector rebuilt with its saved id and name, the saved types, then every saved
    property again (dataport.* twice), ports [source, target], connect() on the source,
    skipped when a connector already joins the two ports; then the Apply sequence with the
    saved sets; then EC rates."""
    import rtsprofile.rts_profile
    with open(path, encoding="utf-8") as f:
        profile = rtsprofile.rts_profile.RtsProfile(xml_spec=f)
    by_name = {}
    for comp in profile.components:
        rtc = rtcs[comp.instance_name]
        cp = rtc.get_component_profile()
        assert "RTC:%s:%s:%s:%s" % (cp.vendor, cp.category, cp.type_name, cp.version) == comp.id
        by_name[comp.instance_name] = rtc
    for conn in profile.data_port_connectors:
        src = port_of(by_name[conn.source_data_port.instance_name], conn.source_data_port.port_name.split(".")[-1])
        dst = port_of(by_name[conn.target_data_port.instance_name], conn.target_data_port.port_name.split(".")[-1])
        if line_drawn(orb, src, dst):
            continue
        props = [nv("dataport.data_type", conn.data_type), nv("dataport.interface_type", conn.interface_type),
                 nv("dataport.dataflow_type", conn.data_flow_type),
                 nv("dataport.subscription_type", conn.subscription_type)]
        if conn.push_interval:
            props.append(nv("dataport.push_rate", str(conn.push_interval)))
        props += [nv(k, v) for k, v in conn.properties.items()]
        code, _ = src.connect(RTC.ConnectorProfile(conn.name, conn.connector_id, [src, dst], props))
        assert code == RTC.RTC_OK, conn.connector_id
    for comp in profile.components:
        rtc = by_name[comp.instance_name]
        conf = rtc.get_configuration()
        sets = {s.id: nv_dict(s.configuration_data) for s in conf.get_configuration_sets()}
        for saved in comp.configuration_sets:
            sets.setdefault(saved.id, {}).update((d.name, d.data) for d in saved.configuration_data)
        apply(conf, sets, comp.active_configuration_set)
        for saved_ec in comp.execution_contexts:
            ec = rtc.get_owned_contexts()[int(saved_ec.id)]
            assert ec.set_rate(float(saved_ec.rate)) == RTC.RTC_OK
    return profile


def test_restore_the_saved_system_then_activate_through_the_owned_context(rtse):
    orb, rtcs, poll, observers = rtse["orb"], rtse["rtcs"], rtse["poll"], rtse["observers"]
    start_round = poll.rounds
    profile = restore(orb, rtcs, SYSTEM_XML)
    for conn in profile.data_port_connectors:
        src = port_of(rtcs[conn.source_data_port.instance_name], conn.source_data_port.port_name.split(".")[-1])
        dst = port_of(rtcs[conn.target_data_port.instance_name], conn.target_data_port.port_name.split(".")[-1])
        assert line_drawn(orb, src, dst) == conn.connector_id          # the saved id is kept
    restore(orb, rtcs, SYSTEM_XML)                                      # again: connectors skipped
    assert len(port_of(rtcs[WRAPPER], "Th").get_connector_profiles()) == 1
    rtsupport.wait_until(lambda: observers[RMRC].seen("EC_STATUS", "RATE_CHANGED:0"), 5.0, what="RATE_CHANGED:0")
    rtsupport.wait_until(lambda: observers[UNIT].seen("CONFIGURATION", "UPDATE_CONFIG_SET: default")
                         or observers[UNIT].seen("CONFIGURATION", "ACTIVATE_CONFIG_SET: default"), 5.0,
                         what="the restored set activated")
    began = time.monotonic()
    for name in INSTANCES:
        rtc = rtcs[name]
        assert rtc.get_owned_contexts()[0].activate_component(rtc) == RTC.RTC_OK
    wrapper = observers[WRAPPER]
    rtsupport.wait_until(lambda: wrapper.seen("RTC_STATUS", "ACTIVE:0", since=began), 5.0, what="ACTIVE:0")
    rtsupport.wait_until(lambda: wrapper.seen("PORT_PROFILE", "SEND:OutPort:RH_HandCtrlWrapper0.JointGripVel",
                                              since=began), 5.0, what="SEND event")
    rtsupport.wait_until(lambda: wrapper.seen("PORT_PROFILE", "RECEIVE:InPort:RH_HandCtrlWrapper0.ThPos",
                                              since=began), 5.0, what="RECEIVE event")
    rtsupport.wait_until(lambda: len(wrapper.seen("HEARTBEAT", "", since=began)) >= 2, 5.0, what="heartbeats")
    sends = wrapper.seen("PORT_PROFILE", "SEND:OutPort:RH_HandCtrlWrapper0.JointGripVel", since=began)
    assert all(b[0] - a[0] > 0.9 for a, b in zip(sends, sends[1:], strict=False))     # min_interval 1.0 s
    stopped = time.monotonic()
    for name in INSTANCES:
        rtc = rtcs[name]
        assert rtc.get_owned_contexts()[0].deactivate_component(rtc) == RTC.RTC_OK
    for name in INSTANCES:
        rtsupport.wait_until(lambda name=name: observers[name].seen("RTC_STATUS", "INACTIVE:0",
                                                                    since=stopped), 5.0,
                             what="INACTIVE:0 from %s" % name)
    poll.check(since_round=start_round)


def test_an_observer_that_is_gone_is_removed_and_costs_nothing(rtse, observer_stubs):
    """A second observer whose servant is deactivated: the component finds its object gone
    (the liveness check) and drops it; the poll and the other observer carry on."""
    rtc, poll, poa = rtse["rtcs"][WRAPPER], rtse["poll"], rtse["poa"]
    _, skeletons = observer_stubs
    extra = make_observer(skeletons)
    oid = poa.activate_object(extra)
    profile = rtse_observer_profile(extra._this())
    assert rtc.get_configuration().add_service_profile(profile) is True
    rtsupport.wait_until(lambda: extra.seen("HEARTBEAT"), 5.0, what="a heartbeat to the extra observer")
    poa.deactivate_object(oid)
    log = rtse["system"].children[WRAPPER]
    rtsupport.wait_until(lambda: "ComponentObserver %s is gone" % profile.id in log.output(), 20.0,
                         what="the gone observer removed")
    assert rtc.get_configuration().remove_service_profile(profile.id) is False     # already removed
    assert rtc.get_configuration().remove_service_profile(rtse["ids"][UNIT]) is False   # not this one's
    began = time.monotonic()
    rtsupport.wait_until(lambda: rtse["observers"][WRAPPER].seen("HEARTBEAT", since=began), 5.0,
                         what="heartbeats to RTSE's observer still")
    poll.check()


OBSERVER_PROCESS = """
import sys, time
from omniORB import CORBA
from rtctree.rtc import RTC__POA
orb = CORBA.ORB_init(["observer", "-ORBendPoint", "giop:tcp:127.0.0.1:"], CORBA.ORB_ID)
poa = orb.resolve_initial_references("RootPOA")
poa._get_the_POAManager().activate()
class Observer(RTC__POA.ComponentObserver):
    def update_status(self, kind, hint):
        print("event", kind, repr(hint), flush=True)
servant = Observer()
poa.activate_object(servant)
print(orb.object_to_string(servant._this()), flush=True)
while True:
    time.sleep(1)
"""


def test_an_observer_process_that_dies_is_removed(rtse, processes):
    """RTSystemEditor closed (its process gone): the next call fails and the observer goes."""
    rtc = rtse["rtcs"][UNIT]
    child = processes.start([sys.executable, "-c", OBSERVER_PROCESS], name="observer")
    ior = rtsupport.wait_until(lambda: [line for line in child.output().splitlines() if line.startswith("IOR:")],
                               15.0, what="the observer's IOR")[0]
    profile = rtse_observer_profile(rtse["orb"].string_to_object(ior))
    assert rtc.get_configuration().add_service_profile(profile) is True
    rtsupport.wait_until(lambda: "event RTC_HEARTBEAT ''" in child.output(), 10.0, what="a heartbeat in the child")
    child.stop(signal.SIGKILL)
    log = rtse["system"].children[UNIT]
    rtsupport.wait_until(lambda: "ComponentObserver %s is gone" % profile.id in log.output(), 20.0,
                         what="the dead observer removed")
    rtse["poll"].check()

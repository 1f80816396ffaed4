"""Bad port data: a real peer (this process, over corba_cdr) writes samples of the wrong
length, NaN, infinities and absurd magnitudes to the wrapper's InPorts, garbage octets
straight to the InPort's ``put()``, and old-length samples after ``jointnum`` changed.

Expected everywhere: the sample is dropped and counted, the warning about it is
rate-limited, the output keeps its last safe value (or goes to zero once the inputs are
stale), nothing escapes (the component stays ACTIVE, no traceback) and ``put()`` answers a
``PortStatus``. (What the data path does with each bad sample, without CORBA:
tests/pure/test_data_path.py; the bounds of plausible data: tests/pure/test_rh_hardware.py.)"""
import re

import pytest
from rtctree.rtc import RTC, OpenRTM

from corba_peer import WRAPPER, Component, Injector, Tap, data_properties, encode, nv, nv_dict, orb
from port_samples import BAD_SAMPLES, BAD_THPOS, GOOD_JV, GOOD_WIDTH, N, thpos
from rtsupport import wait_until

GARBAGE = [  # (what, octets()): built once the ORB exists (cdrMarshal needs it)
    ("two bytes", lambda: b"\x01\x02"),
    ("nothing", lambda: b""),
    ("a header only", lambda: encode([])[:8]),
    ("a sequence longer than the payload", lambda: encode([])[:8] + b"\xff\xff\xff\x7f"),
    ("a truncated sample", lambda: encode([0.1] * N)[:-3]),
    ("noise", lambda: bytes(range(256)) * 4),
]


# ---- a real component process, a real peer -------------------------------------------

@pytest.fixture(scope="module")
def wrapper(module_processes, naming, tmp_path_factory):
    comp = Component(module_processes, tmp_path_factory.mktemp("portdata"), naming, WRAPPER,
                     params={"width_timeout": "0.5", "jointvel_timeout": "0.5"})
    taps = {name: Tap(comp.port(name)) for name in ("JointGripVel", "Th", "GripperStatus")}
    feeds = {name: Injector(comp.port(name)) for name in ("ThPos", "JointVel")}
    assert comp.activate() == RTC.RTC_OK
    comp.taps, comp.feeds = taps, feeds
    yield comp
    for conn in list(taps.values()) + list(feeds.values()):
        conn.close()


def _settle_on_good_input(comp, n=N):
    """Feed good samples until the output carries them: JointVel through, gripper still."""
    feeds, out = comp.feeds, comp.taps["JointGripVel"].samples
    good_jv = GOOD_JV[:n] + [0.1] * (n - len(GOOD_JV[:n]))

    def carried():
        assert feeds["ThPos"].put(thpos(GOOD_WIDTH, 0.25, n)) == OpenRTM.PORT_OK
        assert feeds["JointVel"].put(good_jv) == OpenRTM.PORT_OK
        return out.last() == good_jv + [0.0]
    wait_until(carried, 5.0, interval=0.002, what="the good input on JointGripVel")
    return good_jv


def _assert_output_safe(comp, n=N):
    """Every sample written so far is one of the safe values (the good input, or zeros)."""
    good = GOOD_JV[:n] + [0.1] * (n - len(GOOD_JV[:n]))
    for data in comp.taps["JointGripVel"].samples.values():
        assert len(data) == n + 1
        assert data[:n] in (good, [0.0] * n), data
        assert abs(data[n]) <= 0.01 + 1e-12, data
    for data in comp.taps["Th"].samples.values():
        assert data == [0.25] * n, data


def test_bad_samples_are_dropped_counted_and_never_reach_the_output(wrapper):
    comp = wrapper
    _settle_on_good_input(comp)
    comp.mark()
    sent = {"ThPos": 0, "JointVel": 0}
    for port, cases in (("JointVel", BAD_SAMPLES), ("ThPos", BAD_THPOS)):
        for what, make in cases:
            status = comp.feeds[port].put(make(N))
            assert status == OpenRTM.PORT_OK, (port, what, status)   # stored; judged on read
            sent[port] += 1
            _settle_on_good_input(comp)   # and the good input is taken again at once
    assert comp.state() == RTC.ACTIVE_STATE
    _assert_output_safe(comp)
    for port in sent:   # one warning per port: the rest are held back for 5 s
        warning = r"WARNING: RH_HandCtrlWrapper: %s: dropped a sample" % port
        comp.wait_for(warning)          # the component's output is read as it comes
        assert comp.count(warning) == 1
        assert re.search(r"%s: dropped a sample: .*; 1 dropped since start" % port,
                         comp.since_mark())
    assert "Traceback" not in comp.output()

    # Keep sending bad samples until the rate limit lets the next warning through: it
    # counts every sample dropped since the start, and how many warnings it held back.
    def second_warning():
        for port, cases in (("JointVel", BAD_SAMPLES), ("ThPos", BAD_THPOS)):
            comp.feeds[port].put(cases[1][1](N))
            sent[port] += 1
        _settle_on_good_input(comp)
        return all(comp.count(r"%s: dropped a sample" % port) == 2 for port in sent)
    wait_until(second_warning, 15.0, interval=0.005, what="the second warning of each port")
    for port in sent:
        match = re.search(r"%s: dropped a sample: .*; (\d+) dropped since start \((\d+) similar "
                          r"not logged in the last 5 s\)" % port, comp.since_mark())
        assert match, comp.since_mark()
        dropped, held_back = int(match.group(1)), int(match.group(2))
        # all but the few that a full buffer may have overwritten unread
        assert sent[port] - 16 <= dropped <= sent[port], (port, dropped, sent[port])
        assert held_back == dropped - 2
    assert comp.state() == RTC.ACTIVE_STATE
    _assert_output_safe(comp)


def _ior_through_a_connector(port):
    """The InPort's InPortCdr, from a connector made with a PortService of our own."""
    injector = Injector(port)
    return injector, injector.inport


def _ior_through_connect_alone(port):
    """The InPort's InPortCdr, from connect() with a profile listing only that port: no
    port of our own is needed to reach put() (see docs/reliability.md, access rules)."""
    props = [nv(k, v) for k, v in data_properties("flush").items()]
    code, profile = port.connect(RTC.ConnectorProfile("lone", "", [port], props))
    assert code == RTC.RTC_OK
    ior = nv_dict(profile.properties)["dataport.corba_cdr.inport_ior"]

    class Lone:
        def close(self):
            assert port.disconnect(profile.connector_id) == RTC.RTC_OK
    return Lone(), orb().string_to_object(ior)._narrow(OpenRTM.InPortCdr)


@pytest.mark.parametrize("reach", [_ior_through_a_connector, _ior_through_connect_alone],
                         ids=["own-portservice", "connect-alone"])
def test_garbage_octets_to_put_are_answered_port_error(wrapper, reach):
    comp = wrapper
    port = comp.port("ThPos")
    before = comp.connector_count("ThPos")
    holder, inport = reach(port)
    try:
        comp.mark()
        for what, octets in GARBAGE:
            assert inport.put(octets()) == OpenRTM.PORT_ERROR, what
        assert inport.put(encode(thpos(GOOD_WIDTH, 0.25))) == OpenRTM.PORT_OK
        assert comp.count("undecodable") <= 1   # rate-limited (per port, 5 s) as well
        comp.offset = 0
        comp.wait_for(r"WARNING: rtmlite.dataports: port RH_HandCtrlWrapper0.ThPos: "
                      r"undecodable \d+-byte payload")
        assert comp.state() == RTC.ACTIVE_STATE and "Traceback" not in comp.output()
    finally:
        holder.close()
    assert comp.connector_count("ThPos") == before
    _settle_on_good_input(comp)


def test_old_length_samples_after_jointnum_changed_are_dropped(wrapper):
    comp = wrapper
    comp.mark()
    comp.set_values({"jointnum": "3"})
    comp.wait_for(r"jointnum=3 will apply at the next activation")
    _settle_on_good_input(comp)        # still 6 joints until then
    assert comp.deactivate() == RTC.RTC_OK
    assert comp.activate() == RTC.RTC_OK
    try:
        comp.wait_for(r"activated: jointnum 3")
        out = comp.taps["JointGripVel"].samples
        out.clear()
        comp.taps["Th"].samples.clear()
        comp.mark()
        expected = (r"ThPos: dropped a sample: 7 values, expected 4 \(3 joint angles \+ width\)",
                    r"JointVel: dropped a sample: 6 values, expected 3 \(3 joint velocities\)")

        def warned():   # the peer still writes 6 joints (a warning may wait out its 5 s)
            assert comp.feeds["ThPos"].put(thpos(GOOD_WIDTH, 0.25)) == OpenRTM.PORT_OK
            assert comp.feeds["JointVel"].put(GOOD_JV) == OpenRTM.PORT_OK
            return all(re.search(pattern, comp.since_mark()) for pattern in expected)
        wait_until(warned, 15.0, interval=0.005, what="warnings about the old length")
        out.wait(lambda values: len(values) > 20, 5.0, "JointGripVel samples of the new layout")
        assert all(data == [0.0] * 4 for data in out.values())   # nothing of 6-joint data
        assert comp.taps["Th"].samples.count() == 0
        _settle_on_good_input(comp, 3)   # the new layout is served
        _assert_output_safe(comp, 3)
        assert comp.state() == RTC.ACTIVE_STATE
    finally:
        comp.set_values({"jointnum": "6"})
        assert comp.deactivate() == RTC.RTC_OK
        assert comp.activate() == RTC.RTC_OK
    comp.taps["JointGripVel"].samples.clear()
    comp.taps["Th"].samples.clear()
    _settle_on_good_input(comp)

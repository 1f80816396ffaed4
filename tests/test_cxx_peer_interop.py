"""Opt-in: the component (rtmlite) with the bench's C++ OpenRTM-aist peer (bench/cxx, built
by hand against an OpenRTM-aist C++ 1.2 or 2.x) on its four data ports, wired by rtcon with
each subscription type a user can choose and as RTSystemEditor draws the connections, and
a pull connection warned of.

The peer plays RMRC and the RH unit (ThPos and JointVel out, Th and JointGripVel in) and
records every sample it receives with the sequence number the component carried back
(bench/cxxpeer.py). Skipped, with the reason, when the peer is not built."""
import os
import signal
import time

import pytest
from rtctree.rtc import RTC

import rtsupport
from bench import cxxpeer, procs
from corba_peer import nv_dict
from rh_client.naming import Naming
from rtse_client import line_drawn, port_of, rtse_connector_properties

pytestmark = pytest.mark.skipif(cxxpeer.missing_reason() is not None,
                                reason=str(cxxpeer.missing_reason()))

RUN_S = 3.0


@pytest.fixture
def pair(tmp_path, naming_service, processes):
    """The component and the C++ peer with the committed rtc.conf as the bench writes it,
    registered, not connected: (paths, component process, peer process, the peer's
    recordings file)."""
    naming = naming_service.address
    conf = procs.write_rtc_conf(str(tmp_path / "comp.conf"), naming, 1000.0)
    wrapper = processes.start([os.path.join(rtsupport.BIN, "python"),
                               os.path.join(rtsupport.REPO, "RH_HandCtrlWrapper.py"), "-f", conf],
                              env=rtsupport.child_env(RH_RTM_RUNTIME="embedded"), name="wrapper")
    out = str(tmp_path / "recordings.bin")
    conf = procs.write_rtc_conf(str(tmp_path / "peer.conf"), naming, 1000.0, component=False)
    peer = processes.start(cxxpeer.argv(conf, out, 6), cwd=str(tmp_path), name="cxx-peer")
    root = "/%s/" % naming
    paths = {"W": root + "RH_HandCtrlWrapper0.rtc", "P": root + "BenchPeer0.rtc"}
    for path in paths.values():
        rtsupport.wait_until(lambda p=path: rtsupport.rtshell("rtls", p, check=False).returncode
                             == 0 or not (wrapper.alive() and peer.alive()), 30, interval=0.2,
                             what="%s in the naming service" % path)
    assert wrapper.alive() and peer.alive(), (wrapper.output(), peer.output())
    return paths, wrapper, peer, out


def _run(pair):
    """Both active for RUN_S, then the peer's recordings."""
    _active_for_a_while(pair[0])
    return _recordings(pair)


def _active_for_a_while(paths):
    rtsupport.rtshell("rtact", paths["W"], paths["P"])
    time.sleep(RUN_S)
    rtsupport.rtshell("rtdeact", paths["W"], paths["P"])


def _recordings(pair):
    """The peer's recordings; it writes them at SIGTERM, then exits."""
    _, _, peer, out = pair
    peer.popen.send_signal(signal.SIGTERM)
    rtsupport.wait_until(lambda: os.path.exists(out), 30, what="the peer's recordings")
    return cxxpeer.load(out)


def _connect(paths, inputs, outputs):
    """rtcon's four connectors, with ``inputs``' options into the component, ``outputs``'
    out of it."""
    for src, port, dst, options in [("P", "ThPos", "W", inputs), ("P", "JointVel", "W", inputs),
                                    ("W", "Th", "P", outputs), ("W", "JointGripVel", "P", outputs)]:
        rtsupport.rtshell("rtcon", "%s:%s" % (paths[src], port), "%s:%s" % (paths[dst], port),
                          *options)


@pytest.mark.parametrize("subscription", ["flush", "new", "periodic"])
def test_every_subscription_carries_both_ways(pair, subscription):
    """ThPos comes back as Th and JointVel inside JointGripVel, with the peer's sequence
    numbers, on connectors as rtcon makes them (periodic needs a push_rate for C++)."""
    options = ["-p", "dataport.subscription_type=" + subscription]
    if subscription == "periodic":
        options += ["-p", "dataport.publisher.push_rate=1000"]
    _connect(pair[0], options, options)
    rec = _run(pair)
    assert list(rec["bad"]) == [0, 0]
    sent = set(rec["sent_seq"].tolist())
    for name in ("th_seq", "jgv_seq"):
        carried = set(rec[name].tolist()) - {0}     # 0: a cycle before the first sample
        assert len(carried) > RUN_S * 1000 * 0.5, (name, len(carried))
        assert carried <= sent, name


def test_a_pull_connection_from_the_peer_is_warned_of(pair):
    """The C++ peer's OutPorts pulled from: the component names both connectors in a
    warning, keeps running, and its outputs carry no sample of the peer's."""
    paths, wrapper, _, _ = pair
    _connect(paths, ["-p", "dataport.dataflow_type=pull"], [])
    rtsupport.wait_until(lambda: all(
        "%s: connector %s%s uses dataflow_type pull" % (port, port, port) in wrapper.output()
        for port in ("ThPos", "JointVel")), what="the two warnings")
    rec = _run(pair)
    assert len(rec["th_seq"]) == 0                  # Th is ThPos's angles: nothing came
    assert len(rec["jgv_seq"]) > 0 and set(rec["jgv_seq"].tolist()) == {0}
    assert wrapper.alive()


@pytest.mark.parametrize("from_inport", [False, True], ids=["from the OutPort", "from the InPort"])
def test_connections_drawn_as_rtse_draws_them_carry_both_ways(orb, pair, from_inport):
    """RTSE's connector properties, connect() on the port the user began to draw from, a
    line for each (the connector lists both port references on both sides), and samples
    both ways; then RTSE's disconnect on the other port removes the line."""
    paths = pair[0]
    naming = Naming(orb, pair[0]["W"].split("/")[1])
    rtcs = {key: naming.find_component(path.split("/")[-1][:-len(".rtc")])[1]
            for key, path in paths.items()}
    drawn = []
    for src, port, dst in [("P", "ThPos", "W"), ("P", "JointVel", "W"), ("W", "Th", "P"),
                           ("W", "JointGripVel", "P")]:
        out_port, in_port = port_of(rtcs[src], port), port_of(rtcs[dst], port)
        props = rtse_connector_properties(nv_dict(out_port.get_port_profile().properties),
                                          nv_dict(in_port.get_port_profile().properties))
        ports = [in_port, out_port] if from_inport else [out_port, in_port]
        code, _ = ports[0].connect(RTC.ConnectorProfile(port + "_" + port, "", ports, props))
        assert code == RTC.RTC_OK, port
        connector_id = line_drawn(orb, out_port, in_port)
        assert connector_id, "no line drawn for " + port
        drawn.append((ports[1], out_port, in_port, connector_id))
    _active_for_a_while(paths)
    for target, out_port, in_port, connector_id in drawn:
        assert target.disconnect(connector_id) == RTC.RTC_OK
        assert line_drawn(orb, out_port, in_port) is None
    rec = _recordings(pair)
    assert list(rec["bad"]) == [0, 0]
    sent = set(rec["sent_seq"].tolist())
    for name in ("th_seq", "jgv_seq"):
        carried = set(rec[name].tolist()) - {0}
        assert len(carried) > RUN_S * 1000 * 0.5 and carried <= sent, name

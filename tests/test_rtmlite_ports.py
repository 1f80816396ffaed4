"""rtmlite data and service ports over a real ORB on 127.0.0.1 (docs/openrtm-wire.md §4, §6).

Peers are our own ports, hand-written omniORBpy servants (``PeerPort``, ``Recorder``:
plain skeleton code, no rtmlite), and the same servants in a child process that is
killed or made slow. Run as a script, this file is that child: ``python FILE peer MODE``.
"""
import logging
import re
import signal
import sys
import threading
import time

import omniORB
import pytest
from omniORB import CORBA
from rtctree.rtc import RTC, RTC__POA, OpenRTM, OpenRTM__POA, SDOPackage

import cdr_vectors as vectors
import rtsupport

UUID = re.compile(r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")
PUSH = {"dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr"}
PULL = {"dataport.dataflow_type": "pull", "dataport.interface_type": "corba_cdr"}
INPORT_IOR = "dataport.corba_cdr.inport_ior"


# ---- hand-written peers (raw omniORBpy, no rtmlite) ---------------------------------------

def string_any(text):
    return CORBA.Any(CORBA.TC_string, text)


def props_of(nvlist):
    return {nv.name: nv.value.value() for nv in nvlist}


class Recorder(OpenRTM__POA.InPortCdr):
    """An InPortCdr that keeps every payload; optionally sleeps in put or answers a fixed status."""

    def __init__(self, delay=0.0, status=None):
        self.payloads = []
        self.delay = delay
        self.status = status or OpenRTM.PORT_OK

    def put(self, data):
        if self.delay:
            time.sleep(self.delay)
        self.payloads.append(bytes(data))
        return self.status


class FixedOutPortCdr(OpenRTM__POA.OutPortCdr):
    """An OutPortCdr that always answers the same (status, bytes)."""

    def __init__(self, status, data):
        self.answer = (status, data)

    def get(self):
        return self.answer


class PeerPort(RTC__POA.PortService):
    """A minimal PortService as a foreign runtime would write it: publishes fixed properties."""

    def __init__(self, publish):
        self.publish = publish
        self.profiles = {}
        self.ref = None

    def _next(self, ports):
        index = [i for i, p in enumerate(ports) if p._is_equivalent(self.ref)][0]
        return ports[index + 1] if index + 1 < len(ports) else None

    def notify_connect(self, cp):
        for name, value in self.publish.items():
            cp.properties.append(SDOPackage.NameValue(
                name, value if isinstance(value, CORBA.Any) else string_any(value)))
        code = RTC.RTC_OK
        nxt = self._next(cp.ports)
        if nxt is not None:
            code, cp = nxt.notify_connect(cp)
        self.profiles[cp.connector_id] = cp
        return code, cp

    def notify_disconnect(self, connector_id):
        cp = self.profiles.pop(connector_id, None)
        if cp is None:
            return RTC.BAD_PARAMETER
        nxt = self._next(cp.ports)
        return nxt.notify_disconnect(connector_id) if nxt is not None else RTC.RTC_OK

    def get_connector_profiles(self):
        return list(self.profiles.values())


def activate(servant):
    """Activate with the plain root POA (the same ORB singleton rtmlite uses in-process)."""
    the_orb = CORBA.ORB_init([], CORBA.ORB_ID)
    poa = the_orb.resolve_initial_references("RootPOA")
    poa.activate_object(servant)
    return poa.servant_to_reference(servant)


def deactivate(servant):
    the_orb = CORBA.ORB_init([], CORBA.ORB_ID)
    poa = the_orb.resolve_initial_references("RootPOA")
    poa.deactivate_object(poa.servant_to_id(servant))


def make_peer(servant=None, publish=None):
    """A PeerPort publishing servant's IOR as the push InPort of a connector."""
    the_orb = CORBA.ORB_init([], CORBA.ORB_ID)
    if publish is None:
        publish = {INPORT_IOR: the_orb.object_to_string(activate(servant))}
    peer = PeerPort(publish)
    peer.ref = activate(peer)
    return peer


def _peer_main(mode):
    """Child process: a PeerPort + Recorder; prints the port's IOR and serves until killed."""
    the_orb = CORBA.ORB_init(["peer", "-ORBendPoint", "giop:tcp:127.0.0.1:"], CORBA.ORB_ID)
    poa = the_orb.resolve_initial_references("RootPOA")
    poa._get_the_POAManager().activate()
    peer = make_peer(Recorder(delay=30.0 if mode == "slow" else 0.0))
    print(the_orb.object_to_string(peer.ref), flush=True)
    the_orb.run()


@pytest.fixture
def child_peer(processes):
    """start(mode) -> the PortService objref of a PeerPort in a child process."""
    started = []

    def start(mode):
        proc = processes.start([sys.executable, __file__, "peer", mode], name="peer-" + mode)
        started.append(proc)
        line = rtsupport.wait_until(
            lambda: next((text for text in proc.output().splitlines() if text.startswith("IOR:")),
                         None)
            or (None if proc.alive() else pytest.fail("peer died:\n" + proc.output())),
            what="child peer IOR")
        return proc, CORBA.ORB_init([], CORBA.ORB_ID).string_to_object(line)._narrow(RTC.PortService)
    return start


# ---- fixtures and helpers --------------------------------------------------------------------

@pytest.fixture(scope="module", autouse=True)
def orb_ready():
    from rtmlite import orb
    orb.init(["-ORBendPoint", "giop:tcp:127.0.0.1:"])


@pytest.fixture
def ports():
    """make(kind, name=...) creates an owned port; every port is finalized at teardown."""
    from rtmlite.corbaport import CorbaPort
    from rtmlite.dataports import InPort, OutPort
    made = []

    def make(kind, name="p", instance="Comp0", value=None):
        if kind is CorbaPort:
            port = CorbaPort(name)
        else:
            port = kind(name, value if value is not None else tds(0, 0, []))
        port.setOwner(None, instance)
        made.append(port)
        return port
    make.InPort, make.OutPort, make.CorbaPort = InPort, OutPort, CorbaPort
    yield make
    for port in reversed(made):
        port.finalize()


def tds(sec=0, nsec=0, data=()):
    return RTC.TimedDoubleSeq(RTC.Time(sec, nsec), list(data))


def profile(port_refs, properties, connector_id="", name="conn"):
    nvlist = [SDOPackage.NameValue(k, v if isinstance(v, CORBA.Any) else string_any(v))
              for k, v in properties.items()]
    return RTC.ConnectorProfile(name, connector_id, list(port_refs), nvlist)


def connect(initiator, members, properties, **kw):
    """connect() through CORBA on initiator with ports members (objrefs or our ports)."""
    refs = [m if isinstance(m, CORBA.Object) else m.getPortRef() for m in members]
    return initiator.getPortRef().connect(profile(refs, properties, **kw))


def wait_new(inport, timeout=5.0):
    rtsupport.wait_until(inport.isNew, timeout, interval=0.005, what="data on " + inport.getName())


def published_inport(cp):
    obj = CORBA.ORB_init([], CORBA.ORB_ID).string_to_object(props_of(cp.properties)[INPORT_IOR])
    return obj._narrow(OpenRTM.InPortCdr)


# ---- profiles ---------------------------------------------------------------------------------

def test_data_port_profiles_carry_what_rtcon_and_rtcat_read(ports):
    inport = ports(ports.InPort, "ThPos", "Hand0")
    outport = ports(ports.OutPort, "ThCmd", "Hand0")
    bare = ports.InPort("bare", tds())
    assert bare.getName() == "bare"
    prof_in = inport.getPortRef().get_port_profile()
    prof_out = outport.getPortRef().get_port_profile()
    assert (prof_in.name, prof_out.name) == ("Hand0.ThPos", "Hand0.ThCmd")
    assert prof_in.interfaces == [] and prof_in.connector_profiles == []
    assert prof_in.port_ref._is_equivalent(inport.getPortRef())
    p_in, p_out = props_of(prof_in.properties), props_of(prof_out.properties)
    assert p_in["port.port_type"] == "DataInPort" and p_out["port.port_type"] == "DataOutPort"
    for props in (p_in, p_out):
        assert props["dataport.data_type"] == "IDL:RTC/TimedDoubleSeq:1.0"
        assert set(props["dataport.dataflow_type"].split(",")) == {"push", "pull"}
        assert props["dataport.interface_type"] == "corba_cdr"
    assert p_in["dataport.subscription_type"] == "Any"
    assert {"flush", "new", "periodic"} <= set(p_out["dataport.subscription_type"].split(","))
    bare.finalize()


def test_a_non_idl_value_is_refused(ports):
    with pytest.raises(TypeError):
        ports.InPort("x", 1.0)


# ---- push and pull between our own ports ---------------------------------------------------

@pytest.mark.parametrize("subscription", ["flush", "new", "periodic", "block", "nonblock"])
@pytest.mark.parametrize("order", ["out,in", "in,out"])
@pytest.mark.parametrize("initiator", [0, 1])
def test_push_connect_transfer_disconnect(ports, subscription, order, initiator):
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    members = [outport, inport] if order == "out,in" else [inport, outport]
    code, cp = connect(members[initiator], members,
                       dict(PUSH, **{"dataport.subscription_type": subscription,
                                     "dataport.publisher.push_rate": "200"}))
    assert code == RTC.RTC_OK
    assert UUID.match(cp.connector_id)
    props = props_of(cp.properties)
    assert props["dataport.serializer.cdr.endian"] == "little,big"
    assert props[INPORT_IOR].startswith("IOR:")
    assert props["dataport.inport.data_type"] == props["dataport.outport.data_type"] \
        == "IDL:RTC/TimedDoubleSeq:1.0"
    for port in (inport, outport):
        (stored,) = port.getPortRef().get_connector_profiles()
        assert stored.connector_id == cp.connector_id
        assert port.getPortRef().get_connector_profile(cp.connector_id).connector_id == cp.connector_id

    bound = inport._value
    assert outport.write(tds(7, 8, [1.0, -2.5])) is True
    wait_new(inport)
    assert inport.read() is bound
    assert (bound.tm.sec, bound.tm.nsec, bound.data) == (7, 8, [1.0, -2.5])
    assert not inport.isNew()
    assert inport.read() is bound and bound.data == [1.0, -2.5]       # readback

    other = members[1 - initiator]
    assert other.getPortRef().disconnect(cp.connector_id) == RTC.RTC_OK
    assert inport.getConnectorProfiles() == [] and outport.getConnectorProfiles() == []
    assert outport.write() is False                                     # no connector: as OpenRTM
    assert other.getPortRef().disconnect(cp.connector_id) == RTC.BAD_PARAMETER


@pytest.mark.parametrize("order", ["out,in", "in,out"])
@pytest.mark.parametrize("endian", ["little,big", "big"])
def test_pull_reads_the_newest_value(ports, order, endian):
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    members = [outport, inport] if order == "out,in" else [inport, outport]
    code, cp = connect(members[0], members, dict(PULL, **{"dataport.serializer.cdr.endian": endian}))
    assert code == RTC.RTC_OK
    assert props_of(cp.properties)["dataport.corba_cdr.outport_ior"].startswith("IOR:")
    bound = inport._value
    assert inport.read() is bound and bound.data == []                 # BUFFER_EMPTY: unchanged
    outport.write(tds(1, 0, [1.0]))
    outport.write(tds(2, 0, [2.0, 3.0]))
    assert inport.isNew() is False                                      # OpenRTM: never for pull
    assert inport.read().data == [2.0, 3.0] and bound.tm.sec == 2
    assert inport.rejected_count == 0


def test_explicit_id_unknown_keys_and_caller_endian_are_kept(ports):
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    extra = {"x.tool.note": "keep me", "dataport.serializer.cdr.endian": "big,little",
             "dataport.subscription_type": "flush"}
    code, cp = connect(outport, [outport, inport], dict(PUSH, **extra), connector_id="my-id")
    assert code == RTC.RTC_OK and cp.connector_id == "my-id"
    for port in (inport, outport):
        stored = props_of(port.getPortRef().get_connector_profile("my-id").properties)
        assert stored["x.tool.note"] == "keep me"
        assert stored["dataport.serializer.cdr.endian"] == "big,little"
    assert list(props_of(cp.properties)).count("dataport.serializer.cdr.endian") == 1
    outport.write(tds(3, 4, [0.5]))
    wait_new(inport)
    assert inport.read().data == [0.5]                                  # big-endian both ways
    code, _ = connect(outport, [outport, inport], dict(PUSH, **extra), connector_id="my-id")
    assert code == RTC.PRECONDITION_NOT_MET


def test_second_connection_between_the_same_ports_needs_allow_dup(ports):
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    assert connect(outport, [outport, inport], PUSH)[0] == RTC.RTC_OK
    assert connect(outport, [outport, inport], PUSH)[0] == RTC.PRECONDITION_NOT_MET
    assert len(outport.getConnectorProfiles()) == len(inport.getConnectorProfiles()) == 1
    code, _ = connect(outport, [outport, inport], dict(PUSH, **{"dataport.allow_dup_connection": "YES"}))
    assert code == RTC.RTC_OK and len(inport.getConnectorProfiles()) == 2
    assert outport.write(tds(data=[4.0])) is True


def test_fan_in_limit(ports):
    inport = ports(ports.InPort, "in", "A0")
    first, second = ports(ports.OutPort, "o1", "B0"), ports(ports.OutPort, "o2", "C0")
    limited = dict(PUSH, **{"dataport.fan_in": "1"})
    assert connect(first, [first, inport], limited)[0] == RTC.RTC_OK
    assert connect(second, [second, inport], limited)[0] == RTC.PRECONDITION_NOT_MET
    assert second.getConnectorProfiles() == [] and len(inport.getConnectorProfiles()) == 1


@pytest.mark.parametrize("bad", [{"dataport.interface_type": "shared_memory"},
                                 {"dataport.dataflow_type": "duplex"},
                                 {"dataport.subscription_type": "bogus"},
                                 {"dataport.serializer.cdr.endian": "middle"},
                                 {"dataport.buffer.length": "0"},
                                 {"dataport.subscription_type": "periodic",
                                  "dataport.publisher.push_rate": "-1"}])
@pytest.mark.parametrize("order", ["out,in", "in,out"])
def test_refused_connection_leaves_nothing_behind(ports, bad, order, caplog):
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    members = [outport, inport] if order == "out,in" else [inport, outport]
    with caplog.at_level(logging.CRITICAL):
        code, _ = connect(members[0], members, dict(PUSH, **bad))
    assert code in (RTC.BAD_PARAMETER, RTC.RTC_ERROR)
    assert inport.getConnectorProfiles() == [] and outport.getConnectorProfiles() == []
    assert inport._active == () and outport._active == ()
    assert inport._connectors == {} and outport._connectors == {}


def test_unknown_ids_and_empty_profiles(ports):
    inport = ports(ports.InPort, "in", "A0")
    ref = inport.getPortRef()
    assert ref.disconnect("nope") == RTC.BAD_PARAMETER
    assert ref.notify_disconnect("nope") == RTC.BAD_PARAMETER
    empty = ref.get_connector_profile("nope")
    assert (empty.name, empty.connector_id, empty.ports, empty.properties) == ("", "", [], [])
    assert ref.connect(profile([], PUSH))[0] == RTC.BAD_PARAMETER
    assert inport.isNew() is False and inport.isEmpty() is True
    assert inport.read() is inport._value


def test_connect_and_disconnect_while_the_component_thread_writes_and_reads(ports):
    """The per-cycle path reads a snapshot: churn on ORB calls never breaks it."""
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    errors, stop, received = [], threading.Event(), []

    def cycle():
        try:
            sec = 0
            while not stop.is_set():
                sec += 1
                outport.write(tds(sec, 0, [float(sec)]))
                while inport.isNew():
                    received.append(inport.read().tm.sec)
                time.sleep(0.0005)          # a ~1 kHz component cycle, not a synchronisation
        except Exception as err:  # reported below: an exception here is the failure
            errors.append(err)
    worker = threading.Thread(target=cycle)
    worker.start()
    try:
        for round_ in range(30):
            members = [outport, inport] if round_ % 2 else [inport, outport]
            sub = ("flush", "new", "periodic")[round_ % 3]
            code, cp = connect(members[round_ % 2], members,
                               dict(PUSH, **{"dataport.subscription_type": sub}))
            assert code == RTC.RTC_OK
            count = len(received)
            rtsupport.wait_until(lambda count=count: len(received) > count,
                                 what="data in round %d" % round_)
            assert members[1].getPortRef().disconnect(cp.connector_id) == RTC.RTC_OK
    finally:
        stop.set()
        worker.join(10)
    assert errors == []
    assert received == sorted(received)
    assert inport._active == () and outport._out == ((), False, False)


# ---- buffers ----------------------------------------------------------------------------------

def test_buffer_is_fifo_and_overwrites_the_oldest(ports):
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    code, _ = connect(outport, [outport, inport], dict(PUSH, **{"dataport.buffer.length": "2"}))
    assert code == RTC.RTC_OK
    for sec in (1, 2, 3):
        assert outport.write(tds(sec)) is True
    assert [inport.read().tm.sec for _ in range(3)] == [2, 3, 3]


def test_do_nothing_policy_answers_buffer_full_and_keeps_the_connector(ports, caplog):
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    settings = {"dataport.inport.buffer.length": "2", "dataport.inport.buffer.write.full_policy": "do_nothing"}
    assert connect(inport, [inport, outport], dict(PUSH, **settings))[0] == RTC.RTC_OK
    with caplog.at_level(logging.WARNING):
        results = [outport.write(tds(sec)) for sec in (1, 2, 3, 4)]
    assert results == [True, True, False, False]
    assert "BUFFER_FULL" in caplog.text
    assert len(outport.getConnectorProfiles()) == 1
    assert [inport.read().tm.sec for _ in range(2)] == [1, 2]
    assert outport.write(tds(5)) is True


# ---- bad payloads -------------------------------------------------------------------------

def test_garbage_put_is_refused_counted_and_never_reaches_read(ports, caplog):
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    code, cp = connect(outport, [outport, inport], PUSH)
    cdr_port = published_inport(cp)
    wrong_type = bytes.fromhex("01 00 00 00 02 00 00 00 03 00 00 00")    # a TimedLong
    with caplog.at_level(logging.WARNING, logger="rtmlite.dataports"):
        assert cdr_port.put(b"\xde\xad\xbe\xef garbage") == OpenRTM.PORT_ERROR
        assert cdr_port.put(wrong_type) == OpenRTM.PORT_ERROR
        assert cdr_port.put(b"") == OpenRTM.PORT_ERROR
    assert inport.rejected_count == 3
    assert len([r for r in caplog.records if "undecodable" in r.getMessage()]) == 1   # rate-limited
    assert not inport.isNew()
    assert inport.read().data == []
    outport.write(tds(1, 2, [3.0]))
    wait_new(inport)
    assert inport.read().data == [3.0]


def test_undecodable_pull_answer_is_dropped_and_counted(ports, caplog):
    inport = ports(ports.InPort, "in", "A0")
    fake = FixedOutPortCdr(OpenRTM.PORT_OK, b"\x01\x00\x00\x00")
    ior = CORBA.ORB_init([], CORBA.ORB_ID).object_to_string(activate(fake))
    peer = make_peer(publish={"dataport.corba_cdr.outport_ior": ior})
    assert connect(inport, [inport, peer.ref], PULL)[0] == RTC.RTC_OK
    with caplog.at_level(logging.ERROR):
        assert inport.read().data == []
        assert inport.read().data == []
    assert inport.rejected_count == 2
    fake.answer = (OpenRTM.BUFFER_EMPTY, b"")
    assert inport.read().data == [] and inport.rejected_count == 2
    deactivate(fake)
    deactivate(peer)


def test_pull_peer_raising_bad_param_keeps_the_connector(ports, caplog):
    """OpenRTM-Python's OutPortCdr answers BUFFER_EMPTY with a str, which its ORB turns into
    BAD_PARAM: that must read as "no data", while a peer that is gone drops the connector."""
    inport = ports(ports.InPort, "in", "A0")

    class Flaky(OpenRTM__POA.OutPortCdr):
        error = CORBA.BAD_PARAM(omniORB.BAD_PARAM_WrongPythonType, CORBA.COMPLETED_MAYBE)

        def get(self):
            raise self.error
    flaky = Flaky()
    ior = CORBA.ORB_init([], CORBA.ORB_ID).object_to_string(activate(flaky))
    peer = make_peer(publish={"dataport.corba_cdr.outport_ior": ior})
    assert connect(inport, [inport, peer.ref], PULL)[0] == RTC.RTC_OK
    with caplog.at_level(logging.WARNING, logger="rtmlite.dataports"):
        for _ in range(3):
            assert inport.read().data == []
    assert len(inport.getConnectorProfiles()) == 1 and inport.rejected_count == 0
    assert len([r for r in caplog.records if "get() on connector" in r.getMessage()]) == 1
    Flaky.error = CORBA.OBJECT_NOT_EXIST(0, CORBA.COMPLETED_NO)
    inport.read()
    rtsupport.wait_until(lambda: not inport.getConnectorProfiles(), what="connector dropped")
    deactivate(flaky)
    deactivate(peer)


def test_wrong_value_type_is_not_written(ports, caplog):
    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    connect(outport, [outport, inport], PUSH)
    with caplog.at_level(logging.ERROR):
        assert outport.write(RTC.TimedLong(RTC.Time(1, 2), 3)) is False
    assert not inport.isNew()
    assert len(outport.getConnectorProfiles()) == 1


# ---- an independent peer receives our bytes ----------------------------------------------

@pytest.mark.parametrize("endian, expected", [("little,big", "TDS_LITTLE"), ("big,little", "TDS_BIG")])
def test_foreign_inportcdr_receives_openrtm_bytes(ports, endian, expected):
    recorder = Recorder()
    peer = make_peer(recorder)
    outport = ports(ports.OutPort, "out", "B0")
    code, cp = connect(outport, [outport, peer.ref],
                       dict(PUSH, **{"dataport.serializer.cdr.endian": endian,
                                     "dataport.subscription_type": "flush"}))
    assert code == RTC.RTC_OK
    assert outport.write(vectors.tds()) is True
    (payload,) = recorder.payloads
    assert vectors.masked(payload) == vectors.masked(getattr(vectors, expected))
    assert outport.getPortRef().disconnect(cp.connector_id) == RTC.RTC_OK
    assert peer.profiles == {}
    deactivate(recorder)
    deactivate(peer)


@pytest.mark.parametrize("publish", ["ref_only", "mangled_ref"])
def test_foreign_inport_published_as_ref_or_with_a_mangled_ref(ports, publish):
    recorder = Recorder()
    ref = activate(recorder)
    if publish == "ref_only":
        published = {"dataport.corba_cdr.inport_ref": CORBA.Any(OpenRTM._tc_InPortCdr, ref)}
    else:  # what OpenRTM-aist-Python 2.x does to *_ref values (docs/openrtm-wire.md §4.3)
        published = {INPORT_IOR: CORBA.ORB_init([], CORBA.ORB_ID).object_to_string(ref),
                     "dataport.corba_cdr.inport_ref": "<OpenRTM._objref_InPortCdr object at 0x7f>"}
    peer = make_peer(publish=published)
    outport = ports(ports.OutPort, "out", "B0")
    assert connect(outport, [outport, peer.ref], PUSH)[0] == RTC.RTC_OK
    assert outport.write(tds(1, 1, [1.0])) is True
    assert len(recorder.payloads) == 1
    deactivate(recorder)
    deactivate(peer)


def test_foreign_writer_reaches_our_inport(ports):
    """A foreign OutPort side: a PeerPort starting the chain, bytes put by hand."""
    inport = ports(ports.InPort, "in", "A0")
    peer = make_peer(publish={})
    code, cp = peer.ref.notify_connect(profile([peer.ref, inport.getPortRef()],
                                               dict(PUSH, **{"dataport.serializer.cdr.endian": "big"}),
                                               connector_id="foreign-1"))
    assert code == RTC.RTC_OK
    assert published_inport(cp).put(vectors.TDS_BIG) == OpenRTM.PORT_OK
    assert inport.read().data == [1.0, -2.5] and inport._value.tm.sec == 0x11223344
    assert peer.ref.notify_disconnect("foreign-1") == RTC.RTC_OK
    assert inport.getConnectorProfiles() == []
    with pytest.raises(CORBA.OBJECT_NOT_EXIST):                      # servant gone with the connector
        published_inport(cp).put(vectors.TDS_BIG)
    deactivate(peer)


# ---- dead and slow peers --------------------------------------------------------------------

@pytest.mark.parametrize("subscription", ["flush", "new"])
def test_deactivated_peer_is_dropped_and_logged_once(ports, subscription, caplog):
    recorder = Recorder()
    peer = make_peer(recorder)
    outport = ports(ports.OutPort, "out", "B0")
    assert connect(outport, [outport, peer.ref],
                   dict(PUSH, **{"dataport.subscription_type": subscription}))[0] == RTC.RTC_OK
    deactivate(recorder)
    with caplog.at_level(logging.WARNING, logger="rtmlite"):
        outport.write(tds(1))
        rtsupport.wait_until(lambda: not outport.getConnectorProfiles(), what="connector dropped")
        for _ in range(5):
            assert outport.write(tds(2)) is False
    assert len([r for r in caplog.records if "lost" in r.getMessage()]) == 1
    assert peer.profiles == {}                                          # the chain was told
    deactivate(peer)


@pytest.mark.parametrize("subscription", ["flush", "new"])
def test_killed_peer_process_is_dropped_quickly(ports, child_peer, subscription, caplog):
    proc, peer_ref = child_peer("record")
    outport = ports(ports.OutPort, "out", "B0")
    assert connect(outport, [outport, peer_ref],
                   dict(PUSH, **{"dataport.subscription_type": subscription}))[0] == RTC.RTC_OK
    assert outport.write(tds(1)) is True
    proc.stop(sig=signal.SIGKILL)
    with caplog.at_level(logging.WARNING, logger="rtmlite"):
        started = time.monotonic()
        outport.write(tds(2))
        assert time.monotonic() - started < 1.0
        rtsupport.wait_until(lambda: not outport.getConnectorProfiles(), what="connector dropped")
    assert outport.write(tds(3)) is False


def test_slow_remote_peer_costs_a_flush_writer_one_timeout(ports, child_peer, caplog):
    _, peer_ref = child_peer("slow")
    outport = ports(ports.OutPort, "out", "B0")
    assert connect(outport, [outport, peer_ref],
                   dict(PUSH, **{"dataport.subscription_type": "flush",
                                 "dataport.corba_cdr.call_timeout": "0.2"}))[0] == RTC.RTC_OK
    with caplog.at_level(logging.WARNING, logger="rtmlite"):
        started = time.monotonic()
        assert outport.write(tds(1)) is False
        elapsed = time.monotonic() - started
    assert 0.15 < elapsed < 2.0                                           # bounded by the timeout
    rtsupport.wait_until(lambda: not outport.getConnectorProfiles(), what="connector dropped")
    started = time.monotonic()
    assert outport.write(tds(2)) is False
    assert time.monotonic() - started < 0.05


def test_slow_peer_never_blocks_a_new_writer(ports):
    recorder = Recorder(delay=0.5)
    peer = make_peer(recorder)
    outport = ports(ports.OutPort, "out", "B0")
    assert connect(outport, [outport, peer.ref],
                   dict(PUSH, **{"dataport.subscription_type": "new"}))[0] == RTC.RTC_OK
    started = time.monotonic()
    for sec in range(200):
        assert outport.write(tds(sec)) is True
    assert time.monotonic() - started < 0.5                               # one put alone takes 0.5 s
    rtsupport.wait_until(lambda: recorder.payloads and
                         recorder.payloads[-1][:4] == (199).to_bytes(4, "little"),
                         what="the newest value to arrive")
    assert len(recorder.payloads) < 10                                    # skipped, not queued
    deactivate(peer)


def test_periodic_sends_only_the_newest_value_at_the_push_rate(ports):
    recorder = Recorder()
    peer = make_peer(recorder)
    outport = ports(ports.OutPort, "out", "B0")
    assert connect(outport, [outport, peer.ref],
                   dict(PUSH, **{"dataport.subscription_type": "periodic",
                                 "dataport.push_rate": "20"}))[0] == RTC.RTC_OK
    for sec in range(50):
        outport.write(tds(sec))
    rtsupport.wait_until(lambda: recorder.payloads and
                         recorder.payloads[-1][:4] == (49).to_bytes(4, "little"), what="newest")
    assert len(recorder.payloads) <= 3
    deactivate(recorder)
    deactivate(peer)


def test_dead_peer_port_is_disconnected_when_a_tool_looks(ports):
    inport = ports(ports.InPort, "in", "A0")
    peer = make_peer(publish={})
    code, _ = peer.ref.notify_connect(profile([peer.ref, inport.getPortRef()], PUSH, connector_id="c1"))
    assert code == RTC.RTC_OK and len(inport.getConnectorProfiles()) == 1
    deactivate(peer)
    # The check runs in the background (a profile call never waits for a peer): the
    # connector is gone from one of the next answers.
    port = inport.getPortRef()
    rtsupport.wait_until(lambda: port.get_port_profile().connector_profiles == [], 5.0,
                         interval=0.01, what="the dead peer's connector dropped")
    assert inport._active == ()


# ---- service ports ----------------------------------------------------------------------------

class Provider(RTC__POA.ExecutionContext):
    """Any IDL interface serves as the provided service; ExecutionContext has a simple getter."""

    def get_rate(self):
        return 42.0


@pytest.fixture
def service_pair(ports):
    from rtmlite.corbaport import CorbaConsumer
    provider_port = ports(ports.CorbaPort, "svc", "Prov0")
    consumer_port = ports(ports.CorbaPort, "req", "Cons0")
    consumer = CorbaConsumer(interfaceType=RTC.ExecutionContext)
    assert provider_port.registerProvider("ctrl0", "ExecutionContext", Provider())
    assert consumer_port.registerConsumer("ctrl0", "ExecutionContext", consumer)
    return provider_port, consumer_port, consumer


def test_service_port_profile(service_pair):
    provider_port, consumer_port, _ = service_pair
    prof = provider_port.getPortRef().get_port_profile()
    assert props_of(prof.properties)["port.port_type"] == "CorbaPort"
    assert [(i.instance_name, i.type_name, i.polarity) for i in prof.interfaces] == \
        [("ctrl0", "ExecutionContext", RTC.PROVIDED)]
    assert [i.polarity for i in consumer_port.getPortProfile().interfaces] == [RTC.REQUIRED]
    assert not provider_port.registerProvider("ctrl0", "ExecutionContext", Provider())


@pytest.mark.parametrize("order", ["consumer,provider", "provider,consumer"])
def test_consumer_calls_provider_only_while_active(service_pair, order):
    provider_port, consumer_port, consumer = service_pair
    members = [consumer_port, provider_port] if order == "consumer,provider" \
        else [provider_port, consumer_port]
    code, cp = connect(members[0], members, {"port.port_type": "CorbaPort"})
    assert code == RTC.RTC_OK
    props = props_of(cp.properties)
    new_form = props["Prov0.port.svc.provided.ExecutionContext.ctrl0"]
    assert new_form == props["port.ExecutionContext.ctrl0"] and new_form.startswith("IOR:")
    with pytest.raises(CORBA.OBJECT_NOT_EXIST):
        consumer._ptr().get_rate()
    provider_port.activateInterfaces()
    assert consumer._ptr().get_rate() == 42.0
    provider_port.deactivateInterfaces()
    with pytest.raises(CORBA.OBJECT_NOT_EXIST):
        consumer._ptr().get_rate()
    provider_port.activateInterfaces()
    assert consumer._ptr().get_rate() == 42.0                            # same IOR, again reachable
    assert members[1].getPortRef().disconnect(cp.connector_id) == RTC.RTC_OK
    assert consumer._ptr() is None


def test_explicit_required_mapping_and_nil(ports):
    from rtmlite.corbaport import CorbaConsumer
    provider_port = ports(ports.CorbaPort, "svc", "Prov0")
    consumer_port = ports(ports.CorbaPort, "req", "Cons0")
    assert provider_port.registerProvider("ctrlA", "ExecutionContext", Provider())
    mapped, unset = CorbaConsumer(RTC.ExecutionContext), CorbaConsumer(RTC.ExecutionContext)
    assert consumer_port.registerConsumer("other", "ExecutionContext", mapped)
    assert consumer_port.registerConsumer("unset", "ExecutionContext", unset)
    provider_port.activateInterfaces()
    code, _ = connect(consumer_port, [consumer_port, provider_port], {
        "Cons0.port.req.required.ExecutionContext.other": "Prov0.port.svc.provided.ExecutionContext.ctrlA",
        "port.ExecutionContext.unset": "nil"})
    assert code == RTC.RTC_OK
    assert mapped._ptr().get_rate() == 42.0
    assert unset._ptr() is None


def test_strict_connection_fails_without_a_provider(service_pair):
    _, consumer_port, consumer = service_pair
    from rtmlite.corbaport import CorbaPort
    lonely = CorbaPort("none")
    lonely.setOwner(None, "X0")
    try:
        code, _ = connect(consumer_port, [consumer_port, lonely],
                          {"port.connection.strictness": "strict"})
        assert code == RTC.RTC_ERROR
        assert consumer_port.getConnectorProfiles() == [] and lonely.getConnectorProfiles() == []
        assert connect(consumer_port, [consumer_port, lonely], {})[0] == RTC.RTC_OK   # best_effort
        assert consumer._ptr() is None
    finally:
        lonely.finalize()


def test_finalize_deactivates_the_port_and_its_providers(ports):
    from rtmlite.corbaport import CorbaPort
    port = CorbaPort("svc")
    port.setOwner(None, "F0")
    assert port.registerProvider("ctrl0", "ExecutionContext", Provider())
    port.activateInterfaces()
    ref = port.getPortRef()
    provided = CORBA.ORB_init([], CORBA.ORB_ID).string_to_object(
        port._providers[0].ior)._narrow(RTC.ExecutionContext)
    assert provided.get_rate() == 42.0
    port.finalize()
    for call in (ref.get_port_profile, provided.get_rate):
        with pytest.raises(CORBA.OBJECT_NOT_EXIST):
            call()


if __name__ == "__main__" and sys.argv[1:2] == ["peer"]:
    _peer_main(sys.argv[2])


# ---- OpenRTM's listener API (listeners.py) ------------------------------------------------

@pytest.mark.parametrize("subscription", ["flush", "new"])
def test_connector_listeners_are_called_at_openrtms_points(ports, subscription):
    from rtmlite import listeners as L
    from rtmlite.cdr import unmarshal
    D, E = L.ConnectorDataListenerType, L.ConnectorListenerType
    seen = []
    lock = threading.Lock()

    class Value(L.ConnectorDataListenerT):
        def __init__(self, where):
            self.where = where

        def __call__(self, info, data):
            with lock:
                seen.append((self.where, info.id, list(data.data)))
            return L.ConnectorListenerStatus.NO_CHANGE, data

    class Raw(L.ConnectorDataListener):
        def __call__(self, info, cdrdata):
            with lock:
                seen.append(("raw-send", info.id, bytes(cdrdata)))
            return L.ConnectorListenerStatus.NO_CHANGE, cdrdata

    class Plain(L.ConnectorListener):
        def __init__(self, where):
            self.where = where

        def __call__(self, info):
            with lock:
                seen.append((self.where, info.id, info.properties.getProperty("subscription_type")))

    class Broken(L.ConnectorDataListenerT):
        def __call__(self, info, data):
            raise RuntimeError("listener bug")

    inport, outport = ports(ports.InPort, "in", "A0"), ports(ports.OutPort, "out", "B0")
    inport.addConnectorDataListener(D.ON_RECEIVED, Broken())        # logged, others still run
    inport.addConnectorDataListener(D.ON_RECEIVED, Value("received"))
    inport.addConnectorDataListener(D.ON_BUFFER_WRITE, Value("buffered"))
    inport.addConnectorDataListener(D.ON_BUFFER_READ, Value("read"))
    inport.addConnectorListener(E.ON_BUFFER_EMPTY, Plain("empty"))
    inport.addConnectorListener(E.ON_CONNECT, Plain("in-connect"))
    inport.addConnectorListener(E.ON_DISCONNECT, Plain("in-disconnect"))
    outport.addConnectorDataListener(D.ON_SEND, Raw())
    outport.addConnectorDataListener(D.ON_RECEIVED, Value("delivered"))
    code, cp = connect(outport, [outport, inport], dict(PUSH, **{"dataport.subscription_type": subscription}))
    assert code == RTC.RTC_OK
    cid = cp.connector_id
    assert ("in-connect", cid, subscription) in seen
    assert outport.write(tds(1, 2, [0.5])) is True
    wait_new(inport)
    inport.read()
    inport.read()
    rtsupport.wait_until(lambda: any(s[0] == "delivered" for s in seen), 5.0, what="ON_RECEIVED on the OutPort")
    in_order = [("received", cid, [0.5]), ("buffered", cid, [0.5]), ("read", cid, [0.5]),
                ("empty", cid, subscription)]
    assert [s for s in seen if s in in_order] == in_order
    assert ("delivered", cid, [0.5]) in seen
    (raw,) = [s for s in seen if s[0] == "raw-send"]
    assert raw[1] == cid and unmarshal(outport._tc, raw[2], True).data == [0.5]
    inport.removeConnectorDataListener(D.ON_RECEIVED, inport._listeners.data[D.ON_RECEIVED][1])
    before = len(seen)
    assert inport.getPortRef().disconnect(cid) == RTC.RTC_OK
    assert seen[before:] == [("in-disconnect", cid, subscription)]

"""InPort / OutPort with OpenRTM's ``corba_cdr`` transport, push and pull (docs/openrtm-wire.md §4, §5).

Push: the InPort publishes one ``OpenRTM::InPortCdr`` servant per connector; the OutPort
calls ``put`` on it. Pull: the OutPort publishes one ``OpenRTM::OutPortCdr`` servant per
connector; the InPort calls ``get`` in ``read()``.

Per-cycle path (``write``, ``isNew``/``read``): each port keeps an immutable tuple of its
live connectors, replaced under the port lock on connect/disconnect, so the component's
thread reads it without locking and allocates nothing but the payload.

Choices beyond OpenRTM (documented in the port docstrings): an InPort decodes each
payload when it arrives and answers ``PORT_ERROR`` to bytes it cannot decode (OpenRTM
answers ``PORT_OK`` and fails later); calls to peers are time-bounded
(``dataport.corba_cdr.call_timeout``); a peer that fails a call is disconnected in a
helper thread so the writer never waits for the disconnect chain.
"""
import collections
import functools
import logging
import threading
import time

import omniORB
from omniORB import CORBA
from rtctree.rtc import RTC, OpenRTM, OpenRTM__POA

from rtmlite import cdr, nvutil, orb
from rtmlite.listeners import (
    ConnectorDataListenerType as DataEvent,
    ConnectorInfo,
    ConnectorListenerType as Event,
    ListenerTable,
)
from rtmlite.portbase import PortBase, set_call_timeout, start_helper
from rtmlite.ratelimit import RateLimitedLog

_log = logging.getLogger(__name__)

INTERFACE_TYPE = "corba_cdr"
DATAFLOW_TYPES = "push,pull"
PUBLISHERS = "block,flush,new,nonblock,periodic"   # 2.x names; block = flush, nonblock = new
_PUBLISHER_ALIASES = {"flush": "flush", "block": "flush", "new": "new", "nonblock": "new",
                      "periodic": "periodic"}
DEFAULT_BUFFER_LENGTH = 8        # OpenRTM's RingBuffer default
DEFAULT_FAN = 100                # OpenRTM's fan_in / fan_out default
SYNC_CALL_TIMEOUT = 0.1          # s: calls made in the component's thread (flush put, pull get)
ASYNC_CALL_TIMEOUT = 1.0         # s: calls made by a publisher thread (new, periodic)
DEFAULT_PUSH_RATE = 1000.0       # Hz, OpenRTM-Python's PublisherPeriodic default
CALL_TIMEOUT_KEY = "corba_cdr.call_timeout"   # dataport.corba_cdr.call_timeout, seconds
# port.data_type_form: how dataport.data_type is advertised (see _DataPort.init)
DATA_TYPE_FORMS = ("repository_id", "openrtm1")
# Exceptions meaning the peer is unreachable or gone (a call timeout is a TRANSIENT).
PEER_GONE = (CORBA.TRANSIENT, CORBA.OBJECT_NOT_EXIST, CORBA.COMM_FAILURE, CORBA.INV_OBJREF)
_PORT_OK = OpenRTM.PORT_OK


def connector_view(config, properties, side):
    """A connector's settings as the port on side ("inport"/"outport") reads them (§4.4).

    Port configuration, overlaid with ``dataport.*``, overlaid with ``dataport.<side>.*``;
    keys lose those prefixes (``buffer.length``, ``serializer.cdr.endian``, ...).
    """
    view = dict(config)
    own_prefix = "dataport.%s." % side
    own = {}
    for name, text in nvutil.to_dict(properties).items():
        if name.startswith(own_prefix):
            own[name[len(own_prefix):]] = text
        elif name.startswith("dataport."):
            view[name[len("dataport."):]] = text
    view.update(own)
    return view


def _positive(view, key, default, kind=float):
    text = view.get(key, "")
    if not text.strip():
        return default
    value = kind(text)  # ValueError for junk
    if value <= 0:
        raise ValueError("%s must be > 0, got %r" % (key, text))
    return value


def _call(method, *args):
    """One CORBA call, retried once when the reply was lost in transit (as OpenRTM-Python)."""
    try:
        return method(*args)
    except CORBA.COMM_FAILURE as err:
        if err.minor != omniORB.COMM_FAILURE_WaitingForReply:
            raise
        return method(*args)


def _put_invoker(ref):
    """ref.put as a callable taking the argument tuple, for the per-cycle path: omniORBpy's
    generated stub only forwards to ``ref._obj.invoke("put", descriptor, args)``, so the
    invoker is that bound C method (no Python frame per call); the stub otherwise. The
    call timeout set on ref applies either way (it is the same object reference)."""
    obj = getattr(ref, "_obj", None)
    descriptor = getattr(OpenRTM.InPortCdr, "_d_put", None)
    if descriptor is not None and callable(getattr(obj, "invoke", None)):
        return functools.partial(obj.invoke, "put", descriptor)
    return lambda args: ref.put(*args)


def _peer_ref(properties, stem, interface):
    """The peer's InPortCdr/OutPortCdr: ``dataport.corba_cdr.<stem>_ior`` first, ``_ref`` second."""
    ior = nvutil.find_value(properties, "dataport.corba_cdr.%s_ior" % stem)
    obj = None
    if isinstance(ior, str) and ior.startswith("IOR:"):
        try:
            obj = orb.orb().string_to_object(ior)
        except CORBA.Exception as err:
            _log.warning("unusable dataport.corba_cdr.%s_ior (%s); trying %s_ref", stem, err, stem)
    if obj is None:
        ref = nvutil.find_value(properties, "dataport.corba_cdr.%s_ref" % stem)
        if isinstance(ref, CORBA.Object):
            obj = ref
    if obj is None:
        raise ValueError("no dataport.corba_cdr.%s_ior (or _ref) in the connector profile" % stem)
    return obj._unchecked_narrow(interface)


def _publish_ref(properties, stem, ref, typecode):
    nvutil.set_value(properties, "dataport.corba_cdr.%s_ior" % stem, orb.orb().object_to_string(ref))
    nvutil.set_value(properties, "dataport.corba_cdr.%s_ref" % stem, CORBA.Any(typecode, ref))


class _DataPort(PortBase):
    """Shared by InPort and OutPort: profile properties, endian, connector bookkeeping."""

    _side = None      # "inport" / "outport": which dataport.<side>.* node overrides
    _fan_key = None   # "fan_in" / "fan_out"

    def __init__(self, name, value, port_type, subscription_types):
        PortBase.__init__(self, name)
        self._value = value
        self._tc = cdr.typecode_of(value)
        self._data_type = cdr.repository_id(value)
        self._type_names = (self._data_type, cdr.type_name(value))
        for key, text in (("port.port_type", port_type),
                          ("dataport.data_type", self._data_type),
                          ("dataport.subscription_type", subscription_types),
                          ("dataport.dataflow_type", DATAFLOW_TYPES),
                          ("dataport.interface_type", INTERFACE_TYPE),
                          ("dataport.marshaling_types", "cdr")):
            self.addProperty(key, text)
        self._connectors = {}   # connector_id -> connector, from publish/subscribe to unsubscribe
        self._active = ()       # live connectors, the per-cycle path's snapshot
        self._listeners = ListenerTable(self, self._tc)

    def name(self):
        """The bare port name (OpenRTM's InPort.name())."""
        return self._name

    def init(self, prop):
        """Port configuration (PortBase.init), plus ``data_type_form`` (the component's
        ``port.data_type_form``): ``repository_id`` (default) advertises
        ``IDL:RTC/TimedDoubleSeq:1.0`` as OpenRTM 1.1+ does; ``openrtm1`` makes the port pair
        with OpenRTM 1.0 ports under rtshell's rtcon, which copies the source's
        ``dataport.data_type`` and needs it in the destination's comma list: an OutPort
        advertises the type name 1.0 uses (``TimedDoubleSeq``), an InPort both forms."""
        PortBase.init(self, prop)
        form = self._config.pop("data_type_form", "").strip() or DATA_TYPE_FORMS[0]
        if form not in DATA_TYPE_FORMS:
            _log.error("port %s: port.data_type_form %r is not one of %s; using %s", self._profile_name,
                       form, ", ".join(DATA_TYPE_FORMS), DATA_TYPE_FORMS[0])
            form = DATA_TYPE_FORMS[0]
        advertised = self._data_type
        if form == "openrtm1":
            advertised = cdr.type_name(self._value) if self._side == "outport" else ",".join(
                reversed(self._type_names))
        self.addProperty("dataport.data_type", advertised)

    # ---- OpenRTM's listener API (listeners.py) -------------------------------------
    def addConnectorDataListener(self, listener_type, listener):
        self._listeners.add(self._listeners.data, listener_type, listener)

    def removeConnectorDataListener(self, listener_type, listener):
        self._listeners.remove(self._listeners.data, listener_type, listener)

    def addConnectorListener(self, listener_type, listener):
        self._listeners.add(self._listeners.plain, listener_type, listener)

    def removeConnectorListener(self, listener_type, listener):
        self._listeners.remove(self._listeners.plain, listener_type, listener)

    # ---- connector bookkeeping ---------------------------------------------------
    def _snapshot_changed(self, active):
        """Subclasses derive per-cycle data from the new snapshot (called under the lock)."""

    def _go_live(self, conn, cp):
        conn.info = ConnectorInfo.from_profile(cp, orb.orb())
        with self._lock:
            self._connectors[conn.id] = conn
            if conn not in self._active:
                self._active = self._active + (conn,)
                self._snapshot_changed(self._active)
        self._listeners.notify(Event.ON_CONNECT, conn.info)

    def _take_offline(self, conn):
        """Remove conn from the snapshot; False when it was not (or no longer) in it."""
        with self._lock:
            if conn not in self._active:
                return False
            self._active = tuple(c for c in self._active if c is not conn)
            self._snapshot_changed(self._active)
            return True

    def _connection_lost(self, conn, err):
        """A call to the peer failed: drop the connector now, disconnect the chain in the background."""
        if not self._take_offline(conn):
            return
        _log.warning("port %s: connector %s lost (%s); disconnecting it",
                     self._profile_name, conn.id, err)
        start_helper(self.disconnect, (conn.id,), "rtmlite-drop-%s" % conn.id[:8])

    # ---- PortBase hooks -------------------------------------------------------------
    def _prepare_connect(self, cp):
        nvutil.set_default(cp.properties, cdr.ENDIAN_KEY, cdr.DEFAULT_ENDIAN)

    def _check_connect(self, cp):
        nvutil.set_default(cp.properties, "dataport.%s.data_type" % self._side, self._data_type)
        view = connector_view(self._config, cp.properties, self._side)
        try:
            limit = _positive(view, self._fan_key, DEFAULT_FAN, int)
        except ValueError as err:
            _log.error("port %s: %s", self._profile_name, err)
            return RTC.BAD_PARAMETER
        with self._lock:
            count = len(self._profiles)
        if count >= limit:
            _log.error("port %s: %s %d reached", self._profile_name, self._fan_key, limit)
            return RTC.PRECONDITION_NOT_MET
        data_type = view.get("data_type", "")
        if data_type and data_type not in self._type_names:
            _log.warning("port %s: connector %s declares data type %s, the port carries %s",
                         self._profile_name, cp.connector_id, data_type, self._data_type)
        return RTC.RTC_OK

    def _settings(self, cp):
        """(view, dataflow, little_endian) of cp; ValueError for what we do not support."""
        view = connector_view(self._config, cp.properties, self._side)
        interface = view.get("interface_type", "").strip().lower()
        if interface != INTERFACE_TYPE:
            raise ValueError("interface_type %r not supported (only %s)" % (interface, INTERFACE_TYPE))
        flow = view.get("dataflow_type", "").strip().lower()
        if flow not in ("push", "pull"):
            raise ValueError("dataflow_type %r not supported (push or pull)" % flow)
        marshaling = view.get("marshaling_type", "cdr").strip().lower()
        if marshaling != "cdr":
            raise ValueError("marshaling_type %r not supported (only cdr)" % marshaling)
        return view, flow, cdr.negotiate_endian(view)

    def _with_settings(self, step, cp):
        try:
            view, flow, little = self._settings(cp)
            return step(cp, view, flow, little)
        except ValueError as err:
            _log.error("port %s: connector %s refused: %s", self._profile_name, cp.connector_id, err)
            return RTC.BAD_PARAMETER

    def _publish_interfaces(self, cp):
        return self._with_settings(self._publish, cp)

    def _subscribe_interfaces(self, cp):
        return self._with_settings(self._subscribe, cp)

    def _unsubscribe_interfaces(self, cp):
        with self._lock:
            conn = self._connectors.pop(cp.connector_id, None)
        if conn is not None:
            self._take_offline(conn)
            self._listeners.notify(Event.ON_DISCONNECT, conn.info)
            conn.close()

    def _release(self):
        with self._lock:
            leftovers = list(self._connectors.values())
            self._connectors.clear()
            self._active = ()
            self._snapshot_changed(())
        for conn in leftovers:
            conn.close()

    def _publish(self, cp, view, flow, little):
        raise NotImplementedError

    def _subscribe(self, cp, view, flow, little):
        raise NotImplementedError


# ---- InPort -------------------------------------------------------------------------------

class _PushInConnector(OpenRTM__POA.InPortCdr):
    """The InPortCdr servant of one push connector: decode on arrival, keep a ring buffer.

    FIFO like OpenRTM's RingBuffer: read() takes the oldest unread sample; a full buffer
    drops its oldest (``overwrite``) or refuses with BUFFER_FULL (``do_nothing``).
    Decoding here, on the ORB thread, rather than at read() (as OpenRTM does) lets put
    answer truthfully (PORT_ERROR for bytes that are not this type), keeps garbage out of
    the buffer, and leaves no unmarshalling in the component's thread.
    """

    def __init__(self, port, cp, little, length, overwrite):
        self.id = cp.connector_id
        self.info = ConnectorInfo.from_profile(cp, orb.orb())   # completed when it goes live
        self._port = port
        self._events = port._listeners
        self._tc = port._tc
        self._unmarshal = cdr.unmarshaller(port._tc)
        self.little = self._little = little
        self._buffer = collections.deque(maxlen=length)
        self.readable = self._buffer.__len__   # unread samples; C, no frame per isNew()
        self._overwrite = overwrite
        self._full_lock = threading.Lock()
        self.ref = orb.activate(self)

    def put(self, data):
        """The servant's operation. The per-sample path (decode, buffer, the listener
        tests) is written out here: it runs for every sample of every connector."""
        try:
            try:
                value = self._unmarshal(data, self._little)
            except Exception as err:
                self._port._reject("undecodable %d-byte payload on connector %s: %s",
                                   len(data), self.id, err)
                self._event(DataEvent.ON_RECEIVER_ERROR, None, data)
                return OpenRTM.PORT_ERROR
            listening = self._events.data
            if listening[DataEvent.ON_RECEIVED]:
                self._event(DataEvent.ON_RECEIVED, value, data)
            buffer = self._buffer
            if self._overwrite:
                if listening[DataEvent.ON_BUFFER_OVERWRITE] and len(buffer) >= buffer.maxlen:
                    self._event(DataEvent.ON_BUFFER_OVERWRITE, value, data)
                buffer.append(value)
                if listening[DataEvent.ON_BUFFER_WRITE]:
                    self._event(DataEvent.ON_BUFFER_WRITE, value, data)
                return _PORT_OK
            with self._full_lock:
                full = len(buffer) >= buffer.maxlen
                if not full:
                    buffer.append(value)
            if full:
                self._event(DataEvent.ON_BUFFER_FULL, value, data)
                self._event(DataEvent.ON_RECEIVER_FULL, value, data)
                return OpenRTM.BUFFER_FULL
            self._event(DataEvent.ON_BUFFER_WRITE, value, data)
            return OpenRTM.PORT_OK
        except Exception:
            _log.exception("port %s: put on connector %s failed", self._port.getName(), self.id)
            return OpenRTM.UNKNOWN_ERROR

    def _event(self, kind, value, data):
        if self._events.data[kind]:
            self._events.notify_data(kind, self.info, self._little, value, data)

    def take(self):
        buffer = self._buffer   # one reader: non-empty here stays non-empty until popleft
        return buffer.popleft() if buffer else None

    def close(self):
        orb.deactivate(self)


class _PullInConnector:
    """Calls the peer's OutPortCdr.get() once per read(), as OpenRTM does."""

    def __init__(self, port, connector_id, ref, little, timeout):
        self.id = connector_id
        self.info = None        # set when it goes live
        self.little = little
        self._port = port
        self._tc = port._tc
        self._little = little
        self._ref = ref
        set_call_timeout(ref, timeout)

    def readable(self):
        """Always 0: OpenRTM's pull connector never reports unread data to isNew()."""
        return 0

    def take(self):
        try:
            status, data = _call(self._ref.get)
        except PEER_GONE as err:
            self._port._connection_lost(self, err)
            return None
        except Exception as err:
            # OpenRTM-Python answers BUFFER_EMPTY with a str where octets belong, so its
            # ORB sends BAD_PARAM instead: a failed read, not a lost peer.
            self._port._failed_get(self, err)
            return None
        if status != OpenRTM.PORT_OK:
            return None
        try:
            return cdr.unmarshal(self._tc, data, self._little)
        except Exception as err:
            self._port._reject("undecodable %d-byte payload from connector %s: %s",
                               len(data), self.id, err)
            return None

    def close(self):
        """Nothing was activated for a pull consumer."""


class InPort(_DataPort):
    """Receives data; ``read()`` updates the value given at construction in place and returns it.

    OpenRTM semantics: only the first connector is read; ``isNew()`` is True while that
    connector's buffer holds unread samples (always False for pull, as in OpenRTM); when
    nothing is new ``read()`` leaves the value as it was (``readback``). Samples that
    cannot be decoded are dropped and counted in ``rejected_count`` (a push peer sees
    ``PORT_ERROR``).

    Connector properties read (``dataport.`` or ``dataport.inport.``): ``buffer.length``
    (default 8), ``buffer.write.full_policy`` (``overwrite`` default, ``do_nothing``;
    ``block`` acts as ``do_nothing``), ``corba_cdr.call_timeout`` (pull get, default 0.1 s).
    """

    _side = "inport"
    _fan_key = "fan_in"

    def __init__(self, name, value):
        _DataPort.__init__(self, name, value, "DataInPort", "Any")
        self._rejected = 0
        self._count_lock = threading.Lock()
        self._reject_log = RateLimitedLog(_log)
        self._get_log = RateLimitedLog(_log)

    @property
    def rejected_count(self):
        """Samples dropped because they could not be decoded as this port's type."""
        return self._rejected

    def _reject(self, msg, *args):
        with self._count_lock:
            self._rejected += 1
        self._reject_log.warning("port %s: " + msg, self._profile_name, *args)

    def _failed_get(self, conn, err):
        self._get_log.warning("port %s: get() on connector %s failed: %s", self._profile_name,
                              conn.id, err)

    def isNew(self):
        active = self._active
        return bool(active) and active[0].readable() > 0

    def isEmpty(self):
        active = self._active
        return not active or active[0].readable() == 0

    def read(self):
        """ON_BUFFER_READ for a sample taken, ON_BUFFER_EMPTY when there was none."""
        active = self._active
        if active:
            conn = active[0]
            sample = conn.take()
            listeners = self._listeners
            if sample is not None:
                self._value.__dict__.update(sample.__dict__)
                if listeners.data[DataEvent.ON_BUFFER_READ]:
                    listeners.notify_data(DataEvent.ON_BUFFER_READ, conn.info, conn.little, sample)
            elif listeners.plain[Event.ON_BUFFER_EMPTY]:
                listeners.notify(Event.ON_BUFFER_EMPTY, conn.info)
        return self._value

    def _publish(self, cp, view, flow, little):
        if flow == "pull":
            return RTC.RTC_OK
        length = _positive(view, "buffer.length", DEFAULT_BUFFER_LENGTH, int)
        policy = view.get("buffer.write.full_policy", "overwrite").strip().lower() or "overwrite"
        if policy not in ("overwrite", "do_nothing", "block"):
            raise ValueError("buffer.write.full_policy %r not supported" % policy)
        conn = _PushInConnector(self, cp, little, length, policy == "overwrite")
        with self._lock:
            self._connectors[conn.id] = conn
        _publish_ref(cp.properties, "inport", conn.ref, OpenRTM._tc_InPortCdr)
        return RTC.RTC_OK

    def _subscribe(self, cp, view, flow, little):
        if flow == "push":
            with self._lock:
                conn = self._connectors.get(cp.connector_id)
            if conn is None:
                return RTC.RTC_ERROR
        else:
            timeout = _positive(view, CALL_TIMEOUT_KEY, SYNC_CALL_TIMEOUT)
            ref = _peer_ref(cp.properties, "outport", OpenRTM.OutPortCdr)
            conn = _PullInConnector(self, cp.connector_id, ref, little, timeout)
        self._go_live(conn, cp)
        return RTC.RTC_OK


# ---- OutPort ------------------------------------------------------------------------------

_OUTCOME = {OpenRTM.BUFFER_FULL: DataEvent.ON_RECEIVER_FULL, OpenRTM.BUFFER_TIMEOUT: DataEvent.ON_RECEIVER_TIMEOUT}


class _PushOutConnector:
    """Sends to one peer InPortCdr.

    ``flush``: put() in the writer's thread. ``new``: a thread of its own sends the newest
    value handed over by write(). ``periodic``: that thread sends the newest unsent value
    at push_rate. In all three a failed call drops the connector (OpenRTM's CONNECTION_LOST).
    """

    def __init__(self, port, connector_id, ref, little, mode, timeout, rate):
        self.id = connector_id
        self.info = None        # set when it goes live
        self.little = little
        self._port = port
        self._events = port._listeners
        self._ref = ref
        self._invoke = _put_invoker(ref)
        self._accepted = True   # the last put was answered PORT_OK
        self._lost = False
        self._timeout = timeout
        set_call_timeout(ref, timeout)
        if mode == "flush":
            self.send = self._put
            self._thread = None
            return
        self._slot = collections.deque(maxlen=1)
        self._wake = threading.Event()
        self._period = 1.0 / rate if mode == "periodic" else None
        self.send = self._hand_over_and_wake if self._period is None else self._hand_over
        self._thread = threading.Thread(target=self._run, daemon=True,
                                        name="rtmlite-%s-%s" % (mode, connector_id[:8]))

    def start(self):
        if self._thread is not None:
            self._thread.start()

    def _event(self, kind, data):
        if self._events.data[kind]:
            self._events.notify_data(kind, self.info, self.little, None, data)

    def _put(self, data):
        """ON_SEND, the call, then ON_RECEIVED / ON_RECEIVER_FULL / _TIMEOUT / _ERROR as
        OpenRTM's publishers (a lost peer counts as a timeout, as there). The call is
        retried once when its reply was lost in transit (as _call; written out here, the
        flush path of every sample)."""
        listening = self._events.data
        if listening[DataEvent.ON_SEND]:
            self._event(DataEvent.ON_SEND, data)
        try:
            try:
                status = self._invoke((data,))
            except CORBA.COMM_FAILURE as err:
                if err.minor != omniORB.COMM_FAILURE_WaitingForReply:
                    raise
                status = self._invoke((data,))
        except Exception as err:
            self._lost = True
            self._accepted = False
            self._event(DataEvent.ON_RECEIVER_TIMEOUT, data)
            self._port._connection_lost(self, err)
            return False
        if status is _PORT_OK or status == _PORT_OK:   # omniORB returns the enum's own item
            self._accepted = True
            if listening[DataEvent.ON_RECEIVED]:
                self._event(DataEvent.ON_RECEIVED, data)
            return True
        self._accepted = False
        self._event(_OUTCOME.get(status, DataEvent.ON_RECEIVER_ERROR), data)
        self._port._refused(self, status)
        return False

    def _hand_over(self, data):
        self._slot.append(data)
        self._event(DataEvent.ON_BUFFER_WRITE, data)
        return self._accepted

    def _hand_over_and_wake(self, data):
        self._slot.append(data)
        self._event(DataEvent.ON_BUFFER_WRITE, data)
        wake = self._wake
        if not wake.is_set():
            wake.set()
        return self._accepted

    def _send_pending(self):
        try:
            data = self._slot.popleft()
        except IndexError:
            return
        self._event(DataEvent.ON_BUFFER_READ, data)
        self._put(data)

    def _run(self):
        try:
            if self._period is None:
                while not self._lost:
                    self._wake.wait()
                    self._wake.clear()
                    self._send_pending()
            else:
                deadline = time.monotonic()
                while not self._lost:
                    deadline += self._period
                    delay = deadline - time.monotonic()
                    if delay < 0:       # fell behind: restart the schedule instead of bursting
                        deadline, delay = time.monotonic(), 0.0
                    if self._wake.wait(delay):
                        break
                    self._send_pending()
        except Exception:
            _log.exception("publisher of connector %s stopped", self.id)

    def close(self):
        """Stop the publisher thread and wait for it (at most one call timeout), so that
        no thread of ours is inside a CORBA call when the ORB is destroyed."""
        self._lost = True
        thread = self._thread
        if thread is not None:
            self._wake.set()
            if thread.is_alive() and thread is not threading.current_thread():
                thread.join(self._timeout + 0.5)


class _PullOutConnector(OpenRTM__POA.OutPortCdr):
    """The OutPortCdr servant of one pull connector: answers the newest written payload."""

    def __init__(self, port, connector_id, little):
        self.id = connector_id
        self.info = None        # set when it goes live
        self.little = little
        self._port = port
        self._latest = None
        self.ref = orb.activate(self)

    def send(self, data):
        self._latest = data
        return True

    def get(self):
        data = self._latest
        if data is None:
            return OpenRTM.BUFFER_EMPTY, b""
        return OpenRTM.PORT_OK, data

    def start(self):
        """Nothing to start: get() is served by the ORB."""

    def close(self):
        orb.deactivate(self)


class OutPort(_DataPort):
    """Sends data; ``write(value=None)`` marshals once per byte order and hands it to every connector.

    Returns True when every connector accepted the value; False with no connector at
    all (as OpenRTM), when a peer refused (e.g. BUFFER_FULL; the connector is kept) or
    failed (the connector is dropped and disconnected, the error logged once).

    Connector properties read (``dataport.`` or ``dataport.outport.``):
    ``subscription_type`` (or 2.x ``io_mode``): ``flush`` (default, alias ``block``),
    ``new`` (alias ``nonblock``), ``periodic`` with ``publisher.push_rate`` or ``push_rate``
    (Hz, default 1000); ``corba_cdr.call_timeout`` in seconds (default 0.1 for flush,
    1.0 for new/periodic). Pull: the newest written value is served, BUFFER_EMPTY before
    the first write.
    """

    _side = "outport"
    _fan_key = "fan_out"

    def __init__(self, name, value):
        _DataPort.__init__(self, name, value, "DataOutPort", PUBLISHERS)
        self.addProperty("dataport.io_mode", PUBLISHERS)
        self._out = ((), False, False)   # (connectors, any little-endian, any big-endian)
        self._marshal = None             # cdr.marshaller of the port's type, made at first connect
        self._marshal_log = RateLimitedLog(_log)
        self._refusal_log = RateLimitedLog(_log)

    def _snapshot_changed(self, active):
        if active and self._marshal is None:    # the ORB is up once a connector is live
            self._marshal = cdr.marshaller(self._tc)
        self._out = (active, any(c.little for c in active), any(not c.little for c in active))

    def write(self, value=None):
        if value is None:
            value = self._value
        conns, need_little, need_big = self._out
        if not conns:
            return False
        marshal = self._marshal
        try:
            little = marshal(value, True) if need_little else None
            big = marshal(value, False) if need_big else None
        except Exception as err:
            self._marshal_log.warning("port %s: cannot marshal %r as %s: %s",
                                      self._profile_name, value, self._data_type, err)
            return False
        accepted = True
        for conn in conns:
            if not conn.send(little if conn.little else big):
                accepted = False
        return accepted

    def _refused(self, conn, status):
        self._refusal_log.warning("port %s: peer of connector %s answered %s",
                                  self._profile_name, conn.id, status)

    def _publish(self, cp, view, flow, little):
        if flow == "push":
            return RTC.RTC_OK
        conn = _PullOutConnector(self, cp.connector_id, little)
        with self._lock:
            self._connectors[conn.id] = conn
        _publish_ref(cp.properties, "outport", conn.ref, OpenRTM._tc_OutPortCdr)
        return RTC.RTC_OK

    def _subscribe(self, cp, view, flow, little):
        if flow == "pull":
            with self._lock:
                conn = self._connectors.get(cp.connector_id)
            if conn is None:
                return RTC.RTC_ERROR
        else:
            requested = (view.get("io_mode", "").strip() or view.get("subscription_type", "").strip()
                         or "flush").lower()
            mode = _PUBLISHER_ALIASES.get(requested)
            if mode is None:
                raise ValueError("subscription_type %r not supported (%s)" % (requested, PUBLISHERS))
            timeout = _positive(view, CALL_TIMEOUT_KEY,
                                SYNC_CALL_TIMEOUT if mode == "flush" else ASYNC_CALL_TIMEOUT)
            rate = _positive(view, "publisher.push_rate", 0.0) or _positive(view, "push_rate",
                                                                            DEFAULT_PUSH_RATE)
            ref = _peer_ref(cp.properties, "inport", OpenRTM.InPortCdr)
            conn = _PushOutConnector(self, cp.connector_id, ref, little, mode, timeout, rate)
        self._go_live(conn, cp)
        conn.start()
        return RTC.RTC_OK

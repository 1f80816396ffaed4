"""ComponentObserver: the SDO service consumer through which RTSystemEditor (and rtctree)
learn of a component's changes instead of polling it (OpenRTM's ComponentObserverConsumer).

A tool registers it with ``get_configuration().add_service_profile(ServiceProfile)``:
``interface_type`` ``IDL:OpenRTM/ComponentObserver:1.0`` (RTSystemEditor, OpenRTM 1.1+),
``IDL:RTC/ComponentObserver:1.0`` or ``IDL:omg.org/RTC/ComponentObserver:1.0`` (rtctree's),
a non-empty id, the observer object as ``service`` and the properties
``observed_status`` (comma list of COMPONENT_PROFILE, RTC_STATUS, EC_STATUS, PORT_PROFILE,
CONFIGURATION or ALL; ALL when absent), ``heartbeat.enable``/``heartbeat.interval`` (also
read as ``rtc_heartbeat.*``; interval 1 s by default), ``port_profile.send_event.min_interval``
and ``port_profile.receive_event.min_interval`` (seconds, 1 by default).
The observer is then called ``update_status(kind, hint)`` with OpenRTM's hints:

* RTC_STATUS: ``ACTIVE:<ec>``, ``INACTIVE:<ec>`` (deactivated or reset), ``ERROR:<ec>``
  (aborting), ``FINALIZE:<ec>``; ``<ec>`` is the EC handle (0 for the owned EC);
* EC_STATUS: ``ATTACHED:<ec>``, ``DETACHED:<ec>``, ``RATE_CHANGED:<ec>``, ``STARTUP:<ec>``,
  ``SHUTDOWN:<ec>``;
* PORT_PROFILE: ``ADD:<port>``, ``CONNECT:<port>``, ``DISCONNECT:<port>``,
  ``SEND:OutPort:<port>``, ``RECEIVE:InPort:<port>`` (data sent/received, at most once per
  min_interval per port), ``<port>`` being ``<instance>.<port name>``;
* CONFIGURATION: ``SET_CONFIG_SET: <set>``, ``ADD_CONFIG_SET: <set>``,
  ``REMOVE_CONFIG_SET: <set>``, ``ACTIVATE_CONFIG_SET: <set>``, ``UPDATE_CONFIG_SET: <set>``,
  ``UPDATE_CONFIG_PARAM: <set>.<param>`` (a space after the colon, as OpenRTM);
* HEARTBEAT: ``""`` every interval.
COMPONENT_PROFILE is accepted and never sent, as in OpenRTM (the profile does not change
after initialisation). The three interface types share the operation and the first six
enumerators, so one call serves all of them.

Costs: the calls are oneway and made by one thread per observer from its own bounded
queue, so an observer that is slow, hangs or has died delays no callback and no EC tick;
posting an event is an append. An observer whose call fails (dead process, a hung one after
the call timeout) or whose object no longer exists (checked every LIVENESS_INTERVAL) is
removed, as OpenRTM removes one whose call raised. With no observer the component's paths
test one empty tuple per event and the data ports carry no listener.
"""
import collections
import logging
import threading
import time

from omniORB import CORBA
from rtctree.rtc import RTC

from rtmlite import nvutil
from rtmlite.listeners import (
    ConnectorDataListener,
    ConnectorDataListenerType,
    ConnectorListenerStatus,
)
from rtmlite.portbase import set_call_timeout
from rtmlite.properties import yes_no

_log = logging.getLogger(__name__)

OBSERVER_TYPES = frozenset(("IDL:OpenRTM/ComponentObserver:1.0", "IDL:RTC/ComponentObserver:1.0",
                            "IDL:omg.org/RTC/ComponentObserver:1.0"))
# OpenRTM::StatusKind and RTC::StatusKind agree on 0..5 (HEARTBEAT = RTC_HEARTBEAT)
COMPONENT_PROFILE, RTC_STATUS, EC_STATUS, PORT_PROFILE, CONFIGURATION, HEARTBEAT = (
    RTC.COMPONENT_PROFILE, RTC.RTC_STATUS, RTC.EC_STATUS, RTC.PORT_PROFILE, RTC.CONFIGURATION,
    RTC.RTC_HEARTBEAT)
_OBSERVABLE = {"COMPONENT_PROFILE": COMPONENT_PROFILE, "RTC_STATUS": RTC_STATUS, "EC_STATUS": EC_STATUS,
               "PORT_PROFILE": PORT_PROFILE, "CONFIGURATION": CONFIGURATION}
QUEUE_LENGTH = 1000          # events held for one observer; the oldest go first when it lags
CALL_TIMEOUT = 5.0           # s: a oneway call that cannot be sent for this long removes the observer
LIVENESS_INTERVAL = 5.0      # s: how often an observer's object is checked to exist


def _seconds(props, key, default):
    text = props.get(key, "").strip()
    if not text:
        return default
    try:
        value = float(text)
    except ValueError:
        _log.warning("ComponentObserver property %s=%r is not a number of seconds; using %g",
                     key, text, default)
        return default
    return max(value, 0.0)


class _Observer:
    """One registered observer: its settings, its queue and the thread that calls it."""

    def __init__(self, hub, profile):
        props = nvutil.to_dict(profile.properties)
        self.id = profile.id
        self.profile = profile
        self._hub = hub
        self._ref = profile.service._unchecked_narrow(RTC.ComponentObserver)
        set_call_timeout(self._ref, CALL_TIMEOUT)
        words = [w.strip().upper() for w in (props.get("observed_status", "") or "ALL").split(",")]
        self.kinds = frozenset(_OBSERVABLE.values()) if "ALL" in words else \
            frozenset(_OBSERVABLE[w] for w in words if w in _OBSERVABLE)
        enable = props.get("heartbeat.enable", props.get("rtc_heartbeat.enable", ""))
        self.heartbeat = _seconds(props, "heartbeat.interval", _seconds(
            props, "rtc_heartbeat.interval", 1.0)) if yes_no(enable, False) else None
        self.send_interval = _seconds(props, "port_profile.send_event.min_interval", 1.0)
        self.receive_interval = _seconds(props, "port_profile.receive_event.min_interval", 1.0)
        self._last_data = {}
        self._queue = collections.deque(maxlen=QUEUE_LENGTH)
        self._wake = threading.Event()
        self._stopped = False
        self._flush = False
        self._thread = threading.Thread(target=self._run, daemon=True, name="rtmlite-observer-" + self.id[:8])

    def start(self):
        self._thread.start()

    def stop(self, flush=False):
        """End the thread; with flush, the events still queued are sent first (best effort)."""
        self._flush = flush
        self._stopped = True
        self._wake.set()

    def post(self, kind, hint):
        if kind in self.kinds:
            self._queue.append((kind, hint))
            self._wake.set()

    def post_data(self, hint, sending, now):
        """A data event, passed on at most once per min_interval (OpenRTM's rule); the time
        from which the next one of this hint would be."""
        interval = self.send_interval if sending else self.receive_interval
        last = self._last_data.get(hint)
        if last is None or now - last > interval:
            self._last_data[hint] = last = now
            self.post(PORT_PROFILE, hint)
        return last + interval

    def _run(self):
        now = time.monotonic()
        next_beat = now + self.heartbeat if self.heartbeat is not None else None
        next_check = now + LIVENESS_INTERVAL
        try:
            while not self._stopped:
                due = next_check if next_beat is None else min(next_beat, next_check)
                self._wake.wait(max(0.0, due - time.monotonic()))
                self._wake.clear()
                while self._queue and not self._stopped:
                    self._ref.update_status(*self._queue.popleft())
                now = time.monotonic()
                if next_beat is not None and now >= next_beat and not self._stopped:
                    self._ref.update_status(HEARTBEAT, "")
                    next_beat = max(next_beat + self.heartbeat, now)
                if now >= next_check and not self._stopped:
                    if self._ref._non_existent():
                        raise CORBA.OBJECT_NOT_EXIST()
                    next_check = now + LIVENESS_INTERVAL
            while self._flush and self._queue:
                self._ref.update_status(*self._queue.popleft())
        except Exception as err:     # TRANSIENT, COMM_FAILURE, OBJECT_NOT_EXIST, a timeout …
            if not self._stopped:
                _log.info("ComponentObserver %s is gone (%s: %s); removing it", self.id,
                          type(err).__name__, err)
                self._hub.remove(self.id)


class _DataEvents(ConnectorDataListener):
    """The ON_SEND / ON_RECEIVED listener of one data port while observers want PORT_PROFILE.

    Between two events it costs one clock read: it asks the observers only once the earliest
    of their min_intervals has passed."""

    def __init__(self, hub, hint, sending):
        self._hub = hub
        self._hint = hint
        self._sending = sending
        self.next_due = 0.0

    def __call__(self, info, cdrdata):
        now = time.monotonic()
        if now >= self.next_due:
            due = now + LIVENESS_INTERVAL
            for obs in self._hub.observers:
                if PORT_PROFILE in obs.kinds:
                    due = min(due, obs.post_data(self._hint, self._sending, now))
            self.next_due = due
        return ConnectorListenerStatus.NO_CHANGE, cdrdata


class ObserverHub:
    """The observers of one component; the component and its ports post events here."""

    def __init__(self, ports):
        self._ports = ports          # callable: the component's current data ports
        self._lock = threading.Lock()
        self._data_listeners = []    # (port, type, listener) while observers exist
        self.observers = ()          # read without the lock by every event source

    def post(self, kind, hint):
        for obs in self.observers:
            obs.post(kind, hint)

    def add(self, profile):
        """add_service_profile: True when profile is an observer this runtime serves (a known
        interface type, an id, an object); the same id again replaces its settings."""
        if profile.interface_type not in OBSERVER_TYPES or not profile.id or CORBA.is_nil(profile.service):
            return False
        try:
            obs = _Observer(self, profile)
        except Exception as err:
            _log.warning("ComponentObserver %s refused: %s", profile.id, err)
            return False
        with self._lock:
            old = [o for o in self.observers if o.id == profile.id]
            self.observers = tuple(o for o in self.observers if o.id != profile.id) + (obs,)
            if not self._data_listeners:
                self._attach_data_listeners()
            for _, _, listener in self._data_listeners:
                listener.next_due = 0.0     # the new observer's first data event is due now
        for o in old:
            o.stop()
        obs.start()
        _log.info("ComponentObserver %s attached (%s)", profile.id, profile.interface_type)
        return True

    def remove(self, id_, flush=False):
        with self._lock:
            gone = [o for o in self.observers if o.id == id_]
            if not gone:
                return False
            self.observers = tuple(o for o in self.observers if o.id != id_)
            if not self.observers:
                self._detach_data_listeners()
        for obs in gone:
            obs.stop(flush)
        return True

    def remove_all(self):
        """The component is gone: every observer gets its last events, then is dropped."""
        for obs in self.observers:
            self.remove(obs.id, flush=True)

    def profiles(self):
        return [obs.profile for obs in self.observers]

    def _attach_data_listeners(self):
        for port in self._ports():
            kind = getattr(port, "_side", None)
            if kind is None:
                continue
            sending = kind == "outport"
            event = ConnectorDataListenerType.ON_SEND if sending else ConnectorDataListenerType.ON_RECEIVED
            hint = ("SEND:OutPort:" if sending else "RECEIVE:InPort:") + port.getName()
            listener = _DataEvents(self, hint, sending)
            port.addConnectorDataListener(event, listener)
            self._data_listeners.append((port, event, listener))

    def _detach_data_listeners(self):
        for port, event, listener in self._data_listeners:
            port.removeConnectorDataListener(event, listener)
        self._data_listeners = []

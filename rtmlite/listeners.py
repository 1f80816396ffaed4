"""OpenRTM's connector listener API on data ports: ``addConnectorDataListener`` /
``addConnectorListener`` (and their removes), with OpenRTM-aist-Python 2.x's listener types,
base classes and status values, called at OpenRTM's call points (listed in README.md).

A listener derived from ``ConnectorDataListenerT`` gets the decoded value (the port's data
type), any other data listener the CDR bytes. Listeners run in the thread of the event:
the writer's thread for a flush OutPort (the EC, for a component), the publisher thread
for ``new``/``periodic``, the ORB thread that received a push sample, the reader's
thread for ``read()``. They must be quick and must not block.

Differences from OpenRTM, on purpose: the returned status is not used — a listener cannot
change the data in flight (OpenRTM re-serialises on ``DATA_CHANGED``); an exception in a
listener is logged (rate-limited) and the other listeners still run.

Cost: a port holds one tuple of listeners per type; with none registered each call point
is one attribute read and an empty-tuple test.
"""
import logging
import sys
import threading

from rtmlite import cdr, nvutil
from rtmlite.properties import Properties
from rtmlite.ratelimit import RateLimitedLog

_log = logging.getLogger(__name__)
_failure_log = RateLimitedLog(_log)


class ConnectorListenerStatus:
    """What a listener reports back (OpenRTM's values; rtmlite ignores them)."""
    NO_CHANGE = 0
    INFO_CHANGED = 1 << 0
    DATA_CHANGED = 1 << 1
    BOTH_CHANGED = INFO_CHANGED | DATA_CHANGED


class ConnectorDataListenerType:
    ON_BUFFER_WRITE = 0
    ON_BUFFER_FULL = 1
    ON_BUFFER_WRITE_TIMEOUT = 2
    ON_BUFFER_OVERWRITE = 3
    ON_BUFFER_READ = 4
    ON_SEND = 5
    ON_RECEIVED = 6
    ON_RECEIVER_FULL = 7
    ON_RECEIVER_TIMEOUT = 8
    ON_RECEIVER_ERROR = 9
    CONNECTOR_DATA_LISTENER_NUM = 10


class ConnectorListenerType:
    ON_BUFFER_EMPTY = 0
    ON_BUFFER_READ_TIMEOUT = 1
    ON_SENDER_EMPTY = 2
    ON_SENDER_TIMEOUT = 3
    ON_SENDER_ERROR = 4
    ON_CONNECT = 5
    ON_DISCONNECT = 6
    CONNECTOR_LISTENER_NUM = 7


_DATA_NAMES = [name for name, _ in sorted(
    ((k, v) for k, v in vars(ConnectorDataListenerType).items() if k.startswith("ON_")), key=lambda kv: kv[1])]
_PLAIN_NAMES = [name for name, _ in sorted(
    ((k, v) for k, v in vars(ConnectorListenerType).items() if k.startswith("ON_")), key=lambda kv: kv[1])]


class ConnectorDataListener:
    """Override ``__call__(info, cdrdata)``; return ``(status, cdrdata)`` as in OpenRTM."""

    def __call__(self, info, cdrdata):
        return ConnectorListenerStatus.NO_CHANGE, cdrdata


class ConnectorDataListenerT(ConnectorDataListener):
    """Override ``__call__(info, data)``: data is the decoded value, not bytes."""

    def __call__(self, info, data):
        return ConnectorListenerStatus.NO_CHANGE, data


class ConnectorListener:
    """Override ``__call__(info)``; return a ConnectorListenerStatus value."""

    def __call__(self, info):
        return ConnectorListenerStatus.NO_CHANGE


class ConnectorInfo:
    """OpenRTM's ConnectorInfo: connector name, id, port IORs and its properties (the
    connector profile's ``dataport.*`` keys, without the prefix, as OpenRTM's listeners see)."""

    __slots__ = ("name", "id", "ports", "properties")

    def __init__(self, name, id_, ports, properties):
        self.name = name
        self.id = id_
        self.ports = ports
        self.properties = properties

    @classmethod
    def from_profile(cls, cp, orb_):
        props = Properties()
        for key, text in nvutil.to_dict(cp.properties).items():
            if key.startswith("dataport."):
                props.setProperty(key[len("dataport."):], text)
        ports = []
        for port in cp.ports:
            try:
                ports.append(orb_.object_to_string(port))
            except Exception:       # a nil or foreign reference: keep the list aligned
                ports.append("")
        return cls(cp.name, cp.connector_id, ports, props)


class ListenerTable:
    """The listeners of one port: per type an immutable tuple, replaced on add/remove (under
    a lock: the component and its observers may add at once), so call points read it
    without one."""

    def __init__(self, port, typecode):
        self._port = port
        self._tc = typecode
        self.data = [()] * ConnectorDataListenerType.CONNECTOR_DATA_LISTENER_NUM
        self.plain = [()] * ConnectorListenerType.CONNECTOR_LISTENER_NUM
        self._lock = threading.Lock()

    def add(self, table, kind, listener):
        if not (isinstance(kind, int) and 0 <= kind < len(table)):
            _log.error("port %s: unknown listener type %r", self._port.getName(), kind)
            return False
        with self._lock:
            table[kind] = table[kind] + (listener,)
        return True

    def remove(self, table, kind, listener):
        if not (isinstance(kind, int) and 0 <= kind < len(table)):
            return False
        with self._lock:
            if listener not in table[kind]:
                return False
            table[kind] = tuple(x for x in table[kind] if x is not listener)
        return True

    def notify_data(self, kind, info, little, value=None, raw=None):
        """Call the data listeners of kind: ``ConnectorDataListenerT`` ones with the value,
        the others with the CDR bytes; whichever is missing is converted once, only when a
        listener needs it (a T listener is skipped for bytes that do not decode)."""
        for listener in self.data[kind]:
            try:
                if isinstance(listener, ConnectorDataListenerT):
                    if value is None:
                        value = cdr.unmarshal(self._tc, raw, little)
                    listener(info, value)
                else:
                    if raw is None:
                        raw = cdr.marshal(self._tc, value, little)
                    listener(info, raw)
            except Exception:
                _failure_log.warning("port %s: a %s data listener failed: %s", self._port.getName(),
                                     _DATA_NAMES[kind], _describe_current())

    def notify(self, kind, info):
        for listener in self.plain[kind]:
            try:
                listener(info)
            except Exception:
                _failure_log.warning("port %s: a %s connector listener raised: %s", self._port.getName(),
                                     _PLAIN_NAMES[kind], _describe_current())


def _describe_current():
    err = sys.exc_info()[1]
    return "%s: %s" % (type(err).__name__, err)

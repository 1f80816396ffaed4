"""OpenRTM ports from the outside, the way OpenRTM components connect among themselves,
so it works against any OpenRTM component (C++ 1.x/2.x, Python 2.x, rtmlite): get a
provider's reference through its service port, tap an OutPort, feed an InPort.

``connect`` on the component's port with a ConnectorProfile, whose returned properties
carry what the port published (``port.<type>.<instance>`` for a service,
``dataport.corba_cdr.inport_ior`` for an InPort); ``disconnect`` when done. A tap puts
the IOR of its own InPortCdr servant into the profile, as an InPort would publish it;
when the tapping process dies the component's next put fails and OpenRTM drops the
connector by itself.

Nothing here imports the component or the runtime.
"""
from __future__ import annotations

import logging
import threading
import time

import omniORB
from omniORB import CORBA
from rtctree.rtc import RTC, OpenRTM, OpenRTM__POA, SDOPackage

from rh_client.errors import (
    ConnectError,
    NotActiveError,
    NotFoundError,
    RTCError,
    describe,
    is_not_active,
)
from rh_client.orb import activate, deactivate

log = logging.getLogger(__name__)

DATA_TYPE = "IDL:RTC/TimedDoubleSeq:1.0"
_TC_TIMED_DOUBLE_SEQ = RTC._tc_TimedDoubleSeq


def find_port(rtc, port_name):
    """The component's port named ``port_name`` (bare, or ``Instance.port``)."""
    try:
        ports = rtc.get_ports()
        names = [p.get_port_profile().name for p in ports]
    except CORBA.Exception as err:
        raise NotFoundError("the component does not answer: %s" % describe(err)) from err
    for port, full in zip(ports, names, strict=True):
        if full == port_name or full.rpartition(".")[2] == port_name:
            return port
    raise NotFoundError("the component has no port %s (it has %s)" % (
        port_name, ", ".join(n.rpartition(".")[2] for n in names)))


def _nv(name, value):
    return SDOPackage.NameValue(name, CORBA.Any(CORBA.TC_string, value))


def nv_dict(nvlist):
    """An NVList as {name: value} (strings stay strings; others are converted with str)."""
    out = {}
    for nv in nvlist:
        value = nv.value.value()
        out[nv.name] = value if isinstance(value, str) else str(value)
    return out


class Connection:
    """One connector on a component's port; ``close()`` releases it.

    The connector lists only the component's port: OpenRTM (every version) runs its
    notify_connect chain on it alone, so it publishes its interfaces (a provider's IOR,
    an InPort's InPortCdr) into the returned profile and subscribes to what we put in
    (a tap's InPortCdr). No callback comes to us, so there is nothing of ours that a
    slow or dying client could leave half-done in the component.
    """

    def __init__(self, port, name, properties):
        self.port = port
        nvs = [_nv(k, v) for k, v in properties.items()]
        profile = RTC.ConnectorProfile(name, "", [port], nvs)
        try:
            ret, profile = port.connect(profile)
        except CORBA.Exception as err:
            if is_not_active(err):
                raise NotActiveError("the component's port is gone: %s" % describe(err)) from err
            raise ConnectError("connect failed: %s" % describe(err)) from err
        if ret != RTC.RTC_OK:
            raise ConnectError("the port refused the connection: %s" % ret)
        self.id = profile.connector_id
        self.properties = nv_dict(profile.properties)
        self._closed = False

    def close(self):
        """Disconnect (once); a component already gone is not an error here."""
        if self._closed:
            return
        self._closed = True
        try:
            self.port.disconnect(self.id)
        except CORBA.Exception as err:
            log.debug("disconnect %s: %s", self.id, describe(err))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def connect_service(orb, port, type_name, instance_name, name="rh_client"):
    """(Connection, provider object) of the provider ``type_name``/``instance_name`` on a
    service port; the object is the IOR the port published (``port.<type>.<instance>``,
    the form every OpenRTM version writes)."""
    conn = Connection(port, name, {"port.port_type": "CorbaPort"})
    key = "port.%s.%s" % (type_name, instance_name)
    ior = conn.properties.get(key)
    if not ior or not ior.startswith("IOR:"):
        offered = sorted(k for k in conn.properties if k.startswith("port."))
        conn.close()
        raise ConnectError("the port publishes no %s (it offers %s)" % (
            key, ", ".join(offered) or "nothing"))
    return conn, orb.string_to_object(ior)


class Samples:
    """A thread-safe record of samples (a Tap's callback): (monotonic time, value) pairs."""

    def __init__(self, pick=None):
        self._pick = pick or (lambda sample: (sample.tm.sec, sample.tm.nsec, list(sample.data)))
        self._cond = threading.Condition()
        self._rows = []

    def __call__(self, sample):
        row = (time.monotonic(), self._pick(sample))
        with self._cond:
            self._rows.append(row)
            self._cond.notify_all()

    def rows(self):
        with self._cond:
            return list(self._rows)

    def values(self):
        return [value for _, value in self.rows()]

    def last(self):
        with self._cond:
            return self._rows[-1][1] if self._rows else None

    def count(self):
        with self._cond:
            return len(self._rows)

    def clear(self):
        with self._cond:
            self._rows.clear()

    def wait_rows(self, predicate, timeout=10.0, what="samples"):
        """Wait until predicate(rows) is true, rows the (arrival, value) pairs so far (read
        under the lock: do not keep the list); its result. TimeoutError otherwise."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                result = predicate(self._rows)
                if result:
                    return result
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError("timed out after %.1f s waiting for %s (%d samples, "
                                       "last %r)" % (timeout, what, len(self._rows),
                                                     self._rows[-1][1] if self._rows else None))
                self._cond.wait(left)

    def wait(self, predicate, timeout=10.0, what="samples"):
        """Wait until predicate(values) is true; its result. TimeoutError otherwise."""
        return self.wait_rows(lambda rows: predicate([value for _, value in rows]), timeout, what)

    def wait_last(self, predicate, timeout=10.0, what="a sample"):
        """Wait until the newest value satisfies predicate; its (arrival, value)."""
        return self.wait_rows(lambda rows: rows and predicate(rows[-1][1]) and rows[-1],
                              timeout, what)


def decode(octets, little=True):
    """CDR octets of a TimedDoubleSeq -> the value."""
    return omniORB.cdrUnmarshal(_TC_TIMED_DOUBLE_SEQ, octets, little)


def encode(value, little=True):
    """A TimedDoubleSeq -> CDR octets (bare stream, as OpenRTM puts them on the wire)."""
    return omniORB.cdrMarshal(_TC_TIMED_DOUBLE_SEQ, value, little)


def _little(properties):
    first = properties.get("dataport.serializer.cdr.endian", "little").split(",")[0]
    return first.strip().lower() != "big"


class _InPortCdr(OpenRTM__POA.InPortCdr):
    def __init__(self, callback, decode):
        self.callback = callback
        self.decode = decode
        self.little = True
        self.errors = 0

    def put(self, data):
        try:
            value = self.decode(data, self.little)
        except Exception:    # a bad payload is the sender's problem, never raised back
            self.errors += 1
            return OpenRTM.PORT_ERROR
        try:
            self.callback(value)
        except Exception:
            log.exception("tap callback failed")
            return OpenRTM.UNKNOWN_ERROR
        return OpenRTM.PORT_OK


class Tap:
    """Receive what a component's OutPort writes: ``callback(value)`` on an ORB thread for
    each sample, until ``close()``. ``decode(octets, little)`` makes the value (default
    TimedDoubleSeq; with another type, give its ``dataport.data_type`` in ``extra``)."""

    def __init__(self, orb, port, callback, name="rh_client_tap", subscription="new",
                 extra=None, decode=decode):
        self._orb = orb
        self._servant = _InPortCdr(callback, decode)
        inport = activate(orb, self._servant)
        ior = orb.object_to_string(inport)
        props = {"dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr",
                 "dataport.subscription_type": subscription, "dataport.data_type": DATA_TYPE,
                 "dataport.serializer.cdr.endian": "little",
                 "dataport.corba_cdr.inport_ior": ior}
        props.update(extra or {})
        try:
            self.connection = Connection(port, name, props)
        except RTCError:
            deactivate(orb, self._servant)
            raise
        self._servant.little = _little(self.connection.properties)

    @property
    def decode_errors(self):
        return self._servant.errors

    def close(self):
        self.connection.close()
        deactivate(self._orb, self._servant)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Injector:
    """Send samples to a component's InPort, as an OutPort would (push, corba_cdr).
    ``encode(value, little)`` makes the octets of send() (default TimedDoubleSeq; with
    another type, give its ``dataport.data_type`` in ``extra``)."""

    def __init__(self, orb, port, name="rh_client_injector", extra=None, encode=encode):
        props = {"dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr",
                 "dataport.subscription_type": "flush", "dataport.data_type": DATA_TYPE,
                 "dataport.serializer.cdr.endian": "little"}
        props.update(extra or {})
        self._encode = encode
        self.connection = Connection(port, name, props)
        ior = self.connection.properties.get("dataport.corba_cdr.inport_ior", "")
        if not ior.startswith("IOR:"):
            self.connection.close()
            raise ConnectError("the InPort published no dataport.corba_cdr.inport_ior")
        self._inport = orb.string_to_object(ior)._narrow(OpenRTM.InPortCdr)
        self.little = _little(self.connection.properties)

    def put(self, values, tm=None):
        """Send one TimedDoubleSeq (timestamp now unless given); the InPort's PortStatus."""
        if tm is None:
            now = time.time()
            tm = RTC.Time(int(now), int((now - int(now)) * 1e9))
        return self.send(RTC.TimedDoubleSeq(tm, [float(v) for v in values]))

    def send(self, value):
        """Send one value of the port's type; the InPort's PortStatus."""
        return self.put_raw(self._encode(value, self.little))

    def put_raw(self, octets):
        """Send octets as they are (e.g. a malformed payload, for tests)."""
        return self._inport.put(octets)

    def close(self):
        self.connection.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

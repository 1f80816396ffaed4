"""OpenRTM from the outside, in omniORBpy: find a component in the naming service, get a
provider's reference through its service port, tap an OutPort, feed an InPort.

Everything goes through the component's ports the way OpenRTM components connect among
themselves, so it works against any OpenRTM component (C++ 1.x/2.x, Python 2.x,
rtmlite): ``connect`` on the component's port with a ConnectorProfile, whose returned
properties carry what the port published (``port.<type>.<instance>`` for a service,
``dataport.corba_cdr.inport_ior`` for an InPort); ``disconnect`` when done. A tap puts
the IOR of its own InPortCdr servant into the profile, as an InPort would publish it;
when the tapping process dies the component's next put fails and OpenRTM drops the
connector by itself.

Nothing here imports the component or the runtime.
"""
from __future__ import annotations

import logging
import os
import socket
import sys
import threading
import time

import CosNaming
import omniORB
from omniORB import CORBA
from rtctree.rtc import RTC, OpenRTM, OpenRTM__POA, SDOPackage

log = logging.getLogger(__name__)

DEFAULT_NAMING = "127.0.0.1:2809"
DATA_TYPE = "IDL:RTC/TimedDoubleSeq:1.0"
ORB_ARGS = ["-ORBendPoint", "giop:tcp:127.0.0.1:", "-ORBclientCallTimeOutPeriod", "5000"]
_TC_TIMED_DOUBLE_SEQ = RTC._tc_TimedDoubleSeq


class RTCError(Exception):
    """Base of this module's errors; ``exit_status`` suggests the command's exit code."""


class NotFoundError(RTCError, LookupError):
    """A naming service, component or port that cannot be found."""


class NotActiveError(RTCError):
    """The component is not ACTIVE: OpenRTM providers exist only while it is."""


class ConnectError(RTCError):
    """A port refused a connection, or published nothing usable."""


# ---- the ORB ------------------------------------------------------------------------

_orb_lock = threading.Lock()
_orb = None


def get_orb(extra_args=()):
    """The process's ORB (created once, loopback endpoint) with its root POA active.

    omniORB has one ORB per process: when other code destroyed it, a new one is made.
    """
    global _orb
    with _orb_lock:
        if _orb is None or omniORB.orb is not _orb:
            _orb = CORBA.ORB_init(["rh_client"] + ORB_ARGS + list(extra_args), CORBA.ORB_ID)
            _orb.resolve_initial_references("RootPOA")._get_the_POAManager().activate()
        return _orb


def shutdown_orb():
    """Destroy the ORB get_orb() made (idempotent). Needed before the interpreter exits:
    omniORB aborts the process when its threads outlive it."""
    global _orb
    with _orb_lock:
        if _orb is not None:
            try:
                _orb.destroy()
            finally:
                _orb = None


def exit_process(status):
    """End a command: flush stdio and leave without interpreter finalization.

    omniORB can abort the process ("terminate called without an active exception") when
    Python finalizes while a peer's call to one of our servants is still being torn down,
    even after the ORB was destroyed (seen with servants that peers called).
    Call only after every connection was released and the ORB destroyed.
    """
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(status)


def _poa(orb):
    return orb.resolve_initial_references("RootPOA")


def is_not_active(err):
    """Whether a CORBA exception from a provider call means "component not active"."""
    return isinstance(err, CORBA.OBJECT_NOT_EXIST)


def describe(err):
    """A short human form of a CORBA exception."""
    if isinstance(err, CORBA.SystemException):
        return "%s (%s)" % (type(err).__name__, omniORB.minorCodeToString(err) or err.minor())
    return "%s: %s" % (type(err).__name__, err)


# ---- naming ------------------------------------------------------------------------

def _to_name(path):
    name = []
    for part in path.strip("/").split("/"):
        ident, dot, kind = part.rpartition(".")
        name.append(CosNaming.NameComponent(ident, kind) if dot else CosNaming.NameComponent(part, ""))
    return name


def split_rtshell_path(path, default_naming):
    """``/127.0.0.1:2809/host.host_cxt/X.rtc`` -> ("127.0.0.1:2809", "host.host_cxt/X.rtc");
    other forms keep ``default_naming``."""
    if path.startswith("/"):
        head, _, rest = path[1:].partition("/")
        if ":" in head or not rest:
            return head, rest
    return default_naming, path


class Naming:
    """A naming service at ``host:port``."""

    def __init__(self, orb, address=DEFAULT_NAMING):
        self.address = address
        host, _, port = address.rpartition(":")
        if not host:
            host, port = address, "2809"
        self._url = "corbaloc:iiop:%s:%s/NameService" % (host, port or "2809")
        self._orb = orb
        self._root = None

    def root(self):
        if self._root is None:
            try:
                root = self._orb.string_to_object(self._url)._narrow(CosNaming.NamingContext)
            except CORBA.Exception as err:
                raise NotFoundError("naming service %s unreachable: %s" % (
                    self.address, describe(err))) from err
            if root is None:
                raise NotFoundError("%s is not a naming service" % self.address)
            self._root = root
        return self._root

    def resolve(self, path):
        """The object bound at ``a.k/b.rtc``, or None when nothing is bound there."""
        try:
            return self.root().resolve(_to_name(path))
        except (CosNaming.NamingContext.NotFound, CosNaming.NamingContext.InvalidName):
            return None
        except CORBA.Exception as err:
            raise NotFoundError("naming service %s: %s" % (self.address, describe(err))) from err

    def list(self, context=None):
        """[(path part "id.kind" or "id", binding type)] of a context (default the root)."""
        ctx = context or self.root()
        try:
            bindings, iterator = ctx.list(1000)
        except CORBA.Exception as err:
            raise NotFoundError("naming service %s: %s" % (self.address, describe(err))) from err
        if iterator is not None:
            iterator.destroy()
        out = []
        for binding in bindings:
            comp = binding.binding_name[-1]
            out.append(("%s.%s" % (comp.id, comp.kind) if comp.kind else comp.id,
                        binding.binding_type))
        return out

    def find_component(self, name):
        """(naming path, RTObject) of a component given as its instance name (bound as
        ``%n.rtc`` or ``%h.host_cxt/%n.rtc``, OpenRTM's default) or as a naming path.

        When the name is bound in several places, stale entries (a killed process's) are
        skipped, then ``%n.rtc`` wins over host contexts and this host's context over
        others; a remaining choice would be a guess, so NotFoundError lists them.
        """
        if "/" in name or name.endswith(".rtc"):
            found = self._bound([name if name.endswith(".rtc") else name + ".rtc"])
        else:
            leaf = name + ".rtc"
            hosts = [part for part, kind in self.list()
                     if kind == CosNaming.ncontext and part.endswith(".host_cxt")]
            found = self._bound([leaf] + ["%s/%s" % (host, leaf) for host in hosts])
            if len(found) > 1:
                found = [f for f in found if _answers(f[1])] or found
            if len(found) > 1:
                preferred = [f for f in found if f[0] == leaf] or \
                            [f for f in found if _is_here(f[0])]
                if len(preferred) != 1:
                    raise NotFoundError("%s is bound on several hosts: %s; give the path" % (
                        name, ", ".join(path for path, _ in found)))
                found = preferred
        if not found:
            raise NotFoundError("no component %s in the naming service %s" % (
                name, self.address))
        path, obj = found[0]
        try:
            rtc = obj._narrow(RTC.RTObject)
        except CORBA.Exception as err:
            raise NotFoundError("%s at %s does not answer (a stale entry of a stopped "
                               "component?): %s" % (name, path, describe(err))) from err
        if rtc is None:
            raise NotFoundError("%s is not an RT-Component" % path)
        return path, rtc


    def _bound(self, paths):
        """[(path, object)] of the paths that are bound."""
        found = []
        for path in paths:
            obj = self.resolve(path)
            if obj is not None:
                found.append((path, obj))
        return found


def _answers(obj):
    try:
        return not obj._non_existent()
    except CORBA.Exception:
        return False


def _is_here(path):
    head = path.split("/")[0]
    return head.endswith(".host_cxt") and head.rpartition(".")[0] in (
        socket.gethostname(), os.uname().nodename)


def find_port(rtc, port_name):
    """The component's port named ``port_name`` (bare, or ``Instance.port``)."""
    try:
        ports = rtc.get_ports()
        names = [p.get_port_profile().name for p in ports]
    except CORBA.Exception as err:
        raise NotFoundError("the component does not answer: %s" % describe(err)) from err
    for port, full in zip(ports, names):
        if full == port_name or full.rpartition(".")[2] == port_name:
            return port
    raise NotFoundError("the component has no port %s (it has %s)" % (
        port_name, ", ".join(n.rpartition(".")[2] for n in names)))


# ---- connections ---------------------------------------------------------------------

def _nv(name, value):
    return SDOPackage.NameValue(name, CORBA.Any(CORBA.TC_string, value))


def nv_dict(nvlist):
    """An NVList as {name: value} (strings stay strings; others are converted with str)."""
    out = {}
    for nv in nvlist:
        value = nv.value.value()
        out[nv.name] = value if isinstance(value, str) else str(value)
    return out


def _activate(orb, servant):
    poa = _poa(orb)
    poa.activate_object(servant)
    return poa.servant_to_reference(servant)


def _deactivate(orb, servant):
    try:
        poa = _poa(orb)
        poa.deactivate_object(poa.servant_to_id(servant))
    except CORBA.Exception:
        pass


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

    def clear(self):
        with self._cond:
            self._rows.clear()

    def wait(self, predicate, timeout=10.0, what="samples"):
        """Wait until predicate(values) is true; its result. TimeoutError otherwise."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                result = predicate([value for _, value in self._rows])
                if result:
                    return result
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError("timed out after %.1f s waiting for %s (%d samples, "
                                       "last %r)" % (timeout, what, len(self._rows),
                                                     self._rows[-1][1] if self._rows else None))
                self._cond.wait(left)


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
    def __init__(self, callback):
        self.callback = callback
        self.little = True
        self.errors = 0

    def put(self, data):
        try:
            value = decode(data, self.little)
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
    """Receive what a component's OutPort writes: ``callback(TimedDoubleSeq)`` on an ORB
    thread for each sample, until ``close()``."""

    def __init__(self, orb, port, callback, name="rh_client_tap", subscription="new",
                 extra=None):
        self._orb = orb
        self._servant = _InPortCdr(callback)
        inport = _activate(orb, self._servant)
        ior = orb.object_to_string(inport)
        props = {"dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr",
                 "dataport.subscription_type": subscription, "dataport.data_type": DATA_TYPE,
                 "dataport.serializer.cdr.endian": "little",
                 "dataport.corba_cdr.inport_ior": ior}
        props.update(extra or {})
        try:
            self.connection = Connection(port, name, props)
        except RTCError:
            _deactivate(orb, self._servant)
            raise
        self._servant.little = _little(self.connection.properties)

    @property
    def decode_errors(self):
        return self._servant.errors

    def close(self):
        self.connection.close()
        _deactivate(self._orb, self._servant)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Injector:
    """Send samples to a component's InPort, as an OutPort would (push, corba_cdr)."""

    def __init__(self, orb, port, name="rh_client_injector"):
        props = {"dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr",
                 "dataport.subscription_type": "flush", "dataport.data_type": DATA_TYPE,
                 "dataport.serializer.cdr.endian": "little"}
        self.connection = Connection(port, name, props)
        ior = self.connection.properties.get("dataport.corba_cdr.inport_ior", "")
        if not ior.startswith("IOR:"):
            self.connection.close()
            raise ConnectError("the InPort published no dataport.corba_cdr.inport_ior")
        self._inport = orb.string_to_object(ior)._narrow(OpenRTM.InPortCdr)
        self._little = _little(self.connection.properties)

    def put(self, values, tm=None):
        """Send one sample (timestamp now unless given); the InPort's PortStatus."""
        if tm is None:
            now = time.time()
            tm = RTC.Time(int(now), int((now - int(now)) * 1e9))
        return self.put_raw(encode(RTC.TimedDoubleSeq(tm, [float(v) for v in values]),
                                   self._little))

    def put_raw(self, octets):
        """Send octets as they are (e.g. a malformed payload, for tests)."""
        return self._inport.put(octets)

    def close(self):
        self.connection.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

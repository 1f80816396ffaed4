"""OpenRTM from the outside, in omniORBpy: find a component in the naming service, get a
provider's reference through its service port, tap an OutPort, feed an InPort.

Everything is done the way OpenRTM components do it among themselves, so it works
against any OpenRTM component (C++ 1.x/2.x, Python 2.x, rtmlite): the client takes part
in each connection with a port of its own (:class:`ClientPort`), the component's port
publishes its interfaces into the ConnectorProfile (``port.<type>.<instance>`` for a
service, ``dataport.corba_cdr.inport_ior`` for an InPort) and reads ours
(``dataport.corba_cdr.inport_ior`` of the client's InPortCdr for an OutPort), and every
connector is released with ``disconnect`` when done. Should the client die first, the
component drops the connector by itself: OpenRTM checks the ports of its connectors.

Nothing here imports the component or the runtime.
"""
from __future__ import annotations

import logging
import os
import socket
import threading
import time

import CosNaming
import omniORB
from omniORB import CORBA
from rtctree.rtc import RTC, RTC__POA, OpenRTM, OpenRTM__POA

log = logging.getLogger(__name__)

DEFAULT_NAMING = "127.0.0.1:2809"
DATA_TYPE = "IDL:RTC/TimedDoubleSeq:1.0"
ORB_ARGS = ["-ORBendPoint", "giop:tcp:127.0.0.1:", "-ORBclientCallTimeOutPeriod", "5000"]
_TC_TIMED_DOUBLE_SEQ = CORBA.TypeCode(CORBA.id(RTC.TimedDoubleSeq))


class RTCError(Exception):
    """Base of this module's errors; ``exit_status`` suggests the command's exit code."""


class LookupError_(RTCError, LookupError):
    """A naming service, component or port that cannot be found."""


class NotActiveError(RTCError):
    """The component is not ACTIVE: OpenRTM providers exist only while it is."""


class ConnectError(RTCError):
    """A port refused a connection, or published nothing usable."""


# ---- the ORB ------------------------------------------------------------------------

_orb_lock = threading.Lock()
_orb = None


def get_orb(extra_args=()):
    """The process's ORB (created once, loopback endpoint) with its root POA active."""
    global _orb
    with _orb_lock:
        if _orb is None:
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
                raise LookupError_("naming service %s unreachable: %s" % (
                    self.address, describe(err))) from err
            if root is None:
                raise LookupError_("%s is not a naming service" % self.address)
            self._root = root
        return self._root

    def resolve(self, path):
        """The object bound at ``a.k/b.rtc``, or None when nothing is bound there."""
        try:
            return self.root().resolve(_to_name(path))
        except (CosNaming.NamingContext.NotFound, CosNaming.NamingContext.InvalidName):
            return None
        except CORBA.Exception as err:
            raise LookupError_("naming service %s: %s" % (self.address, describe(err))) from err

    def list(self, context=None):
        """[(path part "id.kind" or "id", binding type)] of a context (default the root)."""
        ctx = context or self.root()
        try:
            bindings, iterator = ctx.list(1000)
        except CORBA.Exception as err:
            raise LookupError_("naming service %s: %s" % (self.address, describe(err))) from err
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

        With several hosts' contexts holding the name, this host's is taken; otherwise
        the choice would be a guess, so LookupError_ lists them.
        """
        if "/" in name or name.endswith(".rtc"):
            candidates = [name if name.endswith(".rtc") else name + ".rtc"]
        else:
            leaf = name + ".rtc"
            candidates = [leaf]
            hosts = [part for part, kind in self.list()
                     if kind == CosNaming.ncontext and part.endswith(".host_cxt")]
            here = {socket.gethostname(), os.uname().nodename}
            hosts.sort(key=lambda part: part.rpartition(".")[0] not in here)
            candidates += ["%s/%s" % (host, leaf) for host in hosts]
        found = []
        for path in candidates:
            obj = self.resolve(path)
            if obj is not None:
                found.append((path, obj))
                if path == candidates[0] or len(found) == 1 and _is_here(path):
                    break
        if not found:
            raise LookupError_("no component %s in the naming service %s (looked at %s)" % (
                name, self.address, ", ".join(candidates)))
        if len(found) > 1 and not _is_here(found[0][0]):
            raise LookupError_("%s is bound on several hosts: %s; give the path" % (
                name, ", ".join(path for path, _ in found)))
        path, obj = found[0]
        try:
            rtc = obj._narrow(RTC.RTObject)
        except CORBA.Exception as err:
            raise LookupError_("%s at %s does not answer (a stale entry of a stopped "
                               "component?): %s" % (name, path, describe(err))) from err
        if rtc is None:
            raise LookupError_("%s is not an RT-Component" % path)
        return path, rtc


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
        raise LookupError_("the component does not answer: %s" % describe(err)) from err
    for port, full in zip(ports, names):
        if full == port_name or full.rpartition(".")[2] == port_name:
            return port
    raise LookupError_("the component has no port %s (it has %s)" % (
        port_name, ", ".join(n.rpartition(".")[2] for n in names)))


# ---- connections ---------------------------------------------------------------------

def _nv(name, value):
    return SDOPackage_NameValue(name, CORBA.Any(CORBA.TC_string, value))


def SDOPackage_NameValue(name, value):
    from rtctree.rtc import SDOPackage
    return SDOPackage.NameValue(name, value)


def nv_dict(nvlist):
    """An NVList as {name: value} (strings stay strings; others are converted with str)."""
    out = {}
    for nv in nvlist:
        value = nv.value.value()
        out[nv.name] = value if isinstance(value, str) else str(value)
    return out


class ClientPort(RTC__POA.PortService):
    """The client's end of one connection: a PortService that the component's port calls
    back in notify_connect/notify_disconnect, with ``publish`` adding the client's
    properties (e.g. its InPortCdr IOR) to the profile."""

    def __init__(self, orb, name, port_type, interfaces=(), publish=None):
        self._orb = orb
        self._name = name
        self._port_type = port_type
        self._interfaces = list(interfaces)
        self._publish = publish or {}
        self.profile = None
        self.disconnected = threading.Event()
        self.ref = _activate(orb, self)

    def get_port_profile(self):
        return RTC.PortProfile(self._name, self._interfaces, self.ref, [], None,
                               [_nv("port.port_type", self._port_type)])

    def get_connector_profiles(self):
        return [self.profile] if self.profile is not None else []

    def get_connector_profile(self, connector_id):
        if self.profile is not None and self.profile.connector_id == connector_id:
            return self.profile
        return RTC.ConnectorProfile("", "", [], [])

    def connect(self, connector_profile):
        return RTC.BAD_PARAMETER, connector_profile

    def disconnect(self, connector_id):
        return RTC.RTC_OK

    def disconnect_all(self):
        return RTC.RTC_OK

    def notify_connect(self, connector_profile):
        props = nv_dict(connector_profile.properties)
        for key, value in self._publish.items():
            if key not in props:
                connector_profile.properties.append(_nv(key, value))
        self.profile = connector_profile
        return RTC.RTC_OK, connector_profile

    def notify_disconnect(self, connector_id):
        self.disconnected.set()
        return RTC.RTC_OK

    def close(self):
        _deactivate(self._orb, self)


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
    """One connector between a component port and a ClientPort; ``close()`` releases it."""

    def __init__(self, orb, port, name, properties, client_port):
        self.port = port
        self.client_port = client_port
        nvs = [_nv(k, v) for k, v in properties.items()]
        profile = RTC.ConnectorProfile(name, "", [port, client_port.ref], nvs)
        try:
            ret, profile = port.connect(profile)
        except CORBA.Exception as err:
            client_port.close()
            if is_not_active(err):
                raise NotActiveError("the component's port is gone: %s" % describe(err)) from err
            raise ConnectError("connect failed: %s" % describe(err)) from err
        if ret != RTC.RTC_OK:
            client_port.close()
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
        self.client_port.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def connect_service(orb, port, type_name, instance_name, name="rh_client"):
    """(Connection, provider object) of the provider ``type_name``/``instance_name`` on a
    service port; the object is the IOR the port published (``port.<type>.<instance>``,
    the form every OpenRTM version writes)."""
    iface = RTC.PortInterfaceProfile(instance_name, type_name, RTC.REQUIRED)
    client = ClientPort(orb, name + ".consumer", "CorbaPort", [iface])
    conn = Connection(orb, port, name, {"port.port_type": "CorbaPort"}, client)
    key = "port.%s.%s" % (type_name, instance_name)
    ior = conn.properties.get(key)
    if not ior or not ior.startswith("IOR:"):
        offered = sorted(k for k in conn.properties if k.startswith("port."))
        conn.close()
        raise ConnectError("the port publishes no %s (it offers %s)" % (
            key, ", ".join(offered) or "nothing"))
    return conn, orb.string_to_object(ior)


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
        client = ClientPort(orb, name + ".in", "DataInPort",
                            publish={"dataport.corba_cdr.inport_ior": ior})
        props = {"dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr",
                 "dataport.subscription_type": subscription, "dataport.data_type": DATA_TYPE,
                 "dataport.serializer.cdr.endian": "little",
                 "dataport.corba_cdr.inport_ior": ior}
        props.update(extra or {})
        try:
            self.connection = Connection(orb, port, name, props, client)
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
        client = ClientPort(orb, name + ".out", "DataOutPort")
        props = {"dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr",
                 "dataport.subscription_type": "flush", "dataport.data_type": DATA_TYPE,
                 "dataport.serializer.cdr.endian": "little"}
        self.connection = Connection(orb, port, name, props, client)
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

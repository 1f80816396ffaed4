"""The test process as an OpenRTM peer of component processes (the reliability tests'
helpers; their fixtures are in conftest.py).

Real processes only: each component runs in ``python -m rtmlite.rtcd -f <rtc.conf>`` of its
own (the way rtcd runs it), registered in an omniNames of the test module's own. The test
process is the peer, in plain omniORBpy with OpenRTM's IDL (rtctree's stubs): it takes part
in each connection with a hand-written ``PortService`` of its own, as an OpenRTM port would,
so nothing of the runtime or of the project's client is between the test and the wire.
Everything is on 127.0.0.1 and every process is ended by the PID started here.
"""
import os
import re
import signal
import sys
import threading
import time

import CosNaming
import omniORB
from omniORB import CORBA
from rtctree.rtc import RTC, RTC__POA, OpenRTM, OpenRTM__POA, SDOPackage

import rtsupport
from port_samples import N, thpos  # noqa: F401  (shared by the tests that import corba_peer)
from rh_client import ports
from rh_client.orb import activate as orb_activate, deactivate as orb_deactivate, get_orb
from rh_lab import rtcconf
from rtsupport import wait_until

REPO = rtsupport.REPO
EMBEDDED = rtsupport.child_env(RH_RTM_RUNTIME="embedded")
WRAPPER, UNIT, RMRC = "RH_HandCtrlWrapper", "RHUnitSim", "RMRCStandIn"
MODULES = {  # type name -> (module file, category, component configuration file or None)
    WRAPPER: (os.path.join(REPO, "RH_HandCtrlWrapper.py"), "Manipulator",
              os.path.join(REPO, "RH_HandCtrlWrapper.conf")),
    UNIT: (os.path.join(REPO, "rh_sim", "RHUnitSim.py"), "Simulator", None),
    RMRC: (os.path.join(REPO, "rh_sim", "RMRCStandIn.py"), "Simulator", None),
}
DATA_TYPE = "IDL:RTC/TimedDoubleSeq:1.0"
_TC = CORBA.TypeCode(CORBA.id(RTC.TimedDoubleSeq))
ORB_ARGS = ["-ORBclientCallTimeOutPeriod", "10000"]


# ---- the test process's ORB (rh_client's, with longer call timeouts) -------------------------

def orb():
    """The process's ORB (omniORB has one per process), root POA active."""
    return get_orb(ORB_ARGS)


def activate(servant):
    return orb_activate(orb(), servant)


def deactivate(servant):
    orb_deactivate(orb(), servant)


def describe(err):
    if isinstance(err, CORBA.SystemException):
        return "%s(%s)" % (type(err).__name__, omniORB.minorCodeToString(err) or err.minor())
    return repr(err)


def nv(name, value):
    return SDOPackage.NameValue(name, CORBA.Any(CORBA.TC_string, str(value)))


def nv_dict(nvlist):
    return {item.name: item.value.value() for item in nvlist}


def encode(values, tm=None):
    """A TimedDoubleSeq as the little-endian CDR octets a corba_cdr put carries."""
    if tm is None:
        now = time.time()
        tm = RTC.Time(int(now), int((now - int(now)) * 1e9))
    return omniORB.cdrMarshal(_TC, RTC.TimedDoubleSeq(tm, [float(v) for v in values]), True)


# ---- naming -----------------------------------------------------------------------------

def resolve(naming_address, instance):
    """The RTObject bound as ``<instance>.rtc`` in the naming service, or None."""
    root = orb().string_to_object("corbaloc:iiop:%s/NameService" % naming_address)
    root = root._narrow(CosNaming.NamingContext)
    try:
        obj = root.resolve([CosNaming.NameComponent(instance, "rtc")])
    except CosNaming.NamingContext.NotFound:
        return None
    return obj._narrow(RTC.RTObject)


# ---- our side of a connection -----------------------------------------------------------

class Stopped:
    """SIGSTOP the components' processes (they stop answering, their sockets stay open),
    SIGCONT on exit; ``at`` is when they were stopped."""

    def __init__(self, *components):
        self.pids = [c.process.pid for c in components]

    def __enter__(self):
        self.at = time.monotonic()
        for pid in self.pids:
            os.kill(pid, signal.SIGSTOP)
        return self

    def __exit__(self, *exc):
        for pid in self.pids:
            os.kill(pid, signal.SIGCONT)


class PeerPort(RTC__POA.PortService):
    """A hand-written port: the component's port calls it in notify_connect (where it adds
    ``publish`` to the profile, as an InPort publishes its IOR) and notify_disconnect."""

    def __init__(self, name, port_type, interfaces=(), publish=None):
        self.name = name
        self.port_type = port_type
        self.interfaces = list(interfaces)
        self.publish = dict(publish or {})
        self.profile = None
        self.disconnected = threading.Event()
        self.ref = activate(self)

    def get_port_profile(self):
        return RTC.PortProfile(self.name, self.interfaces, self.ref, [], None,
                               [nv("port.port_type", self.port_type)])

    def get_connector_profiles(self):
        return [self.profile] if self.profile else []

    def get_connector_profile(self, connector_id):
        return self.profile or RTC.ConnectorProfile("", "", [], [])

    def connect(self, connector_profile):
        return RTC.BAD_PARAMETER, connector_profile

    def disconnect(self, connector_id):
        return RTC.RTC_OK

    def disconnect_all(self):
        return RTC.RTC_OK

    def notify_connect(self, connector_profile):
        known = nv_dict(connector_profile.properties)
        for key, value in self.publish.items():
            if key not in known:
                connector_profile.properties.append(nv(key, value))
        self.profile = connector_profile
        return RTC.RTC_OK, connector_profile

    def notify_disconnect(self, connector_id):
        self.disconnected.set()
        return RTC.RTC_OK


class Connection:
    """A connector between a component's port and a PeerPort of ours; close() releases it."""

    def __init__(self, port, peer, properties, name="reliability"):
        self.port, self.peer = port, peer
        profile = RTC.ConnectorProfile(name, "", [port, peer.ref],
                                       [nv(k, v) for k, v in properties.items()])
        code, profile = port.connect(profile)
        if code != RTC.RTC_OK:
            deactivate(peer)
            raise AssertionError("connect refused: %s" % code)
        self.id = profile.connector_id
        self.properties = nv_dict(profile.properties)
        self.closed = False

    def close(self):
        if self.closed:
            return
        self.closed = True
        try:
            self.port.disconnect(self.id)
        except CORBA.Exception:   # the component is gone: nothing to release there
            pass
        deactivate(self.peer)


def data_properties(subscription="flush", **more):
    props = {"dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr",
             "dataport.subscription_type": subscription, "dataport.data_type": DATA_TYPE,
             "dataport.serializer.cdr.endian": "little"}
    props.update(more)
    return props


class Samples(OpenRTM__POA.InPortCdr, ports.Samples):
    """Our InPortCdr: every sample put to it, recorded as (monotonic arrival time, data list)."""

    def __init__(self):
        ports.Samples.__init__(self, pick=lambda value: list(value.data))
        self.bad = 0

    def put(self, data):
        try:
            value = omniORB.cdrUnmarshal(_TC, data, True)
        except Exception:
            self.bad += 1
            return OpenRTM.PORT_ERROR
        self(value)
        return OpenRTM.PORT_OK


class Tap:
    """Receive what an OutPort writes, in ``self.samples``. The writer's calls to us may
    take 2 s (not OpenRTM's 0.1 s): a busy test process is not a dead peer."""

    def __init__(self, port, subscription="flush", **more):
        more.setdefault("dataport.corba_cdr.call_timeout", "2")
        self.samples = Samples()
        self._inport = activate(self.samples)
        ior = orb().object_to_string(self._inport)
        peer = PeerPort("reliability.tap", "DataInPort",
                        publish={"dataport.corba_cdr.inport_ior": ior})
        props = data_properties(subscription, **more)
        props["dataport.corba_cdr.inport_ior"] = ior
        self.connection = Connection(port, peer, props, "reliability_tap")

    def close(self):
        self.connection.close()
        deactivate(self.samples)


class Injector:
    """Write samples to an InPort as an OutPort would (push, corba_cdr, put per sample)."""

    def __init__(self, port):
        peer = PeerPort("reliability.out", "DataOutPort")
        self.connection = Connection(port, peer, data_properties("flush"), "reliability_inject")
        ior = self.connection.properties["dataport.corba_cdr.inport_ior"]
        self.inport = orb().string_to_object(ior)._narrow(OpenRTM.InPortCdr)

    def put(self, values):
        return self.inport.put(encode(values))

    def put_raw(self, octets):
        return self.inport.put(octets)

    def close(self):
        self.connection.close()


def service(port):
    """(Connection, com_tool_ctrl object) through a service port (our REQUIRED interface)."""
    from rh_idl import _GlobalIDL
    iface = RTC.PortInterfaceProfile("com_tool_ctrl", "com_tool_ctrl", RTC.REQUIRED)
    peer = PeerPort("reliability.consumer", "CorbaPort", [iface])
    conn = Connection(port, peer, {"port.port_type": "CorbaPort"}, "reliability_service")
    ior = conn.properties["port.com_tool_ctrl.com_tool_ctrl"]
    return conn, orb().string_to_object(ior)._narrow(_GlobalIDL.com_tool_ctrl)


def link(out_port, in_port, subscription="flush", **more):
    """Connect two components' data ports (as rtcon does); the connector id."""
    profile = RTC.ConnectorProfile("reliability_link", "", [out_port, in_port],
                                   [nv(k, v) for k, v in data_properties(subscription,
                                                                         **more).items()])
    code, profile = out_port.connect(profile)
    assert code == RTC.RTC_OK, code
    return profile.connector_id


# ---- component processes ------------------------------------------------------------------

FAULTY_WRAPPER = r"""
# rtmlite's rtcd with RH_HandCtrlWrapper patched to fail on request (reliability tests):
# a ThPos sample whose width is FAULT_WIDTH makes the execution cycle raise (inside
# onExecute's own guard); while the file named by $RELIABILITY_FAULT_FILE exists,
# onActivated raises (out of the callback, into the runtime).
import os, sys
import RH_HandCtrlWrapper as w
FAULT_WIDTH = %r
_take = w.DataPath.take_thpos
def take_thpos(self, values, now):
    if len(values) and values[-1] == FAULT_WIDTH:
        raise RuntimeError("injected fault: ThPos width %%r" %% FAULT_WIDTH)
    return _take(self, values, now)
w.DataPath.take_thpos = take_thpos
_activated = w.RH_HandCtrlWrapper.onActivated
def onActivated(self, ec_id):
    if os.path.exists(os.environ.get("RELIABILITY_FAULT_FILE", "")):
        raise RuntimeError("injected fault in onActivated")
    return _activated(self, ec_id)
w.RH_HandCtrlWrapper.onActivated = onActivated
from rtmlite import rtcd
rtcd.run(["faulty-rtcd"] + sys.argv[1:])
"""
FAULT_WIDTH = -1234.5


def faulty_wrapper_argv():
    """Interpreter arguments (before ``-f rtc.conf``) of the fault-injecting rtcd; its
    rtc.conf must preload the module by name (write_conf(..., by_name=True))."""
    return ("-c", FAULTY_WRAPPER % FAULT_WIDTH)


def write_conf(directory, naming_address, type_name, rate=1000.0, params=None, extra=(),
               name=None, log_level="INFO", by_name=False):
    """An rtc.conf that preloads and precreates one component; ``params``: its
    configuration (``conf.default.*``, inline in rtc.conf); ``extra``: more lines;
    ``by_name``: preload the module by name from sys.path, not by file (so that a module
    already imported, and patched, is the one used)."""
    module, category, conf_file = MODULES[type_name]
    if by_name:
        module = os.path.join(str(directory), os.path.basename(module))
    keys = rtcconf.loopback_keys(naming_address, rate=rate, log_level=log_level)
    keys["naming.update.interval"] = "0.5"
    path = os.path.join(str(directory), name or "rtc-%s.conf" % type_name)
    return rtcconf.write(path, keys, rtcconf.component_keys(module, type_name, category, conf_file,
                                                            params, preload_by_name=by_name),
                         lines=extra)


class Component:
    """One component process and its RTObject, EC and ports, seen from the test process.

    The process is rtmlite's rtcd, or (``faulty``) the fault-injecting one, FAULTY_WRAPPER,
    or ``script`` (a component file run standalone, ``python X.py -f rtc.conf``).
    """

    def __init__(self, processes, directory, naming, type_name, rate=1000.0, params=None,
                 extra=(), conf_name=None, faulty=False, env=None, wait=True, script=None):
        self.type_name = type_name
        self.instance = type_name + "0"
        self.naming = naming
        self.conf = write_conf(directory, naming.address, type_name, rate, params, extra,
                               conf_name, by_name=faulty)
        argv = faulty_wrapper_argv() if faulty else (script,) if script else ("-m", "rtmlite.rtcd")
        self.process = processes.start([sys.executable] + list(argv) + ["-f", self.conf],
                                       env=dict(EMBEDDED, **(env or {})), name=type_name)
        self.offset = 0
        self.rtc = self.ec = None
        if wait:
            self.wait_registered()

    # -- output -------------------------------------------------------------------------
    def output(self):
        return self.process.output()

    def mark(self):
        """Start a new window of output for since_mark(), wait_for() and count()."""
        self.offset = len(self.output())

    def since_mark(self):
        return self.output()[self.offset:]

    def wait_for(self, pattern, timeout=10.0):
        """Wait until ``pattern`` (a regular expression) appears after the mark; the match."""
        regex = re.compile(pattern)

        def seen():
            match = regex.search(self.since_mark())
            if match is None and not self.process.alive():
                raise AssertionError("%s ended before printing %r:\n%s" % (
                    self.instance, pattern, self.output()))
            return match
        return wait_until(seen, timeout, what="%r in the output of %s" % (pattern, self.instance))

    def count(self, pattern):
        return len(re.findall(pattern, self.since_mark()))

    # -- CORBA --------------------------------------------------------------------------
    def wait_registered(self, timeout=20.0):
        self.wait_for(r"%s registered as" % self.instance, timeout)
        self.lookup()
        return self

    def lookup(self):
        """(Re)find the component in the naming service."""
        self.rtc = resolve(self.naming.address, self.instance)
        assert self.rtc is not None, "%s is not in the naming service" % self.instance
        self.ec = self.rtc.get_owned_contexts()[0]
        return self.rtc

    def state(self):
        return self.ec.get_component_state(self.rtc)

    def activate(self):
        return self.ec.activate_component(self.rtc)

    def deactivate(self):
        return self.ec.deactivate_component(self.rtc)

    def reset(self):
        return self.ec.reset_component(self.rtc)

    def port(self, name):
        for port in self.rtc.get_ports():
            if port.get_port_profile().name == "%s.%s" % (self.instance, name):
                return port
        raise AssertionError("%s has no port %s" % (self.instance, name))

    def connector_count(self, port_name):
        return len(self.port(port_name).get_connector_profiles())

    def ec_stats(self):
        """The EC's ``stats.*`` profile properties (rtmlite) as floats."""
        props = nv_dict(self.ec.get_profile().properties)
        return {k[len("stats."):]: float(v) for k, v in props.items() if k.startswith("stats.")}

    def configuration(self):
        return self.rtc.get_configuration()

    def values(self, set_id="default"):
        """{name: string} of a configuration set."""
        conf = self.configuration().get_configuration_set(set_id)
        return nv_dict(conf.configuration_data)

    def set_values(self, values, set_id="default", activate=True):
        """set_configuration_set_values (strings), then activate the set (as rtconf set)."""
        conf = self.configuration()
        result = conf.set_configuration_set_values(SDOPackage.ConfigurationSet(
            set_id, "", [nv(k, v) for k, v in values.items()]))
        if activate:
            conf.activate_configuration_set(set_id)
        return result

    def proc_counts(self):
        """(threads, open file descriptors, resident kB) of the process, from /proc."""
        pid = self.process.pid
        with open("/proc/%d/status" % pid, encoding="ascii") as f:
            status = f.read()
        threads = int(re.search(r"^Threads:\s+(\d+)", status, re.M).group(1))
        rss = int(re.search(r"^VmRSS:\s+(\d+)", status, re.M).group(1))
        return threads, len(os.listdir("/proc/%d/fd" % pid)), rss

    def path(self):
        """The rtshell path of the component."""
        return "/%s/%s.rtc" % (self.naming.address, self.instance)


class Feeder:
    """A background stream of samples into an InPort at about ``rate`` Hz (a sensor, or
    RMRC), until stop(); ``values`` (a list, or a function of the seconds since the start
    giving one) may be changed while it runs."""

    def __init__(self, port, values, rate=500.0):
        self.injector = Injector(port)
        self.values = values if callable(values) else list(values)
        self.start = time.monotonic()
        self.results = {}
        self._period = 1.0 / rate
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name="feeder")
        self._thread.start()

    def _run(self):
        while not self._stop.wait(self._period):
            values = self.values
            if callable(values):
                values = values(time.monotonic() - self.start)
            try:
                status = self.injector.put(values)
            except CORBA.Exception as err:
                status = describe(err)
            self.results[str(status)] = self.results.get(str(status), 0) + 1

    def stop(self):
        self._stop.set()
        self._thread.join(5.0)
        self.injector.close()

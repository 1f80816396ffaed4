"""The Manager: one per process, as OpenRTM's ``OpenRTM_aist.Manager``.

It takes its configuration from :mod:`rtmlite.managerconfig` (``rtc.conf`` over
OpenRTM's defaults), configures logging and the ORB, keeps the component factories, creates components (instance names
``TypeName0, TypeName1...``, configuration files merged as OpenRTM does), registers
them at every naming service of ``corba.nameservers`` and removes them again on exit.
The manager is the program's top, not library code, so it configures the root logger
from the ``logger.*`` keys.

Not implemented (README "not supported"): the RTM::Manager CORBA servant, master /
slave managers, composite components and the listener hooks.
"""
import importlib
import importlib.util
import logging
import os
import signal
import sys
import threading
import time

import CosNaming
from omniORB import CORBA
from rtctree.rtc import RTC, SDOPackage

from rtmlite import affinity, ior, naming, orb as _orb, portbase
from rtmlite.managerconfig import (
    INHERITED_KEYS,
    LOG_LEVELS,
    OPENRTM_VERSION,
    RTMLITE_VERSION,
    ConfigError,
    ManagerError,
    client_call_timeout,
    listening_endpoints,
    load_config,
    orb_args,
    split_list,
    split_unix_endpoints,
    to_bool,
    unsupported_settings,
)
from rtmlite.properties import Properties

log = logging.getLogger(__name__)

_COMPONENT_ID_FIELDS = ["vendor", "category", "implementation_id", "language", "version"]
_LOOP_TICK_S = 1.0
_SIGNAL_WATCHDOG_S = 5.0
# Shutdown bounds (s): each component's exit (deactivation, its connectors released in
# parallel, portbase.SHUTDOWN_CALL_TIMEOUT each), each naming service call, the ORB.
_EXIT_WAIT_S = 3.0
_NAMING_SHUTDOWN_TIMEOUT_S = 1.0
_HELPERS_WAIT_S = 0.2
_ORB_SHUTDOWN_WAIT_S = 1.0
_ORB_SHUTDOWN_BUSY_WAIT_S = 0.2


def _init_orb(args):
    """The ORB with these args. A Unix-domain endpoint omniORB cannot create (its socket
    directory, /tmp/omni-$USER or ORBunixTransportDirectory, not writable) is left out
    with a warning: TCP still serves every peer. Any other endpoint that cannot be opened
    is a ConfigError naming the arguments."""
    log.debug("ORB arguments: %s", args)
    try:
        return _orb.init(args)
    except CORBA.INITIALIZE as err:
        failure = err
    others, unix = split_unix_endpoints(args)
    if unix:
        try:
            orb = _orb.init(others)
        except CORBA.INITIALIZE:
            pass                    # not (only) the Unix-domain endpoint: report them all
        else:
            log.warning("corba.endpoints/corba.args: omniORB cannot create the Unix-domain "
                        "endpoint %s (is its socket directory, /tmp/omni-$USER or "
                        "ORBunixTransportDirectory, writable?); continuing without it",
                        ", ".join(unix))
            return orb
    raise ConfigError("corba.endpoints/corba.args: the ORB cannot open its endpoints (%s): %s "
                      "(address in use or not of this host?)" % (" ".join(args), failure))


def format_name(fmt, props, config):
    """Expand OpenRTM's naming tokens (%n %t %m %v %V %c %h %M %p %i %N %%, ${VAR}, $(VAR))."""
    instance = props.getProperty("instance_name")
    impl_id = props.getProperty("implementation_id")
    values = {
        "n": instance, "t": props.getProperty("type_name"), "m": props.getProperty("type_name"),
        "v": props.getProperty("version"), "V": props.getProperty("vendor"),
        "c": props.getProperty("category"), "h": config.getProperty("os.hostname"),
        "M": config.getProperty("manager.name"), "p": config.getProperty("manager.pid"),
        "i": impl_id, "N": instance[len(impl_id):] if impl_id and instance.startswith(impl_id)
        else instance, "%": "%",
    }
    out, i = [], 0
    while i < len(fmt):
        char = fmt[i]
        if char == "%" and i + 1 < len(fmt):
            out.append(values.get(fmt[i + 1], fmt[i + 1]))
            i += 2
        elif char == "$" and i + 1 < len(fmt) and fmt[i + 1] in "{(":
            close = fmt.find("}" if fmt[i + 1] == "{" else ")", i + 2)
            if close < 0:
                out.append(fmt[i:])
                break
            out.append(os.environ.get(fmt[i + 2:close], ""))
            i = close + 1
        else:
            out.append(char)
            i += 1
    return "".join(out)


def parse_component_args(comp_args):
    """``"Type?k=v&k2=v2"`` or ``"RTC:vendor:category:impl_id:language:version?..."``
    -> (id Properties, configuration Properties); ValueError when malformed."""
    head, sep, tail = str(comp_args).strip().partition("?")
    if "?" in tail:
        raise ValueError("invalid component arguments %r: more than one '?'" % comp_args)
    comp_id, conf = Properties(), Properties()
    if ":" in head:
        fields = [field.strip() for field in head.split(":")]
        if len(fields) != 6 or fields[0] != "RTC":
            raise ValueError("invalid component id %r: want RTC:vendor:category:"
                             "implementation_id:language:version" % head)
        for key, value in zip(_COMPONENT_ID_FIELDS, fields[1:], strict=True):
            comp_id.setProperty(key, value)
    else:
        comp_id.setProperty("implementation_id", head.strip())
    if not comp_id.getProperty("implementation_id"):
        raise ValueError("invalid component arguments %r: no type name" % comp_args)
    for pair in tail.split("&") if sep else []:
        key, eq, value = pair.partition("=")
        if eq and key.strip():
            conf.setProperty(key.strip(), value.strip())
    return comp_id, conf


def parse_preconnect(line):
    """One manager.components.preconnect entry (OpenRTM 1.1+): ``comp0.port0?port=comp1.port1
    &port=comp2.port2&dataflow_type=push&interface_type=corba_cdr&subscription_type=flush``
    -> (first port, [other ports], {connector property: value}). Keys ``port`` and
    ``port<N>`` name ports; every other key is a connector property, ``dataport.``
    prepended unless given; dataflow_type push and interface_type corba_cdr by default
    (OpenRTM's Manager.initPreConnection). ValueError when there is no first port."""
    head, _, query = str(line).strip().partition("?")
    first = head.strip()
    if not first:
        raise ValueError("no port before '?' (want comp0.port0?port=comp1.port1&...)")
    ports, settings = [], {}
    for pair in query.split("&") if query else []:
        if not pair.strip():
            continue
        key, _, value = pair.partition("=")
        key, value = key.strip(), value.strip()
        if not key:
            continue
        if key == "port" or (key.startswith("port") and key[4:].isdigit()):
            if value:
                ports.append(value)
            continue
        settings[key if key.startswith("dataport.") else "dataport." + key] = value
    settings.setdefault("dataport.dataflow_type", "push")
    settings.setdefault("dataport.interface_type", "corba_cdr")
    return first, ports, settings


def parse_component_path(name):
    """(naming service address or "*", naming path of the component) of a component named
    ``rtcname://host:port/context/Instance`` (OpenRTM 2.x; address ``*``: this manager's
    naming services; context ``*``: searched) or ``/host:port/context/Instance.rtc``
    (rtshell's form); (None, None) for a plain instance name."""
    name = str(name).strip()
    if name.startswith("rtcname") and "://" in name:
        rest = name.split("://", 1)[1]
        address, sep, path = rest.partition("/")
        if not sep or not path or not address:
            raise ManagerError("%s: want rtcname://host:port/context/Instance" % name)
        return address, path + ".rtc"
    if name.startswith("/"):
        address, sep, path = name[1:].partition("/")
        if not sep or not path or not path.endswith(".rtc"):
            raise ManagerError("%s: want /host:port/context/Instance.rtc" % name)
        return address, path
    if "://" in name:
        raise ManagerError("%s: only rtcname:// naming paths are supported" % name)
    return None, None


def split_port_spec(spec):
    """(component, port profile name or rtshell port name) of a preconnect port: OpenRTM's
    ``Instance.Port`` (the component is what comes before the last dot, the port the
    profile name ``Instance.Port``), ``rtcname://…/Instance.Port`` likewise, rtshell's
    ``/host:port/…/Instance.rtc:Port``."""
    spec = str(spec).strip()
    if spec.startswith("/"):
        comp, sep, port = spec.rpartition(":")
        if not sep or not port or not comp.endswith(".rtc"):
            raise ValueError("%s: want /host:port/context/Instance.rtc:Port" % spec)
        return comp, port
    comp, dot, _ = spec.rpartition(".")
    if not dot or not comp:
        raise ValueError("%s: want Instance.Port" % spec)
    return comp, spec.rsplit("/", 1)[-1]


def _find_rtc(server, path):
    """The object bound at path (``ctx/Name.rtc``); a first part ``*`` searches every
    context of the naming service for ``Name.rtc``."""
    head, sep, rest = path.partition("/")
    if sep and head == "*":
        return _search(server._root(), naming.to_name(rest), 0)
    return server.resolve(path)


def _search(context, name, depth):
    """Depth-first search of the naming tree for the name (a list of NameComponents)."""
    if depth > 8:
        return None
    try:
        return context.resolve(name)
    except CosNaming.NamingContext.NotFound:
        pass
    bindings, iterator = context.list(1000)
    if iterator is not None:
        iterator.destroy()
    for binding in bindings:
        if binding.binding_type == CosNaming.ncontext:
            child = context.resolve(binding.binding_name)._narrow(CosNaming.NamingContext)
            if child is not None:
                found = _search(child, name, depth + 1)
                if found is not None:
                    return found
    return None


def _configure_logging(config):
    """Root logger from logger.*; returns the handlers added (removed again at shutdown)."""
    for name, level in LOG_LEVELS.items():
        if level < logging.DEBUG:
            logging.addLevelName(level, name)
    root = logging.getLogger()
    if not to_bool(config.getProperty("logger.enable")):
        root.setLevel(LOG_LEVELS["SILENT"])
        return []
    handlers = []
    for target in split_list(config.getProperty("logger.file_name")):
        if target == "stdout":
            handlers.append(logging.StreamHandler(sys.stdout))
        elif target == "stderr":
            handlers.append(logging.StreamHandler(sys.stderr))
        else:
            try:
                handlers.append(logging.FileHandler(target, encoding="utf-8"))
            except OSError as err:
                for handler in handlers:
                    handler.close()
                raise ConfigError("logger.file_name: cannot open %s: %s" % (target, err)) from err
    formatter = logging.Formatter("%(asctime)s %(levelname)s: %(name)s: %(message)s",
                                  config.getProperty("logger.date_format") or None)
    for handler in handlers:
        handler.setFormatter(formatter)
        root.addHandler(handler)
    root.setLevel(LOG_LEVELS[config.getProperty("logger.log_level").strip().upper()])
    return handlers


# ---- factories and components ----------------------------------------------------

class _Factory:
    """A registered component class with its profile and its instance-number slots."""

    def __init__(self, profile, new_func, delete_func):
        self.profile = Properties(prop=profile)
        self.new = new_func
        self.delete = delete_func
        self.slots = set()

    @property
    def impl_id(self):
        return self.profile.getProperty("implementation_id") or self.profile.getProperty("type_name")

    def matches(self, comp_id):
        return all(not comp_id.getProperty(key) or
                   comp_id.getProperty(key) == (self.impl_id if key == "implementation_id"
                                                else self.profile.getProperty(key))
                   for key in _COMPONENT_ID_FIELDS)

    def take_slot(self):
        slot = 0
        while slot in self.slots:
            slot += 1
        self.slots.add(slot)
        return slot


class _Record:
    """A live component: its factory, number slot (None when named explicitly), names."""

    def __init__(self, comp, factory, slot, names):
        self.comp, self.factory, self.slot, self.names = comp, factory, slot, names


class Manager:
    """The process's manager; use Manager.init(argv) / Manager.instance()."""

    _instance = None
    _instance_lock = threading.Lock()

    @staticmethod
    def init(*args):
        """``init(argv)`` (or OpenRTM's ``init(argc, argv)``): create the manager once, return it."""
        argv = args[-1] if args else None
        if len(args) not in (0, 1, 2) or (argv is not None and not isinstance(argv, (list, tuple))):
            raise TypeError("Manager.init(argv) or Manager.init(argc, argv)")
        with Manager._instance_lock:
            if Manager._instance is None:
                Manager._instance = Manager(argv or [sys.argv[0] if sys.argv else "rtmlite"])
            return Manager._instance

    @staticmethod
    def instance():
        """The manager; created from the default rtc.conf search (no options) if init() was not called."""
        return Manager._instance or Manager.init([sys.argv[0] if sys.argv else "rtmlite"])

    def __init__(self, argv):
        self._config = load_config(argv)
        self._config.setProperty("logger.file_name", format_name(
            self._config.getProperty("logger.file_name"), self._config, self._config))
        self._root_level = logging.getLogger().level
        self._log_handlers = _configure_logging(self._config)
        log.info("rtmlite %s (OpenRTM-aist %s compatible) manager starting, pid %s, config %s",
                 RTMLITE_VERSION, OPENRTM_VERSION, os.getpid(),
                 self._config.getProperty("config_file") or "(defaults)")
        for message in unsupported_settings(self._config):
            log.warning("%s", message)
        cpus = affinity.parse_cpus(self._config.getProperty("manager.cpu_affinity"))
        if cpus:
            affinity.bind_process(cpus)      # before the ORB's threads, which inherit it
        try:
            self._orb = _init_orb(orb_args(self._config))
        except Exception:
            self._remove_log_handlers()
            raise
        self._publish_endpoints()
        portbase.end_shutdown()
        portbase.set_peer_call_timeout(client_call_timeout(self._config) or 10.0)
        self._update_interval = (float(self._config.getProperty("naming.update.interval"))
                                 if to_bool(self._config.getProperty("naming.update.enable")) else None)
        nameservers = (split_list(self._config.getProperty("corba.nameservers"), unique=True)
                       if to_bool(self._config.getProperty("naming.enable")) else [])
        self._naming = naming.NamingManager(self._orb, nameservers, self._update_interval)
        self._factories = []
        self._components = {}            # instance name -> _Record, creation order
        self._lock = threading.RLock()
        self._init_proc = None
        self._terminate = threading.Event()
        self._finished = threading.Event()
        self._loop_thread = None
        self._shut_down = False
        self._previous_handlers = {}
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                self._previous_handlers[signum] = signal.signal(signum, self._on_signal)

    # ---- OpenRTM API -------------------------------------------------------------
    def getConfig(self):
        return self._config

    def getORB(self):
        return self._orb

    def getPOA(self):
        return _orb.poa()

    def setModuleInitProc(self, proc):
        """proc(manager) runs in activateManager, after the preload modules (OpenRTM order)."""
        self._init_proc = proc

    def activateManager(self):
        """Load manager.modules.preload, run the init proc, create manager.components.precreate,
        make manager.components.preconnect, activate manager.components.preactivation
        (OpenRTM's order). Failures are logged, per item (as OpenRTM does)."""
        for module in split_list(self._config.getProperty("manager.modules.preload")):
            self._load(module, None, direct=True)
        if self._init_proc is not None:
            self._init_proc(self)
        for comp_args in split_list(self._config.getProperty("manager.components.precreate")):
            if self.createComponent(comp_args) is None:
                log.error("manager.components.precreate: %s was not created", comp_args)
        for line in split_list(self._config.getProperty("manager.components.preconnect")):
            self._preconnect(line)
        for name in split_list(self._config.getProperty("manager.components.preactivation")):
            self._activate(name)
        return True

    def load(self, module, initfunc=None):
        """Import a component module (``X.py`` found in manager.modules.load_path, or a module
        name) and call ``initfunc`` (default ``XInit``) with the manager; an RTC return code."""
        return self._load(module, initfunc, direct=False)

    def _load(self, module, initfunc, direct):
        """load(); direct=True (preload) falls back, as OpenRTM's activateManager does, to
        registering class ``X`` with the spec list ``x_spec`` when ``XInit`` is missing."""
        stem = os.path.basename(module).split(".")[0]
        initfunc = initfunc or stem + "Init"
        try:
            path = self._find_module(module)
            if path:
                directory = os.path.dirname(path)
                if directory not in sys.path:
                    sys.path.append(directory)   # sibling imports of the module (OpenRTM does so)
                spec = importlib.util.spec_from_file_location(stem, path)
                mod = importlib.util.module_from_spec(spec)
                sys.modules[stem] = mod
                spec.loader.exec_module(mod)
            else:
                mod = importlib.import_module(module)
            init = getattr(mod, initfunc, None)
            spec, cls = getattr(mod, stem.lower() + "_spec", None), getattr(mod, stem, None)
            if init is not None:
                init(self)
            elif direct and spec and cls:
                self.registerFactory(Properties(defaults_str=spec), cls, lambda comp: None)
                initfunc = "registerFactory(%s_spec, %s)" % (stem.lower(), stem)
            else:
                log.error("module %s has no %s(manager) function", module, initfunc)
                return RTC.BAD_PARAMETER
        except ManagerError as err:
            log.error("%s", err)
            return RTC.RTC_ERROR
        except Exception:      # a broken component module must not take the manager down
            log.exception("loading module %s failed", module)
            return RTC.RTC_ERROR
        log.info("module %s loaded (%s called)", module, initfunc)
        return RTC.RTC_OK

    def registerFactory(self, profile, new_func, delete_func):
        """Register a component class under its implementation_id; False if already known."""
        factory = _Factory(profile, new_func, delete_func)
        if not factory.impl_id:
            log.error("registerFactory: the profile has neither implementation_id nor type_name")
            return False
        with self._lock:
            if any(known.impl_id == factory.impl_id for known in self._factories):
                log.warning("registerFactory: %s is already registered", factory.impl_id)
                return False
            self._factories.append(factory)
        log.debug("factory %s registered", factory.impl_id)
        return True

    def getFactoryProfiles(self):
        with self._lock:
            return [Properties(prop=factory.profile) for factory in self._factories]

    def createComponent(self, comp_args):
        """Create, configure, initialise and register a component; None (logged) on failure."""
        try:
            comp_id, comp_conf = parse_component_args(comp_args)
        except ValueError as err:
            log.error("createComponent: %s", err)
            return None
        with self._lock:
            name = comp_conf.getProperty("instance_name")
            if name in self._components:
                return self._components[name].comp
            factory = next((f for f in self._factories if f.matches(comp_id)), None)
            if factory is None:
                log.error("createComponent(%s): no factory for %s (registered: %s)", comp_args,
                          comp_id.getProperty("implementation_id"),
                          ", ".join(f.impl_id for f in self._factories) or "none")
                return None
            slot = None if name else factory.take_slot()
        record = None
        try:
            props = self._component_properties(factory, comp_conf, name, slot)
            name = props.getProperty("instance_name")
            comp = factory.new(self)
            comp.setProperties(props)
            comp.setInstanceName(name)
            record = _Record(comp, factory, slot, split_list(props.getProperty("naming.names")))
            ret = comp.initialize()
        except Exception:       # a component's constructor or on_initialize failing
            log.exception("createComponent(%s) failed", comp_args)
            ret = None
        if ret != RTC.RTC_OK:
            if ret is not None:
                log.error("createComponent(%s): initialize() returned %s", comp_args, ret)
            self._discard(record)
            with self._lock:
                factory.slots.discard(slot)
            return None
        with self._lock:
            self._components[name] = record
        objref = comp.getObjRef()
        for path in record.names:
            where = self._naming.bind(path, objref)
            if where:
                log.info("%s registered as %s at %s", name, path, ", ".join(where))
        return comp

    def getComponent(self, instance_name):
        with self._lock:
            record = self._components.get(instance_name)
        return record.comp if record else None

    def getComponents(self):
        with self._lock:
            return [record.comp for record in self._components.values()]

    def notifyFinalized(self, comp):
        """Called by a component at the end of exit(): unbind its names, forget it, and shut
        the manager down when it was the last (manager.shutdown_on_nortcs)."""
        with self._lock:
            name = comp.getInstanceName()
            record = self._components.get(name)
            if record is None or record.comp is not comp:
                return
            del self._components[name]
            record.factory.slots.discard(record.slot)
            left = len(self._components)
        for path in record.names:
            self._naming.unbind(path)
        self._delete(record)
        log.info("%s finalized", name)
        if not left and not self._terminate.is_set() \
                and to_bool(self._config.getProperty("manager.shutdown_on_nortcs")) \
                and not to_bool(self._config.getProperty("manager.is_master")):
            log.info("no component left: manager shutting down (manager.shutdown_on_nortcs)")
            self.terminate()

    def runManager(self, no_block=False):
        """Serve until shutdown: blocks, or with no_block=True returns at once (a manager thread
        serves). Periodic work: naming.update, manager.shutdown_auto."""
        with self._lock:
            if self._loop_thread is not None or self._shut_down:
                return
            self._loop_thread = threading.current_thread()
            if no_block:
                self._loop_thread = threading.Thread(target=self._main, name="rtmlite-manager")
                self._loop_thread.start()
                return
        self._main()

    def terminate(self):
        """Ask the manager to shut down (safe from any thread, a signal handler or a CORBA call)."""
        self._terminate.set()

    def shutdown(self):
        """Exit every component, unbind the names, destroy the ORB.

        From the main thread this returns when it is done; from another thread (e.g. inside a
        CORBA call) while runManager serves, it only asks, so that the ORB can finish that call.
        """
        self.terminate()
        with self._lock:
            loop = self._loop_thread
        if loop is None:
            self._shutdown_manager()
        elif loop is not threading.current_thread() and threading.current_thread() is threading.main_thread():
            loop.join()

    def join(self):
        """Wait until the manager has shut down."""
        self._finished.wait()

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError("%r object has no attribute %r" % (type(self).__name__, name))
        raise AttributeError("rtmlite's Manager does not implement OpenRTM_aist.Manager.%s (the "
                             "supported subset is listed in rtmlite/README.md)" % name)

    # ---- internals ------------------------------------------------------------
    def _publish_endpoints(self):
        """The addresses the ORB listens on, as OpenRTM publishes them (the configured
        ``127.0.0.1:`` names no port), read from a reference the root POA makes."""
        ref = _orb.poa().create_reference("IDL:omg.org/CORBA/Object:1.0")
        try:
            addresses = ior.tcp_addresses(self._orb.object_to_string(ref))
        except ValueError as err:   # a form this reader does not know: only the key loses
            log.warning("cannot read the ORB's addresses from its object reference (%s); "
                        "corba.endpoints stays %r", err,
                        self._config.getProperty("corba.endpoints"))
            return
        for key, value in listening_endpoints(addresses).items():
            self._config.setProperty(key, value)

    def _component_properties(self, factory, comp_conf, name, slot):
        """Manager.py createComponent + configureComponent: spec <- inherited manager keys <-
        createComponent args <- type config file <- inline type keys <- instance config file
        <- inline instance keys; then naming.formats / naming.names."""
        props = Properties(prop=factory.profile)
        port_defaults = self._config.findNode("port")
        if port_defaults is not None:
            props.getNode("port").mergeProperties(port_defaults)
        for key in INHERITED_KEYS:
            if self._config.findNode(key) is not None and self._config.getProperty(key):
                props.setProperty(key, self._config.getProperty(key))
        props.mergeProperties(comp_conf)
        type_name = props.getProperty("type_name") or factory.impl_id
        if not name:
            name = type_name + str(slot)
        props.setProperty("instance_name", name)
        category = props.getProperty("category")
        files = []
        layer = self._config_layer(category + "." + type_name, files)
        layer.mergeProperties(self._config_layer(category + "." + name, files))
        layer.setProperty("config_file", ",".join(files))
        props.mergeProperties(layer)
        formats = split_list(props.getProperty("naming.formats"), unique=True)
        props.setProperty("naming.formats", ",".join(formats))
        props.setProperty("naming.names", ",".join(format_name(f, props, self._config) for f in formats))
        return props

    def _config_layer(self, prefix, files):
        """A component's config file named by ``<prefix>.config_file`` plus the inline
        ``<prefix>.*`` keys of rtc.conf."""
        layer = Properties()
        file_name = self._config.getProperty(prefix + ".config_file")
        if file_name:
            path = self._config_path(file_name)
            try:
                with open(path, encoding="utf-8") as stream:
                    layer.load(stream)
                files.append(file_name)
                log.info("component configuration file %s loaded (%s.config_file)", path, prefix)
            except (OSError, UnicodeDecodeError) as err:
                log.error("%s.config_file: cannot read %s: %s -- the component starts without it",
                          prefix, file_name, err)
        node = self._config.findNode(prefix)
        if node is not None:
            layer.mergeProperties(node)
        return layer

    def _config_path(self, file_name):
        """A relative config file name: from the working directory as OpenRTM does, else
        (rtmlite extension) from the directory of rtc.conf."""
        if os.path.isabs(file_name) or os.path.exists(file_name):
            return file_name
        conf_dir = os.path.dirname(self._config.getProperty("config_file"))
        beside = os.path.join(conf_dir, file_name)
        return beside if conf_dir and os.path.exists(beside) else file_name

    def _find_module(self, module):
        """Path of a module file, searching manager.modules.load_path; None for a module name."""
        is_file = module.endswith(".py") or os.sep in module
        candidates = [module] if os.path.isabs(module) else [
            os.path.join(directory, module if is_file else module + ".py")
            for directory in split_list(self._config.getProperty("manager.modules.load_path"))]
        for candidate in candidates:
            if os.path.isfile(candidate):
                return os.path.abspath(candidate)
        if is_file:
            raise ManagerError("module %s not found (manager.modules.load_path: %s)" % (
                module, self._config.getProperty("manager.modules.load_path")))
        return None

    # ---- preconnect / preactivation ------------------------------------------------------
    def _component_ref(self, name):
        """The RTObject of a hosted component (its instance name) or of one named by naming
        path (parse_component_path); ManagerError saying why not."""
        address, path = parse_component_path(name)
        if path is None:
            comp = self.getComponent(name)
            if comp is None:
                raise ManagerError("no component %s in this manager" % name)
            return comp.getObjRef()
        servers = [naming.NameServer(self._orb, a)
                   for a in ([address] if address != "*" else self._naming.addresses)]
        for server in servers:
            server.call_timeout = portbase.peer_call_timeout()
            try:
                found = _find_rtc(server, path)
            except (naming.NamingError, CORBA.Exception, ValueError) as err:
                log.debug("%s at %s: %s", name, server.address, err)
                continue
            if found is not None:
                rtc = found._narrow(RTC.RTObject)
                if rtc is not None:
                    portbase.set_call_timeout(rtc, portbase.peer_call_timeout())
                    return rtc
        raise ManagerError("%s is not bound at %s" % (
            name, address if address != "*" else
            ", ".join(s.address for s in servers) or "any naming service (none configured)"))

    def _port_ref(self, spec):
        """The PortService named by a preconnect port: ``Instance.Port``,
        ``rtcname://host:port/context/Instance.Port`` or ``/host:port/context/Instance.rtc:Port``."""
        comp_name, port_name = split_port_spec(spec)
        rtc = self._component_ref(comp_name)
        instance = None
        for port in rtc.get_ports():
            portbase.set_call_timeout(port, portbase.peer_call_timeout())
            name = port.get_port_profile().name
            if name == port_name:
                return port
            if "." not in port_name:     # the rtshell form names the port alone
                if instance is None:
                    instance = rtc.get_component_profile().instance_name
                if name == "%s.%s" % (instance, port_name):
                    return port
        raise ManagerError("%s has no port %s" % (comp_name, port_name))

    def _preconnect(self, line):
        """One manager.components.preconnect entry: every connection it names, or none."""
        try:
            first, targets, settings = parse_preconnect(line)
            port0 = self._port_ref(first)
            others = [self._port_ref(target) for target in targets]
        except (ManagerError, ValueError, CORBA.Exception) as err:
            log.error("manager.components.preconnect: %s: %s; not connected", line,
                      getattr(err, "args", [None])[0] if not isinstance(err, CORBA.Exception)
                      else portbase._describe(err))
            return False
        props = [SDOPackage.NameValue(key, CORBA.Any(CORBA.TC_string, value))
                 for key, value in settings.items()]
        made = []
        for other in others or [None]:
            ports = [port0] if other is None else [port0, other]
            profile = RTC.ConnectorProfile(line, "", ports, list(props))
            try:
                code, profile = port0.connect(profile)
                why = None if code == RTC.RTC_OK else str(code)
            except CORBA.Exception as err:
                why = portbase._describe(err)
            if why is not None:
                log.error("manager.components.preconnect: %s: connecting %s failed (%s); "
                          "%s", line, "the ports" if other is not None else first, why,
                          "undoing the %d made for this entry" % len(made) if made else
                          "not connected")
                for connector_id in made:
                    try:
                        port0.disconnect(connector_id)
                    except CORBA.Exception as err:
                        log.warning("manager.components.preconnect: undoing connector %s: %s",
                                    connector_id, portbase._describe(err))
                return False
            made.append(profile.connector_id)
        log.info("manager.components.preconnect: %s: connected (%s)", line, ", ".join(made))
        return True

    def _activate(self, name):
        """One manager.components.preactivation entry: a hosted component or a naming path."""
        try:
            objref = self._component_ref(name)
            contexts = objref.get_owned_contexts()
            ret = contexts[0].activate_component(objref) if contexts else None
        except (ManagerError, CORBA.Exception) as err:
            log.error("manager.components.preactivation: %s: %s", name,
                      err if isinstance(err, ManagerError) else portbase._describe(err))
            return
        if ret != RTC.RTC_OK:
            log.error("manager.components.preactivation: activating %s failed (%s)", name, ret)
        else:
            log.info("manager.components.preactivation: %s activated", name)

    def _discard(self, record):
        """Finalise a component whose creation failed (OpenRTM calls exit() on it)."""
        if record is None:
            return
        try:
            record.comp.exit()
        except Exception:
            log.exception("exit() of the failed component %s raised", record.comp.getInstanceName())
        self._delete(record)

    @staticmethod
    def _delete(record):
        try:
            record.factory.delete(record.comp)
        except Exception:
            log.exception("the delete function of %s raised", record.factory.impl_id)

    def _remove_log_handlers(self):
        root = logging.getLogger()
        for handler in self._log_handlers:
            root.removeHandler(handler)
            handler.close()
        root.setLevel(self._root_level)

    @staticmethod
    def _exit_component(comp):
        try:
            comp.exit()
        except Exception:
            log.exception("exit() of %s raised", comp.getInstanceName())

    def _on_signal(self, signum, frame):
        if self._terminate.is_set():
            os._exit(128 + signum)        # a second signal: the user insists
        log.info("signal %s: shutting down", signal.Signals(signum).name)
        self.terminate()
        watchdog = threading.Timer(_SIGNAL_WATCHDOG_S, os._exit, (128 + signum,))
        watchdog.daemon = True
        watchdog.start()

    def _main(self):
        now = time.monotonic()
        next_update = now + self._update_interval if self._update_interval else None
        auto = (to_bool(self._config.getProperty("manager.shutdown_auto"))
                and not to_bool(self._config.getProperty("manager.is_master")))
        auto_period = float(self._config.getProperty("manager.auto_shutdown_duration"))
        next_auto = now + auto_period
        tick = min(_LOOP_TICK_S, self._update_interval or _LOOP_TICK_S)
        while not self._terminate.wait(tick):
            now = time.monotonic()
            if next_update is not None and now >= next_update:
                self._naming.update()
                next_update = now + self._update_interval
            if auto and now >= next_auto:
                next_auto = now + auto_period
                if not self.getComponents():
                    log.info("no component for %.0f s: manager shutting down "
                             "(manager.shutdown_auto)", auto_period)
                    self.terminate()
        self._shutdown_manager()

    def _shutdown_manager(self):
        with self._lock:
            if self._shut_down:
                return
            self._shut_down = True
        log.info("manager shutting down")
        started = time.monotonic()
        portbase.begin_shutdown()     # every peer call from now on is short
        self._naming.set_call_timeout(_NAMING_SHUTDOWN_TIMEOUT_S)
        exits = []
        for comp in reversed(self.getComponents()):    # all at once: one bound for all
            thread = threading.Thread(target=self._exit_component, args=(comp,), daemon=True,
                                      name="rtmlite-exit-%s" % comp.getInstanceName())
            thread.start()
            exits.append(thread)
        for thread in exits:
            thread.join(max(0.0, started + _EXIT_WAIT_S - time.monotonic()))
            if thread.is_alive():
                log.warning("%s: exit() has not returned after %.1f s; shutting down without it",
                            thread.name[len("rtmlite-exit-"):], _EXIT_WAIT_S)
        with self._lock:
            leftovers = list(self._components.values())
            self._components.clear()
        for record in leftovers:     # components whose exit() did not notify us
            for path in record.names:
                self._naming.unbind(path)
        self._naming.unbind_all()
        # A helper thread of ours still inside a call to a peer (a disconnect notification
        # begun before the shutdown, bounded by the ORB's call timeout) holds the ORB's
        # shutdown until its call returns: the ORB is then left to finish in the
        # background, and rtcd ends the process without interpreter teardown (rtcd.leave).
        running = portbase.wait_helpers(_HELPERS_WAIT_S)
        wait = _ORB_SHUTDOWN_WAIT_S
        if running:
            log.info("still in a call to a peer: %s; not waiting for it", ", ".join(running))
            wait = _ORB_SHUTDOWN_BUSY_WAIT_S
        try:
            if not _orb.shutdown(wait):
                log.info("the ORB's shutdown goes on in the background (a call in progress)")
        except Exception:           # e.g. shutdown() called inside a CORBA call without runManager
            log.exception("ORB shutdown failed")
        log.info("shutdown took %.2f s", time.monotonic() - started)
        portbase.end_shutdown()
        if threading.current_thread() is threading.main_thread():
            for signum, handler in self._previous_handlers.items():
                signal.signal(signum, handler)
        log.info("manager shut down")
        self._remove_log_handlers()
        with Manager._instance_lock:
            if Manager._instance is self:
                Manager._instance = None
        self._finished.set()

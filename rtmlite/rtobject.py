"""The component base class: an ``OpenRTM::DataFlowComponent`` servant with the SDO and
Configuration interfaces tools use, its owned periodic EC, ports and bound configuration
(docs/openrtm-wire.md §1.2, §1.3, §2, §7).

A component written for OpenRTM-aist-Python subclasses ``DataFlowComponentBase`` and
overrides the ``on*`` callbacks; the CORBA operations (``on_execute`` …) wrap them as
OpenRTM does: a Python exception is logged with its traceback (once per place; repeats
are rate-limited) and counts as ``RTC_ERROR``; so does a return value that is not an
``RTC.ReturnCode_t`` (e.g. a forgotten ``return``), so the process never dies of it and the
component goes to ERROR where OpenRTM would.

rtmlite-only additions (a component must not depend on them to run on OpenRTM):
``onConfigurationValue(name, value_str)`` (a validator hook, see its docstring) and
``getExecutionContextStats(ec_id)``.

Differences from OpenRTM-aist-Python 2.1.0, on purpose (see also config.py and ec.py):
* ``exit()`` called on the component's own EC thread (from a callback) continues in a new
  thread, so the synchronous deactivation cannot dead-lock the EC; PY would time out.
* ``addInPort``/``addOutPort`` give the port ``port.<kind>.dataport.*`` overlaid by the
  port's own ``port.<kind>.<name>.*`` (PY overlays the general keys over the specific ones).
* a port name clash is refused before the port is touched (PY sets the owner first).
* the only SDO service consumer is the ComponentObserver (observer.py);
  ``get_service_profile``/``get_sdo_service``/``get_status`` raise InvalidParameter,
  ``get_monitoring`` raises InterfaceNotImplemented.
"""
import logging
import sys
import threading
import traceback
import uuid

from omniORB import CORBA
from rtctree.rtc import RTC, OpenRTM__POA, SDOPackage

from rtmlite import affinity, nvutil, orb, portbase
from rtmlite.config import ConfigAdmin, Configuration
from rtmlite.ec import ECOTHER_OFFSET, PeriodicExecutionContext, check_scheduling
from rtmlite.observer import EC_STATUS, PORT_PROFILE, RTC_STATUS, ObserverHub
from rtmlite.properties import Properties, yes_no
from rtmlite.ratelimit import RateLimitedLogs

_log = logging.getLogger(__name__)
_throttle = RateLimitedLogs(_log, interval=10.0)

OK = RTC.RTC_OK
_RETURN_CODES = frozenset(RTC.ReturnCode_t._items)
# user callbacks whose failure moves the component (OpenRTM's RTObjectStateMachine)
_CONSEQUENCE = {"onActivated": "the component goes to ERROR", "onExecute": "the component goes to ERROR",
                "onStateUpdate": "the component goes to ERROR", "onRateChanged": "the component goes to ERROR",
                "onReset": "the component stays in ERROR", "onInitialize": "initialisation failed"}

_DEFAULTS = [
    "exec_cxt.periodic.type", "PeriodicExecutionContext",
    "exec_cxt.periodic.rate", "1000",
    "exec_cxt.sync_transition", "YES",
    "exec_cxt.transition_timeout", "0.5",
    ""]


def _nvlist(pairs):
    return [SDOPackage.NameValue(key, nvutil.text_any(value)) for key, value in pairs]


class DataFlowComponentBase(OpenRTM__POA.DataFlowComponent):
    """OpenRTM's DataFlowComponentBase: subclass it and override the on* callbacks."""

    def __init__(self, manager=None):
        self._manager = manager
        self._properties = Properties(defaults_str=_DEFAULTS)
        self._ports = []
        self._observers = ObserverHub(lambda: list(self._ports))
        self._configsets = ConfigAdmin(self._properties.getNode("conf"), self.onConfigurationValue,
                                       self._observers)
        self._sdo_config = Configuration(self._configsets, self._observers)
        self.setInstanceName(str(uuid.uuid4()))
        self._port_names = {}
        self._owned = []          # PeriodicExecutionContext servants; handle = index
        self._other = []          # participating ECs (objrefs or None); handle = 1000 + index
        self._objref = None
        self._lock = threading.RLock()
        self._created = True
        self._exiting = False
        self._finalized = False
        self._failed_places = set()

    # ---- user callbacks (OpenRTM names; override) -------------------------------------
    def onInitialize(self):
        return OK

    def onFinalize(self):
        return OK

    def onStartup(self, ec_id):
        return OK

    def onShutdown(self, ec_id):
        return OK

    def onActivated(self, ec_id):
        return OK

    def onDeactivated(self, ec_id):
        return OK

    def onAborting(self, ec_id):
        return OK

    def onError(self, ec_id):
        return OK

    def onReset(self, ec_id):
        return OK

    def onExecute(self, ec_id):
        return OK

    def onStateUpdate(self, ec_id):
        return OK

    def onRateChanged(self, ec_id):
        return OK

    def onConfigurationValue(self, name, value_str):
        """rtmlite-only validator hook: None accepts value_str for parameter name, a string
        refuses it (the string is the reason shown to the user, e.g. by rtconf).

        Called only for bound parameters, after value_str converted to the variable's type,
        whenever a new value is offered: from an ORB thread (set_configuration_set_values,
        which then raises InvalidParameter) and on the EC thread when a set is applied (the
        old value is kept) — so it must be quick, thread-safe and free of side effects.
        OpenRTM never calls it, so a component must not rely on it for safety there.
        """
        return None

    # ---- callback plumbing ------------------------------------------------------------
    def _raised(self, name):
        """Log the exception in user callback name (traceback once per place); RTC_ERROR."""
        tb = traceback.extract_tb(sys.exc_info()[2])
        place = (name, tb[-1].filename, tb[-1].lineno) if tb else (name,)
        consequence = _CONSEQUENCE.get(name, "taken as RTC_ERROR")
        if place not in self._failed_places:
            self._failed_places.add(place)
            _log.error("%s.%s raised an exception: %s", self.getInstanceName(), name, consequence, exc_info=True)
        else:
            _throttle.log(logging.ERROR, (id(self), place), "%s.%s raised an exception again: %s",
                          self.getInstanceName(), name, consequence)
        return RTC.RTC_ERROR

    def _returned(self, name, ret):
        """Check a non-OK result of user callback name; anything not a ReturnCode_t is RTC_ERROR."""
        if ret not in _RETURN_CODES:
            _throttle.log(logging.ERROR, (id(self), name, "type"),
                          "%s.%s returned %r, not an RTC.ReturnCode_t (missing 'return RTC.RTC_OK'?): "
                          "taken as RTC_ERROR, %s", self.getInstanceName(), name, ret,
                          _CONSEQUENCE.get(name, "which is ignored"))
            return RTC.RTC_ERROR
        if name in _CONSEQUENCE:
            _throttle.log(logging.WARNING, (id(self), name, ret), "%s.%s returned %s: %s",
                          self.getInstanceName(), name, ret, _CONSEQUENCE[name])
        return ret

    def _invoke(self, name, *args):
        try:
            ret = getattr(self, name)(*args)
        except Exception:
            return self._raised(name)
        return ret if ret is OK else self._returned(name, ret)

    def _tell(self, kind, what, ec_id, ret=OK):
        """An observer event ``<what>:<ec_id>`` after a successful callback (none observing:
        one empty-tuple test)."""
        if ret is OK and self._observers.observers:
            self._observers.post(kind, "%s:%s" % (what, ec_id))
        return ret

    # ---- CORBA: ComponentAction / DataFlowComponentAction --------------------------------
    def on_initialize(self):
        """onInitialize, then the initial configuration set (configuration.active_config or
        default) is activated and applied."""
        ret = self._invoke("onInitialize")
        active = self._properties.getProperty("configuration.active_config", "default")
        if not self._configsets.haveConfig(active):
            _log.warning("%s: configuration.active_config %r is not a configuration set; using 'default'",
                         self.getInstanceName(), active)
            active = "default"
        self._configsets.activateConfigurationSet(active)
        self._configsets.update(active)
        return ret

    def on_finalize(self):
        return self._tell(RTC_STATUS, "FINALIZE", 0, self._invoke("onFinalize"))

    def on_startup(self, ec_id):
        return self._tell(EC_STATUS, "STARTUP", ec_id, self._invoke("onStartup", ec_id))

    def on_shutdown(self, ec_id):
        return self._tell(EC_STATUS, "SHUTDOWN", ec_id, self._invoke("onShutdown", ec_id))

    def on_activated(self, ec_id):
        """Pending configuration first, then onActivated, then the ports' interfaces."""
        self._configsets.update()
        try:
            ret = self.onActivated(ec_id)
            for port in self._ports:
                port.activateInterfaces()
        except Exception:
            return self._raised("onActivated")
        return self._tell(RTC_STATUS, "ACTIVE", ec_id, ret) if ret is OK else self._returned("onActivated", ret)

    def on_deactivated(self, ec_id):
        """Ports' interfaces first, then onDeactivated."""
        try:
            for port in self._ports:
                port.deactivateInterfaces()
        except Exception:
            self._raised("deactivateInterfaces")
        return self._tell(RTC_STATUS, "INACTIVE", ec_id, self._invoke("onDeactivated", ec_id))

    def on_aborting(self, ec_id):
        return self._tell(RTC_STATUS, "ERROR", ec_id, self._invoke("onAborting", ec_id))

    def on_error(self, ec_id):
        """onError, then pending configuration."""
        ret = self._invoke("onError", ec_id)
        self._configsets.update()
        return ret

    def on_reset(self, ec_id):
        return self._tell(RTC_STATUS, "INACTIVE", ec_id, self._invoke("onReset", ec_id))

    def on_execute(self, ec_id):
        try:
            ret = self.onExecute(ec_id)
        except Exception:
            return self._raised("onExecute")
        return ret if ret is OK else self._returned("onExecute", ret)

    def on_state_update(self, ec_id):
        """onStateUpdate, then pending configuration (seen by the next tick's onExecute)."""
        try:
            ret = self.onStateUpdate(ec_id)
        except Exception:
            ret = self._raised("onStateUpdate")
        self._configsets.update()
        return ret if ret is OK else self._returned("onStateUpdate", ret)

    def on_rate_changed(self, ec_id):
        return self._tell(EC_STATUS, "RATE_CHANGED", ec_id, self._invoke("onRateChanged", ec_id))

    # ---- CORBA: LightweightRTObject -------------------------------------------------------
    def initialize(self):
        """Create the owned EC from exec_cxt.* properties, on_initialize, start the EC.

        BAD_PARAMETER (logged) for unusable EC options; onInitialize's failure is returned
        and the EC is not started, as in OpenRTM."""
        with self._lock:
            if not self._created or self._owned:
                return RTC.PRECONDITION_NOT_MET
            try:
                ec = self._create_context()
            except ValueError as err:
                _log.error("%s: cannot create the execution context: %s", self.getInstanceName(), err)
                return RTC.BAD_PARAMETER
            self._owned.append(ec)
            ec.bindComponent(self, 0)
        ret = self.on_initialize()
        self._created = False
        if ret != OK:
            _log.error("%s: onInitialize failed (%s); the execution context is not started",
                       self.getInstanceName(), ret)
            return ret
        for ec in self._owned:
            ec.start()
        return OK

    def _create_context(self):
        props = self._properties
        kind = props.getProperty("exec_cxt.periodic.type")
        if kind != "PeriodicExecutionContext":
            _log.warning("%s: exec_cxt.periodic.type %r is not supported; using PeriodicExecutionContext",
                         self.getInstanceName(), kind)
        text = props.getProperty("exec_cxt.periodic.rate")
        try:
            rate = float(text)
        except ValueError:
            raise ValueError("exec_cxt.periodic.rate %r is not a number of Hz" % text) from None
        sync = yes_no(props.getProperty("exec_cxt.sync_transition"), True)
        options = {}
        for kind, key in (("activation", "activation"), ("deactivation", "deactivation"), ("reset", "reset")):
            options["sync_" + kind] = yes_no(props.getProperty("exec_cxt.sync_" + key, ""), sync)
            text = props.getProperty("exec_cxt.%s_timeout" % key) or props.getProperty("exec_cxt.transition_timeout")
            try:
                options[kind + "_timeout"] = float(text)
            except ValueError:
                raise ValueError("exec_cxt.transition_timeout %r is not a number of seconds" % text) from None
        text = props.getProperty("exec_cxt.periodic.max_catchup").strip() or "0"
        try:
            options["max_catchup"] = int(text)
        except ValueError:
            raise ValueError("exec_cxt.periodic.max_catchup %r is not a whole number of slots" % text) from None
        options["priority"], options["policy"] = check_scheduling(
            props.getProperty("exec_cxt.periodic.priority"), props.getProperty("exec_cxt.periodic.policy"))
        text = props.getProperty("exec_cxt.cpu_affinity")
        try:
            options["cpus"] = affinity.parse_cpus(text)
        except ValueError as err:
            raise ValueError("exec_cxt.cpu_affinity %r: %s" % (text, err)) from None
        return PeriodicExecutionContext(rate, name="%s.ec%d" % (self.getInstanceName(), len(self._owned)),
                                        **options)

    def finalize(self):
        """Only as the last step of exit() (PRECONDITION_NOT_MET otherwise, as OpenRTM)."""
        with self._lock:
            if self._created or not self._exiting:
                return RTC.PRECONDITION_NOT_MET
            if self._finalized:
                return OK
            self._finalized = True
        self._other = []
        ret = self.on_finalize()
        self._shutdown()
        return ret

    def exit(self):
        """§2.6: deactivate (ACTIVE) / reset (ERROR) in every EC, leave foreign ECs,
        on_finalize, finalise ports, stop owned ECs (on_shutdown), deactivate servants, then
        ``manager.notifyFinalized(self)``. Called on the component's own EC thread (a
        callback exiting its component) it continues in a new thread and returns RTC_OK."""
        with self._lock:
            if self._created:
                return RTC.PRECONDITION_NOT_MET
            if self._exiting:
                return OK
            if any(ec.isCurrentThread() for ec in self._owned):
                threading.Thread(target=self.exit, name="rtmlite-exit-" + self.getInstanceName()).start()
                return OK
            self._exiting = True
        ref = self.getObjRef()
        for org in list(self._sdo_config.organizations):
            try:
                org.remove_member(self.getInstanceName())
            except Exception as err:
                _log.warning("%s: leaving an organization failed: %r", self.getInstanceName(), err)
        for ec in self._owned + [ec for ec in self._other if ec is not None]:
            try:
                state = ec.get_component_state(ref)
                if state == RTC.ACTIVE_STATE:
                    ec.deactivate_component(ref)
                elif state == RTC.ERROR_STATE:
                    ec.reset_component(ref)
            except Exception as err:
                _log.warning("%s: leaving ACTIVE/ERROR in an execution context failed: %r",
                             self.getInstanceName(), err)
        for ec in [ec for ec in self._other if ec is not None]:
            try:
                ec.remove_component(ref)
            except Exception as err:
                _log.warning("%s: remove_component on a participating EC failed: %r", self.getInstanceName(), err)
        return self.finalize()

    def _shutdown(self):
        try:    # every connector of every port at once: one call timeout for all hung peers
            portbase.release_ports(list(self._ports))
        except Exception:
            _log.exception("%s: releasing its connectors failed", self.getInstanceName())
        for port in self._ports:
            try:
                port.finalize()
            except Exception:
                _log.exception("%s: finalising port %s failed", self.getInstanceName(), port.getName())
        for ec in self._owned:
            try:
                ec.finalize()
            except Exception:
                _log.exception("%s: finalising its execution context failed", self.getInstanceName())
        self._observers.remove_all()
        for servant in (self._sdo_config, self):
            try:
                orb.deactivate(servant)
            except Exception:       # e.g. the ORB already shut down
                _log.exception("%s: deactivating its servants failed", self.getInstanceName())
        notify = getattr(self._manager, "notifyFinalized", None)
        if notify is not None:
            try:
                notify(self)
            except Exception:
                _log.exception("%s: manager.notifyFinalized failed", self.getInstanceName())

    def is_alive(self, exec_context):
        return self.get_context_handle(exec_context) != -1

    def get_context(self, ec_id):
        if 0 <= ec_id < len(self._owned):
            return self._owned[ec_id].getObjRef()
        index = ec_id - ECOTHER_OFFSET
        if 0 <= index < len(self._other):
            return self._other[index]
        return None

    def get_owned_contexts(self):
        return [ec.getObjRef() for ec in self._owned]

    def get_participating_contexts(self):
        return [ec for ec in self._other if ec is not None]

    def get_context_handle(self, cxt):
        if CORBA.is_nil(cxt):
            return -1
        for i, ec in enumerate(self._owned):
            if cxt._is_equivalent(ec.getObjRef()):
                return i
        for i, ec in enumerate(self._other):
            if ec is not None and cxt._is_equivalent(ec):
                return ECOTHER_OFFSET + i
        return -1

    def attach_context(self, exec_context):
        """A foreign EC's add_component: remember it, return its handle 1000+i (-1 if not an EC)."""
        try:
            ecs = exec_context._narrow(RTC.ExecutionContextService)
        except CORBA.Exception:
            ecs = None
        if CORBA.is_nil(ecs):
            return -1
        with self._lock:
            free = [i for i, ec in enumerate(self._other) if ec is None]
            if free:
                self._other[free[0]] = ecs
            else:
                self._other.append(ecs)
            handle = ECOTHER_OFFSET + (free[0] if free else len(self._other) - 1)
        self._tell(EC_STATUS, "ATTACHED", handle)
        return handle

    def detach_context(self, ec_id):
        index = ec_id - ECOTHER_OFFSET
        with self._lock:
            if not 0 <= index < len(self._other) or self._other[index] is None:
                return RTC.BAD_PARAMETER
            self._other[index] = None
        return self._tell(EC_STATUS, "DETACHED", ec_id)

    # ---- CORBA: RTObject -------------------------------------------------------------------
    def get_component_profile(self):
        """Under the configuration lock: the properties hold the sets (``conf.*``), which an
        Apply may be editing from another ORB thread while a tool polls the profile."""
        props = self._properties
        with self._configsets.lock:
            items = props.items()
        return RTC.ComponentProfile(
            props.getProperty("instance_name"), props.getProperty("type_name"),
            props.getProperty("description"), props.getProperty("version"), props.getProperty("vendor"),
            props.getProperty("category"), [port.getPortProfile() for port in self._ports], None,
            _nvlist(items))

    def get_ports(self):
        return [port.getPortRef() for port in self._ports]

    # ---- CORBA: SDO --------------------------------------------------------------------------
    def get_owned_organizations(self):
        return []

    def get_sdo_id(self):
        return self.getInstanceName()

    def get_sdo_type(self):
        return self._properties.getProperty("description")

    def get_device_profile(self):
        return SDOPackage.DeviceProfile("", "", "", "", [])

    def get_service_profiles(self):
        return []

    def get_service_profile(self, id_):
        raise SDOPackage.InvalidParameter("no SDO service profile %r" % id_)

    def get_sdo_service(self, id_):
        raise SDOPackage.InvalidParameter("no SDO service %r" % id_)

    def get_configuration(self):
        return self._sdo_config.getObjRef()

    def get_monitoring(self):
        raise SDOPackage.InterfaceNotImplemented("Monitoring is not implemented")

    def get_organizations(self):
        return list(self._sdo_config.organizations)

    def get_status_list(self):
        return []

    def get_status(self, nme):
        raise SDOPackage.InvalidParameter("no status %r" % nme)

    # ---- the API a component sees (OpenRTM names) ----------------------------------------
    def getObjRef(self):
        """This component's RTC.RTObject reference (activates the servant on first call)."""
        with self._lock:
            if self._objref is None:
                self._objref = orb.activate(self)
            return self._objref

    def rtshell_paths(self):
        """The component's rtshell paths, ``/<naming service>/<name>``, one per name and
        naming service (for messages that tell the user a command)."""
        names = [n.strip() for n in self._properties.getProperty("naming.names").split(",")
                 if n.strip()]
        config = getattr(self._manager, "getConfig", None)
        servers = config().getProperty("corba.nameservers") if config is not None else ""
        servers = [a.strip() for a in servers.split(",") if a.strip()]
        return ["/%s/%s" % (server, name) for server in servers for name in names]

    def getInstanceName(self):
        return self._properties.getProperty("instance_name")

    def setInstanceName(self, instance_name):
        self._properties.setProperty("instance_name", instance_name)

    def getTypeName(self):
        return self._properties.getProperty("type_name")

    def getDescription(self):
        return self._properties.getProperty("description")

    def getVersion(self):
        return self._properties.getProperty("version")

    def getVendor(self):
        return self._properties.getProperty("vendor")

    def getCategory(self):
        return self._properties.getProperty("category")

    def getNamingNames(self):
        return [name.strip() for name in self._properties.getProperty("naming.names").split(",") if name.strip()]

    def getProperties(self):
        return self._properties

    def setProperties(self, prop):
        """Merge prop (spec, manager and .conf keys: conf.<set>.<param> become config sets)."""
        with self._configsets.lock:
            self._properties.mergeProperties(prop)

    def addPort(self, port):
        """Own port and list it in get_ports(); False (and an error logged) on a name clash."""
        name = port.getName()
        prefix = self.getInstanceName() + "."
        if name.startswith(prefix):
            name = name[len(prefix):]
        with self._lock:
            if name in self._port_names:
                _log.error("%s: cannot add port %r: the component already has a port of that name",
                           self.getInstanceName(), name)
                return False
            port.setOwner(self.getObjRef(), self.getInstanceName())
            port.observers = self._observers
            port.rtshell_paths = self.rtshell_paths
            self._port_names[name] = port
            self._ports.append(port)
        self._tell(PORT_PROFILE, "ADD", port.getName())
        return True

    def addInPort(self, name, inport):
        """addPort, then the port's init() with ``port.inport.dataport.*`` overlaid by
        ``port.inport.<name>.*`` (OpenRTM overlays the other way round; specific wins here)."""
        return self._add_data_port("inport", name, inport)

    def addOutPort(self, name, outport):
        """As addInPort, with the ``port.outport.*`` keys."""
        return self._add_data_port("outport", name, outport)

    def _add_data_port(self, kind, name, port):
        if not self.addPort(port):
            return False
        init = getattr(port, "init", None)
        if init is not None:
            prop = Properties()
            for key in ("port.%s.dataport" % kind, "port.%s.%s" % (kind, name)):
                node = self._properties.findNode(key)
                if node is not None:
                    prop.mergeProperties(node)
            form = self._properties.getProperty("port.data_type_form")
            if form:
                prop.setProperty("data_type_form", form)
            init(prop)
        return True

    def bindParameter(self, param_name, var, def_val, trans=None):
        """Bind var (a one-element list [value]) to configuration parameter param_name;
        def_val is the default string; trans(current, text) -> (ok, value) overrides the
        conversion by type. True when bound (the active set's value, if any, is applied)."""
        return self._configsets.bindParameter(param_name, var, def_val, trans)

    def getConfigService(self):
        return self._configsets

    def updateParameters(self, config_set):
        self._configsets.update(config_set)

    def getExecutionContext(self, ec_id):
        return self.get_context(ec_id)

    def getExecutionRate(self, ec_id):
        ec = self.get_context(ec_id)
        return 0.0 if ec is None else ec.get_rate()

    def setExecutionRate(self, ec_id, rate):
        ec = self.get_context(ec_id)
        return RTC.RTC_ERROR if ec is None else ec.set_rate(rate)

    def getExecutionContextStats(self, ec_id=0):
        """rtmlite-only: timing counters of owned EC ec_id (see PeriodicExecutionContext.stats)."""
        return self._owned[ec_id].stats()

    def isOwnExecutionContext(self, ec_id):
        return 0 <= ec_id < len(self._owned)

    def activate(self, ec_id):
        return self._in_context(ec_id, "activate_component")

    def deactivate(self, ec_id):
        return self._in_context(ec_id, "deactivate_component")

    def reset(self, ec_id):
        return self._in_context(ec_id, "reset_component")

    def _in_context(self, ec_id, op):
        ec = self._owned[ec_id] if self.isOwnExecutionContext(ec_id) else self.get_context(ec_id)
        if ec is None:
            return RTC.BAD_PARAMETER
        return getattr(ec, op)(self.getObjRef())

"""Configuration sets and bound parameters (OpenRTM's ConfigAdmin) and the
``SDOPackage::Configuration`` servant that rtconf, rtcryo, rtresurrect and
RTSystemEditor talk to (docs/openrtm-wire.md §7).

Sets live in the component's property tree under ``conf.<set>.<param>``; every value is
a string. A bound parameter is OpenRTM-Python's one-element list ``[value]`` whose
current Python type decides the string conversion (§7.3).

Deliberate differences from OpenRTM (everything else follows ``ConfigAdmin.py`` /
``SdoConfiguration.py`` of OpenRTM-aist-Python 2.1.0):

* A value that does not convert (or that the component's validator refuses) leaves the
  bound variable at its **old** value and logs an error naming the parameter, the value
  and the reason. OpenRTM silently resets the variable from the default string.
* ``set_configuration_set_values`` / ``add_configuration_set`` check every *changed*
  value of a bound parameter (in non-hidden sets) before storing anything; a refused
  value raises ``SDOPackage.InvalidParameter`` with the reasons, nothing is stored, so
  ``rtconf ... set p bad`` prints the reason and exits 1. OpenRTM stores the string and
  reports nothing. Unbound keys and hidden sets (``__widget__`` …) are stored unchecked.
* ``bool`` variables convert like OpenRTM C++ (``true/1/yes/on``, ``false/0/no/off``, any
  case); OpenRTM-Python would run ``int()`` on them.
* A list is updated in place (``var[0][:] = items``) only after every item converted,
  so a partly bad list never leaves half-converted items behind.

Kept from OpenRTM although surprising: any set edit marks the configuration "not active"
until ``activate_configuration_set`` (``get_active_configuration_set`` raises NotAvailable
meanwhile, so ``rtconf -s other X set p v`` leaves no active set shown); an empty value
never converts; a bound parameter missing from the active set keeps its value.
"""
import copy
import logging
import threading

from omniORB import CORBA, any as corba_any
from rtctree.rtc import SDOPackage, SDOPackage__POA

from rtmlite import orb
from rtmlite.properties import Properties

_log = logging.getLogger(__name__)

_TRUE = frozenset(("true", "1", "yes", "on"))
_FALSE = frozenset(("false", "0", "no", "off"))
_SCALARS = (("an integer", int), ("a number", float), ("a string", str))


def string_to(current, text):
    """``text`` converted to the type of ``current`` (bool, int, float, str, list of those).

    Raises ValueError whose message says why the text does not fit; never touches current.
    """
    if not text:
        raise ValueError("empty value")
    if isinstance(current, bool):
        word = text.strip().lower()
        if word in _TRUE:
            return True
        if word in _FALSE:
            return False
        raise ValueError("not a boolean (true/false, yes/no, on/off, 1/0)")
    for what, kind in _SCALARS:
        if isinstance(current, kind):
            try:
                return kind(text)
            except ValueError:
                raise ValueError("not %s" % what) from None
    if isinstance(current, list):
        if not current or isinstance(current[0], list):
            raise ValueError("the bound list needs a scalar first element to give the item type")
        items = []
        for i, item in enumerate(text.split(",")):
            try:
                items.append(string_to(current[0], item.strip()))
            except ValueError as err:
                raise ValueError("item %d (%r): %s" % (i + 1, item.strip(), err)) from None
        return items
    raise ValueError("no string conversion for a %s (bind it with trans=)" % type(current).__name__)


class Config:
    """One bound parameter: variable holder, conversion, last string seen."""

    __slots__ = ("name", "var", "trans", "string_value")

    def __init__(self, name, var, trans=None):
        self.name = name
        self.var = var
        self.trans = trans
        self.string_value = ""

    def convert(self, text, validator=None):
        """The value text stands for; ValueError with the reason when it is refused."""
        if self.trans is None:
            value = string_to(self.var[0], text)
        else:
            try:
                ok, value = self.trans(copy.deepcopy(self.var[0]), text)
            except Exception as err:
                raise ValueError("its conversion function raised %r" % err) from None
            if not ok:
                raise ValueError("its conversion function refused it")
        if validator is not None:
            try:
                reason = validator(self.name, text)
            except Exception as err:
                _log.exception("validator for configuration parameter %r raised", self.name)
                raise ValueError("the component's validator raised %r" % err) from None
            if reason:
                raise ValueError(str(reason))
        return value

    def update(self, text, validator=None):
        """Apply text unless it is the last string seen; True only if a new value was applied
        (a refused value is logged and the old value kept)."""
        if text == self.string_value:
            return False
        self.string_value = text
        try:
            value = self.convert(text, validator)
        except ValueError as err:
            _log.error("configuration parameter %r: value %r refused (%s); keeping %r",
                       self.name, text, err, self.var[0])
            return False
        self.assign(value)
        return True

    def assign(self, value):
        """Store value; a list variable is changed in place so aliases of it see the new items."""
        if isinstance(value, list) and isinstance(self.var[0], list):
            self.var[0][:] = value
        else:
            self.var[0] = value


class ConfigurationRefused(ValueError):
    """Values of a set were refused; ``reasons`` lists one message per refused value."""

    def __init__(self, set_id, reasons):
        super().__init__("; ".join(reasons))
        self.set_id = set_id
        self.reasons = reasons


class ConfigAdmin:
    """The configuration sets of one component and its bound parameters (OpenRTM API names).

    Thread use: the Configuration servant changes sets from ORB threads, ``update()`` runs
    on the EC thread; both hold ``lock``. ``update()`` with nothing pending only reads two
    flags, so the per-tick call costs no lock.
    """

    def __init__(self, configsets, validator=None):
        self._configsets = configsets
        self._validator = validator
        self._active_id = "default"
        self._active = True
        self._changed = False
        self._params = {}
        self._new_sets = []
        self._changed_params = []
        self.lock = threading.RLock()
        configsets.getNode(self._active_id)

    def bindParameter(self, param_name, var, def_val, trans=None):
        """Bind var ([value]) to param_name; False if unnamed, duplicate or def_val does not convert."""
        if not param_name or not def_val:
            _log.error("bindParameter(%r, ..., %r): name and default value are required", param_name, def_val)
            return False
        with self.lock:
            if param_name in self._params:
                _log.error("bindParameter: configuration parameter %r is already bound", param_name)
                return False
            conf = Config(param_name, var, trans)
            try:
                value = conf.convert(def_val)
            except ValueError as err:
                _log.error("bindParameter: default %r of configuration parameter %r refused (%s)",
                           def_val, param_name, err)
                return False
            conf.assign(value)
            self._params[param_name] = conf
            self.update(self._active_id, param_name)
        return True

    def unbindParameter(self, param_name):
        with self.lock:
            if self._params.pop(param_name, None) is None:
                return False
            for node in self._configsets.getLeaf():
                node.removeNode(param_name)
        return True

    def update(self, config_set=None, config_param=None):
        """OpenRTM's three forms: update() applies the active set if it changed and is active;
        update(set) applies that set; update(set, param) applies one parameter of it."""
        if config_set is None:
            if not (self._changed and self._active):
                return
            with self.lock:
                if self._changed and self._active:
                    self._changed = False
                    self.update(self._active_id)
            return
        with self.lock:
            node = self._configsets.findNode(config_set)
            if node is None:
                return
            self._changed_params = []
            names = (config_param,) if config_param is not None else tuple(self._params)
            for name in names:
                conf = self._params.get(name)
                if conf is not None and node.hasKey(name) and \
                        conf.update(node.getProperty(name), self._validator):
                    self._changed_params.append(name)

    def isExist(self, param_name):
        return param_name in self._params

    def isChanged(self):
        return self._changed

    def isActive(self):
        return self._active

    def changedParameters(self):
        """Names applied by the last update (those whose string changed and converted)."""
        return list(self._changed_params)

    def getActiveId(self):
        return self._active_id

    def haveConfig(self, config_id):
        return bool(config_id) and self._configsets.findNode(config_id) is not None

    def getConfigurationSets(self):
        """The set nodes, in creation order (``default`` first)."""
        return list(self._configsets.getLeaf())

    def getConfigurationSet(self, config_id):
        """The set node; an empty Properties for an unknown id (as OpenRTM)."""
        node = self._configsets.findNode(config_id) if config_id else None
        return node if node is not None else Properties()

    def getActiveConfigurationSet(self):
        return self._configsets.getNode(self._active_id)

    def setConfigurationSetValues(self, config_set):
        """Merge config_set (a Properties named like the set) into the existing set of that
        name; pending until activated. False for an unknown set or a refused value."""
        try:
            return self.storeSet(config_set.getName(), config_set.items(), add=False)
        except ConfigurationRefused:
            return False

    def addConfigurationSet(self, config_set):
        """Add a new set; False if it exists, has no name or holds a refused value."""
        try:
            return self.storeSet(config_set.getName(), config_set.items(), add=True)
        except ConfigurationRefused:
            return False

    def storeSet(self, set_id, values, add):
        """Merge (name, string) pairs into an existing set (add=False) or a new one (add=True);
        False when the set is unknown / already exists. Raises ConfigurationRefused, storing
        nothing, when a changed value of a bound parameter does not convert or validate
        (hidden sets, ids starting with ``_``, are not checked)."""
        with self.lock:
            if not set_id or self.haveConfig(set_id) == add:
                return False
            if not set_id.startswith("_"):
                self._check(set_id, values)
            node = self._configsets.getNode(set_id)
            for name, text in values:
                node.setProperty(name, text)
            if add:
                self._new_sets.append(set_id)
            self._changed = True
            self._active = False
        return True

    def _check(self, set_id, values):
        node = self._configsets.findNode(set_id)
        reasons = []
        for name, text in values:
            conf = self._params.get(name)
            if conf is None or (node is not None and node.hasKey(name) and node.getProperty(name) == text):
                continue
            try:
                conf.convert(text, self._validator)
            except ValueError as err:
                reasons.append("%s=%r refused: %s" % (name, text, err))
        if reasons:
            _log.error("configuration set %r not changed: %s", set_id, "; ".join(reasons))
            raise ConfigurationRefused(set_id, reasons)

    def removeConfigurationSet(self, config_id):
        """Remove a set added with addConfigurationSet; never ``default`` or the active set."""
        with self.lock:
            if config_id == "default" or config_id == self._active_id or config_id not in self._new_sets:
                return False
            self._configsets.removeNode(config_id)
            self._new_sets.remove(config_id)
            self._changed = True
            self._active = False
        return True

    def activateConfigurationSet(self, config_id):
        """Make config_id active (applied at the next update point); False for hidden/unknown ids."""
        with self.lock:
            if not config_id or config_id.startswith("_") or not self.haveConfig(config_id):
                return False
            self._active_id = config_id
            self._active = True
            self._changed = True
        return True


def _to_pairs(configuration_set):
    """(name, string) pairs of its NVList (non-string Anys via str(), as OpenRTM-Python)."""
    pairs = []
    for nv in configuration_set.configuration_data:
        value = corba_any.from_any(nv.value, keep_structs=True)
        pairs.append((str(nv.name), value if isinstance(value, str) else str(value)))
    return pairs


def _to_configuration_set(node):
    data = [SDOPackage.NameValue(key, CORBA.Any(CORBA.TC_string, value)) for key, value in node.items()]
    return SDOPackage.ConfigurationSet(node.getName(), "", data)


class Configuration(SDOPackage__POA.Configuration):
    """The SDO Configuration object of one component (a CORBA object of its own, §7)."""

    def __init__(self, admin):
        self._admin = admin
        self._objref = None
        self._device_profile = SDOPackage.DeviceProfile("", "", "", "", [])
        self.organizations = []

    def getObjRef(self):
        if self._objref is None:
            self._objref = orb.activate(self)
        return self._objref

    # --- SDO bookkeeping -----------------------------------------------------------------
    def set_device_profile(self, dProfile):
        self._device_profile = dProfile
        return True

    def add_service_profile(self, sProfile):
        """No SDO service consumers (ComponentObserver …) in rtmlite: false, as OpenRTM does for
        an interface type it has no factory for."""
        _log.info("add_service_profile(%r): SDO service consumers are not supported", sProfile.id)
        return False

    def remove_service_profile(self, id_):
        return False

    def add_organization(self, organization_object):
        self.organizations.append(organization_object)
        return True

    def remove_organization(self, organization_id):
        keep = []
        for org in self.organizations:
            try:
                if org.get_organization_id() == organization_id:
                    continue
            except CORBA.Exception:
                pass
            keep.append(org)
        self.organizations = keep
        return True

    def get_configuration_parameters(self):
        return []

    def get_configuration_parameter_values(self):
        return []

    def get_configuration_parameter_value(self, name):
        if not name:
            raise SDOPackage.InvalidParameter("Name is empty.")
        return CORBA.Any(CORBA.TC_null, None)

    def set_configuration_parameter(self, name, value):
        """Accepted and ignored, as OpenRTM-Python does (tools use the sets)."""
        return True

    # --- configuration sets ------------------------------------------------------------
    def get_configuration_sets(self):
        with self._admin.lock:
            return [_to_configuration_set(node) for node in self._admin.getConfigurationSets()]

    def get_configuration_set(self, config_id):
        if not config_id:
            raise SDOPackage.InvalidParameter("ID is empty")
        with self._admin.lock:
            if not self._admin.haveConfig(config_id):
                raise SDOPackage.InternalError("No such ConfigurationSet")
            return _to_configuration_set(self._admin.getConfigurationSet(config_id))

    def get_active_configuration_set(self):
        with self._admin.lock:
            if not self._admin.isActive():
                raise SDOPackage.NotAvailable("NotAvailable: Configuration.get_active_configuration_set()")
            return _to_configuration_set(self._admin.getActiveConfigurationSet())

    def set_configuration_set_values(self, configuration_set):
        if not configuration_set.id:
            raise SDOPackage.InvalidParameter("ID is empty.")
        return self._store(configuration_set, add=False)

    def add_configuration_set(self, configuration_set):
        if not configuration_set.id:
            raise SDOPackage.InvalidParameter("ID is empty.")
        return self._store(configuration_set, add=True)

    def _store(self, configuration_set, add):
        try:
            return self._admin.storeSet(configuration_set.id, _to_pairs(configuration_set), add)
        except ConfigurationRefused as err:
            raise SDOPackage.InvalidParameter(str(err)) from None

    def remove_configuration_set(self, config_id):
        if not config_id:
            raise SDOPackage.InvalidParameter("ID is empty.")
        return self._admin.removeConfigurationSet(config_id)

    def activate_configuration_set(self, config_id):
        if not config_id:
            raise SDOPackage.InvalidParameter("ID is empty.")
        if not self._admin.activateConfigurationSet(config_id):
            why = "hidden set" if config_id.startswith("_") else "no such set"
            raise SDOPackage.InternalError("cannot activate configuration set %r: %s" % (config_id, why))
        return True

"""Service ports: provided and required CORBA interfaces (docs/openrtm-wire.md §6).

A provider's object reference is created once, at registration, in a POA of ours with
user-assigned ids, so its IOR never changes; the servant is activated under that id
only while the owning component is ACTIVE (OpenRTM behaviour: calls in between fail
with OBJECT_NOT_EXIST). Providers publish their IOR under both descriptor forms;
consumers look for the explicit ``…required…`` mapping first, then the old form.
"""
import logging
import uuid

from omniORB import CORBA, PortableServer
from rtctree.rtc import RTC

from rtmlite import nvutil, orb
from rtmlite.portbase import PortBase

_log = logging.getLogger(__name__)

PROVIDER_POA_NAME = "rtmlite.providers"
STRICTNESS_KEY = "port.connection.strictness"
_UNSET = ("nil", "null")


def _provider_poa():
    """Child of the root POA with USER_ID policy, created on first use (found afterwards)."""
    root = orb.poa()
    try:
        return root.find_POA(PROVIDER_POA_NAME, False)
    except PortableServer.POA.AdapterNonExistent:
        pass
    try:
        return root.create_POA(PROVIDER_POA_NAME, root._get_the_POAManager(),
                               [root.create_id_assignment_policy(PortableServer.USER_ID)])
    except PortableServer.POA.AdapterAlreadyExists:  # another thread was first
        return root.find_POA(PROVIDER_POA_NAME, False)


class CorbaConsumer:
    """Holds the provider reference a connection delivered; ``_ptr()`` is None until then."""

    def __init__(self, interfaceType=None):
        self._interface = interfaceType
        self._objref = None
        self._var = None

    def setObject(self, obj):
        """Take obj (narrowed to interfaceType when given); False for nil or a wrong type."""
        if obj is None:
            self.releaseObject()
            return False
        var = obj
        if self._interface is not None:
            try:
                var = obj._narrow(self._interface)
            except CORBA.SystemException:
                # The provider may not be active yet (its RTC is INACTIVE): trust the IOR.
                var = obj._unchecked_narrow(self._interface)
            if var is None:
                self.releaseObject()
                return False
        self._objref = obj
        self._var = var
        return True

    def getObject(self):
        return self._objref

    def _ptr(self):
        return self._var

    def releaseObject(self):
        self._var = None
        self._objref = None


class _Provider:
    """One provided interface: fixed object id and IOR, servant active only on demand."""

    def __init__(self, type_name, instance_name, servant):
        self.descriptor = "%s.%s" % (type_name, instance_name)
        self._servant = servant
        self._oid = uuid.uuid4().hex.encode()
        self.ref = _provider_poa().create_reference_with_id(self._oid, servant._NP_RepositoryId)
        self.ior = orb.orb().object_to_string(self.ref)

    def activate(self):
        try:
            _provider_poa().activate_object_with_id(self._oid, self._servant)
        except PortableServer.POA.ObjectAlreadyActive:
            pass

    def deactivate(self):
        try:
            _provider_poa().deactivate_object(self._oid)
        except PortableServer.POA.ObjectNotActive:
            pass


class _Required:
    """One required interface and the IOR its consumer currently holds."""

    def __init__(self, type_name, instance_name, consumer):
        self.descriptor = "%s.%s" % (type_name, instance_name)
        self.consumer = consumer
        self.ior = ""


class CorbaPort(PortBase):
    """A service port: ``registerProvider`` / ``registerConsumer``, then connect as any port."""

    def __init__(self, name):
        PortBase.__init__(self, name)
        self.addProperty("port.port_type", "CorbaPort")
        self._providers = []
        self._required = []

    def _has_interface(self, instance_name, type_name, polarity):
        return any(i.instance_name == instance_name and i.type_name == type_name
                   and i.polarity == polarity for i in self._interfaces)

    def registerProvider(self, instance_name, type_name, provider):
        """Offer provider (an omniORBpy servant) as ``type_name`` / ``instance_name``."""
        if self._has_interface(instance_name, type_name, RTC.PROVIDED):
            _log.error("port %s: provider %s.%s registered twice", self._profile_name,
                       type_name, instance_name)
            return False
        try:
            holder = _Provider(type_name, instance_name, provider)
        except Exception:
            _log.exception("port %s: cannot register provider %s.%s", self._profile_name,
                           type_name, instance_name)
            return False
        self._providers.append(holder)
        self._interfaces.append(RTC.PortInterfaceProfile(instance_name, type_name, RTC.PROVIDED))
        return True

    def registerConsumer(self, instance_name, type_name, consumer):
        """Require ``type_name`` / ``instance_name``; a connection hands consumer the provider."""
        if self._has_interface(instance_name, type_name, RTC.REQUIRED):
            _log.error("port %s: consumer %s.%s registered twice", self._profile_name,
                       type_name, instance_name)
            return False
        self._required.append(_Required(type_name, instance_name, consumer))
        self._interfaces.append(RTC.PortInterfaceProfile(instance_name, type_name, RTC.REQUIRED))
        return True

    def activateInterfaces(self):
        for provider in self._providers:
            provider.activate()

    def deactivateInterfaces(self):
        for provider in self._providers:
            provider.deactivate()

    def _release(self):
        self.deactivateInterfaces()

    # ---- connection hooks -------------------------------------------------------------------
    def _descriptor_prefix(self):
        return "%s.port.%s" % (self._instance_name, self._name)

    def _publish_interfaces(self, cp):
        prefix = self._descriptor_prefix()
        for provider in self._providers:
            nvutil.set_value(cp.properties, "%s.provided.%s" % (prefix, provider.descriptor),
                             provider.ior)
            nvutil.set_value(cp.properties, "port." + provider.descriptor, provider.ior)
        return RTC.RTC_OK

    def _find_ior(self, properties, required):
        """The provider IOR (or nil/null) for required: explicit mapping first, then the old form."""
        mapped = nvutil.find_value(properties, "%s.required.%s" % (self._descriptor_prefix(),
                                                                   required.descriptor))
        if isinstance(mapped, str) and mapped.strip():
            ior = nvutil.find_value(properties, mapped.strip())
            if isinstance(ior, str) and ior:
                return ior
        ior = nvutil.find_value(properties, "port." + required.descriptor)
        if isinstance(ior, str) and ior:
            return ior
        return None

    def _attach(self, required, ior):
        if not ior.startswith("IOR:"):
            return False
        try:
            obj = orb.orb().string_to_object(ior)
        except CORBA.Exception:
            return False
        if not required.consumer.setObject(obj):
            return False
        required.ior = ior
        return True

    def _subscribe_interfaces(self, cp):
        strictness = nvutil.find_value(cp.properties, STRICTNESS_KEY, "best_effort")
        strict = str(strictness).strip() == "strict"
        for required in self._required:
            ior = self._find_ior(cp.properties, required)
            if ior in _UNSET:
                continue
            if ior is not None and self._attach(required, ior):
                continue
            if strict:
                _log.error("port %s: no usable provider for %s in connector %s",
                           self._profile_name, required.descriptor, cp.connector_id)
                return RTC.RTC_ERROR
            if ior is not None:
                _log.warning("port %s: cannot use provider %r for %s", self._profile_name,
                             ior[:40], required.descriptor)
        return RTC.RTC_OK

    def _unsubscribe_interfaces(self, cp):
        for required in self._required:
            ior = self._find_ior(cp.properties, required)
            if ior is not None and ior == required.ior:
                required.consumer.releaseObject()
                required.ior = ""

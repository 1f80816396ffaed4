"""RTC::PortService with OpenRTM's connect/disconnect protocol (docs/openrtm-wire.md §1.4, §4.2, §4.7).

A connection is negotiated by passing the ConnectorProfile down the list of ports:
``connect`` (on any port) calls ``ports[0].notify_connect``; each port publishes its
interfaces into the profile, calls the next port, then subscribes to what the later
ports published, and stores the final profile. Subclasses fill in the three hooks
``_publish_interfaces`` / ``_subscribe_interfaces`` / ``_unsubscribe_interfaces``.

No lock is held across a CORBA call (two ports of one process connected in both
orders at once must not deadlock); ``_lock`` only guards the stored profiles.
"""
import functools
import logging
import threading
import uuid

import omniORB
from rtctree.rtc import RTC, RTC__POA

from rtmlite import nvutil, orb
from rtmlite.properties import yes_no

_log = logging.getLogger(__name__)

# Port-to-port calls (notify_connect/notify_disconnect/_non_existent) are made from
# ORB or helper threads; a bound keeps a stopped peer from pinning a thread forever.
PEER_CALL_TIMEOUT = 10.0  # seconds
DEAD_PEER_WAIT = 0.5      # seconds a profile call waits for the dead-peer check
DUP_CONNECTION_KEY = "dataport.allow_dup_connection"


def set_call_timeout(objref, seconds):
    """Bound every later call made through objref (remote peers only; colocated calls run inline)."""
    if objref is not None:
        omniORB.setClientCallTimeout(objref, max(1, int(seconds * 1000)))


def _corba_boundary(fallback):
    """Servant op wrapper: an exception is logged with its traceback and mapped to fallback(*args)."""
    def wrap(method):
        @functools.wraps(method)
        def op(self, *args):
            try:
                return method(self, *args)
            except Exception:
                _log.exception("port %s: %s failed", self.getName(), method.__name__)
                return fallback(*args)
        return op
    return wrap


class PortBase(RTC__POA.PortService):
    """What every port (data or service) shares: profile, owner, connector profiles."""

    def __init__(self, name):
        self._name = name
        self._profile_name = name
        self._instance_name = ""
        self._owner = None
        self._properties = []   # the PortProfile NVList
        self._interfaces = []   # PortInterfaceProfileList (service ports)
        self._config = {}       # port configuration from init(): defaults for connectors
        self._lock = threading.Lock()
        self._profiles = {}     # connector_id -> ConnectorProfile, in connection order
        self._ref = None
        self._probe = None      # the thread checking for dead peers, while one runs
        self.observers = None   # the owner's ObserverHub (observer.py), set by addPort

    # ---- Python API used by the component base -------------------------------
    def getName(self):
        """``<instance>.<port>`` once owned, the bare name before."""
        return self._profile_name

    def setOwner(self, owner, instance_name):
        """Owner objref (RTC.RTObject, may be nil) and the profile name ``<instance>.<port>``."""
        self._owner = owner
        self._instance_name = instance_name
        self._profile_name = "%s.%s" % (instance_name, self._name)

    def init(self, prop):
        """Port configuration (OpenRTM's ``port.inport.<name>.*`` etc.): defaults under connectors' own keys.

        prop is an rtmlite Properties or a {key: str} mapping with keys as in a connector
        profile minus ``dataport.`` (``buffer.length``, ``fan_in``, ...).
        """
        items = prop.items() if hasattr(prop, "items") else prop
        self._config.update({str(k): str(v) for k, v in items})

    def addProperty(self, key, value):
        """Set one PortProfile property (a string, or a CORBA.Any)."""
        nvutil.set_value(self._properties, key, value)

    def getPortRef(self):
        """This port's RTC.PortService reference; activates the servant on first use."""
        with self._lock:
            if self._ref is None:
                self._ref = orb.activate(self)
            return self._ref

    def getPortProfile(self):
        return RTC.PortProfile(self._profile_name, list(self._interfaces), self.getPortRef(),
                               self.getConnectorProfiles(), self._owner, list(self._properties))

    def getConnectorProfiles(self):
        with self._lock:
            return list(self._profiles.values())

    def activateInterfaces(self):
        """Called when the owner becomes ACTIVE; data ports have nothing to do."""

    def deactivateInterfaces(self):
        """Called when the owner leaves ACTIVE."""

    def finalize(self):
        """Drop every connection, then deactivate every servant this port activated."""
        self.disconnect_all()
        self._release()
        with self._lock:
            activated, self._ref = self._ref is not None, None
        if activated:
            orb.deactivate(self)

    # ---- hooks for subclasses ------------------------------------------------
    def _prepare_connect(self, cp):
        """connect() on this port, before the chain starts (data ports add the endian key)."""

    def _check_connect(self, cp):
        """§4.2 3a: refuse before publishing (fan-in/out limits); return a ReturnCode_t."""
        return RTC.RTC_OK

    def _publish_interfaces(self, cp):
        return RTC.RTC_OK

    def _subscribe_interfaces(self, cp):
        return RTC.RTC_OK

    def _unsubscribe_interfaces(self, cp):
        """Undo publish and subscribe for cp (also after a failed connect)."""

    def _release(self):
        """finalize(): deactivate servants other than the port itself."""

    # ---- helpers ---------------------------------------------------------------
    def _is_own(self, port):
        ref = self._ref
        if ref is None or port is None:
            return False
        try:
            return port._is_equivalent(ref)
        except Exception:
            return False

    def _own_index(self, ports):
        for index, port in enumerate(ports):
            if self._is_own(port):
                return index
        return -1

    def _tell_observers(self, what):
        """PORT_PROFILE ``CONNECT:<port>`` / ``DISCONNECT:<port>`` for the owner's observers."""
        hub = self.observers
        if hub is not None and hub.observers:
            hub.post(RTC.PORT_PROFILE, "%s:%s" % (what, self._profile_name))

    def _guarded(self, step, cp):
        """Run one hook; an exception becomes RTC_ERROR so the profile is still stored for cleanup."""
        try:
            code = step(cp)
        except Exception:
            _log.exception("port %s: %s for connector %s failed", self._profile_name,
                           step.__name__, cp.connector_id)
            return RTC.RTC_ERROR
        return RTC.RTC_OK if code is None else code

    def _already_connected(self, cp):
        """2.x refuses a second connection between the same ports unless allow_dup_connection."""
        allowed = nvutil.find_value(cp.properties, DUP_CONNECTION_KEY)
        if allowed is None:
            allowed = self._config.get("allow_dup_connection", "NO")
        if yes_no(allowed, False):
            return False
        others = [port for port in cp.ports if port is not None and not self._is_own(port)]
        for stored in self.getConnectorProfiles():
            for known in stored.ports:
                for port in others:
                    try:
                        if known is not None and known._is_equivalent(port):
                            return True
                    except Exception:
                        continue
        return False

    def _notify_disconnect_on(self, port, connector_id):
        if self._is_own(port):
            return self.notify_disconnect(connector_id)
        set_call_timeout(port, PEER_CALL_TIMEOUT)
        return port.notify_disconnect(connector_id)

    def _disconnect_via(self, ports, connector_id):
        """notify_disconnect on the first port of ports that answers (a dead one is skipped)."""
        for port in ports:
            try:
                return self._notify_disconnect_on(port, connector_id)
            except Exception as err:  # expected for a dead peer, whose loss is logged elsewhere
                _log.info("port %s: notify_disconnect(%s) on a peer failed: %s",
                          self._profile_name, connector_id, err)
        return RTC.RTC_ERROR

    def _drop_dead_connectors(self):
        """OpenRTM's updateConnectors, bounded: profile calls (rtcat, rtls -l, RTSystemEditor)
        must not hang on a peer that hangs.

        The check runs in a thread of its own, one at a time per port; the caller waits for
        it at most DEAD_PEER_WAIT s, enough for a peer that is gone (refused at once) to be
        dropped before the answer, while a hung one is probed and dropped in the background.
        """
        with self._lock:
            if self._probe is not None:
                return      # a check is still held by a hung peer: answer with what we have
            probe = self._probe = threading.Thread(target=self._probe_peers, daemon=True,
                                                   name="rtmlite-probe-%s" % self._profile_name)
        probe.start()
        probe.join(DEAD_PEER_WAIT)

    def _probe_peers(self):
        """Disconnect connectors with a port that no longer exists."""
        try:
            self._disconnect_dead_peers()
        except Exception:
            _log.exception("port %s: checking the peers failed", self._profile_name)
        finally:
            with self._lock:
                self._probe = None

    def _disconnect_dead_peers(self):
        for prof in self.getConnectorProfiles():
            for port in prof.ports:
                if self._is_own(port):
                    continue
                try:
                    set_call_timeout(port, PEER_CALL_TIMEOUT)
                    dead = port is None or port._non_existent()
                except Exception:
                    dead = True
                if dead:
                    _log.info("port %s: peer of connector %s is gone; disconnecting",
                              self._profile_name, prof.connector_id)
                    self.disconnect(prof.connector_id)
                    break

    # ---- CORBA operations (RTC::PortService) -----------------------------------------
    @_corba_boundary(lambda: RTC.PortProfile("", [], None, [], None, []))
    def get_port_profile(self):
        self._drop_dead_connectors()
        return self.getPortProfile()

    @_corba_boundary(lambda: [])
    def get_connector_profiles(self):
        self._drop_dead_connectors()
        return self.getConnectorProfiles()

    @_corba_boundary(lambda connector_id: nvutil.empty_connector_profile())
    def get_connector_profile(self, connector_id):
        self._drop_dead_connectors()
        with self._lock:
            prof = self._profiles.get(connector_id)
        return prof if prof is not None else nvutil.empty_connector_profile()

    @_corba_boundary(lambda cp: (RTC.BAD_PARAMETER, cp))
    def connect(self, cp):
        if not cp.connector_id:
            cp.connector_id = str(uuid.uuid4())
        else:
            with self._lock:
                if cp.connector_id in self._profiles:
                    _log.error("port %s: connector id %s already exists", self._profile_name,
                               cp.connector_id)
                    return RTC.PRECONDITION_NOT_MET, cp
        if not cp.ports:
            return RTC.BAD_PARAMETER, cp
        self._prepare_connect(cp)
        first = cp.ports[0]
        try:
            if self._is_own(first):
                code, cp = self.notify_connect(cp)
            else:
                set_call_timeout(first, PEER_CALL_TIMEOUT)
                code, cp = first.notify_connect(cp)
        except Exception as err:
            _log.error("port %s: notify_connect on the first port failed: %s", self._profile_name, err)
            code = RTC.BAD_PARAMETER
        if code != RTC.RTC_OK:
            _log.error("port %s: connection %s failed (%s); cleaning up", self._profile_name,
                       cp.connector_id, code)
            self._disconnect_via(cp.ports, cp.connector_id)
        return code, cp

    @_corba_boundary(lambda cp: (RTC.RTC_ERROR, cp))
    def notify_connect(self, cp):
        with self._lock:
            known = cp.connector_id in self._profiles
        if known:
            return RTC.PRECONDITION_NOT_MET, cp
        if self._own_index(cp.ports) < 0:
            _log.error("port %s: not in the port list of connector %s", self._profile_name,
                       cp.connector_id)
            return RTC.BAD_PARAMETER, cp
        code = self._check_connect(cp)
        if code != RTC.RTC_OK:
            return code, cp
        if self._already_connected(cp):
            _log.error("port %s: already connected to a port of connector %s "
                       "(set %s: YES to allow)", self._profile_name, cp.connector_id,
                       DUP_CONNECTION_KEY)
            return RTC.PRECONDITION_NOT_MET, cp
        codes = [self._guarded(self._publish_interfaces, cp)]
        code, cp = self._connect_next(cp)
        codes.append(code)
        codes.append(self._guarded(self._subscribe_interfaces, cp))
        for port in cp.ports:
            if not self._is_own(port):
                set_call_timeout(port, PEER_CALL_TIMEOUT)
        with self._lock:
            self._profiles[cp.connector_id] = cp
        for code in codes:
            if code != RTC.RTC_OK:
                return code, cp
        self._tell_observers("CONNECT")
        return RTC.RTC_OK, cp

    def _connect_next(self, cp):
        index = self._own_index(cp.ports)
        if index < 0:   # a peer returned a profile without us
            return RTC.BAD_PARAMETER, cp
        if index + 1 >= len(cp.ports):
            return RTC.RTC_OK, cp
        port = cp.ports[index + 1]
        try:
            set_call_timeout(port, PEER_CALL_TIMEOUT)
            return port.notify_connect(cp)
        except Exception as err:
            _log.error("port %s: notify_connect on the next port failed: %s", self._profile_name, err)
            return RTC.RTC_ERROR, cp

    @_corba_boundary(lambda connector_id: RTC.RTC_ERROR)
    def disconnect(self, connector_id):
        with self._lock:
            prof = self._profiles.get(connector_id)
        if prof is None:
            return RTC.BAD_PARAMETER
        code = self._disconnect_via(prof.ports, connector_id)
        with self._lock:
            still_here = connector_id in self._profiles
        if still_here:  # every port failed, or the list does not hold us: clean up our side
            self.notify_disconnect(connector_id)
        return code

    @_corba_boundary(lambda: RTC.RTC_ERROR)
    def disconnect_all(self):
        result = RTC.RTC_OK
        for prof in self.getConnectorProfiles():
            code = self.disconnect(prof.connector_id)
            if code != RTC.RTC_OK:
                result = code
        return result

    @_corba_boundary(lambda connector_id: RTC.RTC_ERROR)
    def notify_disconnect(self, connector_id):
        with self._lock:
            prof = self._profiles.get(connector_id)
        if prof is None:
            return RTC.BAD_PARAMETER
        code = self._disconnect_next(prof)
        self._guarded(self._unsubscribe_interfaces, prof)
        with self._lock:
            self._profiles.pop(connector_id, None)
        self._tell_observers("DISCONNECT")
        return code

    def _disconnect_next(self, prof):
        index = self._own_index(prof.ports)
        if index < 0:
            return RTC.BAD_PARAMETER
        later = prof.ports[index + 1:]
        if not later:
            return RTC.RTC_OK
        return self._disconnect_via(later, prof.connector_id)

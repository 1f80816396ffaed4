"""RTC::PortService with OpenRTM's connect/disconnect protocol (docs/openrtm-wire.md §1.4, §4.2, §4.7).

A connection is negotiated by passing the ConnectorProfile down the list of ports:
``connect`` (on any port) calls ``ports[0].notify_connect``; each port publishes its
interfaces into the profile, calls the next port, then subscribes to what the later
ports published, and stores the final profile. Subclasses fill in the three hooks
``_publish_interfaces`` / ``_subscribe_interfaces`` / ``_unsubscribe_interfaces``.

No lock is held across a CORBA call (two ports of one process connected in both
orders at once must not deadlock); ``_lock`` only guards the stored profiles.

Where this differs from OpenRTM (docs/openrtm-wire.md §1.4, §4.2; rtmlite/README.md):

- Profile calls never wait for a peer. The dead-peer check OpenRTM makes inside every
  profile call runs in a helper thread, with a short timeout (PROBE_TIMEOUT); the call
  answers with the connectors known at that moment. A peer that is gone (refused,
  OBJECT_NOT_EXIST) is disconnected by the check; one that does not answer (hung, or
  behind a cut link) is kept until it has failed to answer for PEER_CALL_TIMEOUT.
- A dead half is replaced, not kept: when a connection meets one of this port's
  connectors to the same peer port (OpenRTM 2.x refuses it unless
  ``dataport.allow_dup_connection``), or a connector of the same id, the peer port is
  asked (STALE_CHECK_TIMEOUT) whether it still lists that connector. If it does not,
  this port's half is stale (a notify_disconnect that never arrived): it is dropped,
  logged, and the new connection goes ahead. If the peer cannot be asked in time, the
  connection is refused with a log line naming the stale connector and the rtdis
  command that clears it.
- Shutdown is bounded (begin_shutdown, release_ports): every connector's peers are
  notified at once, each call bounded by SHUTDOWN_CALL_TIMEOUT.

Helper threads that call peers are started with start_helper, so that the manager can
wait for them before the ORB and the interpreter go (wait_helpers): a Python thread
still inside an omniORB call when the interpreter finalises is ended by CPython with
pthread_exit, whose unwinding through omniORB's C++ frames aborts the process
("terminate called without an active exception").
"""
import functools
import logging
import threading
import time
import uuid

import omniORB
from omniORB import CORBA
from rtctree.rtc import RTC, RTC__POA

from rtmlite import nvutil, orb
from rtmlite.properties import yes_no

_log = logging.getLogger(__name__)

# Port-to-port calls (notify_connect/notify_disconnect) are made from ORB or helper
# threads; a bound keeps a stopped peer from pinning a thread forever. The manager sets
# it from the ORB's own call timeout (corba.args -ORBclientCallTimeOutPeriod, OpenRTM's
# default 10 s): set_peer_call_timeout.
PEER_CALL_TIMEOUT = 10.0      # seconds
PROBE_TIMEOUT = 1.0           # seconds: one dead-peer check (_non_existent) in the background
PROBE_INTERVAL = 0.25         # seconds: at most one check per port in this time
STALE_CHECK_TIMEOUT = 1.0     # seconds: asking a peer whether it still lists a connector
SHUTDOWN_CALL_TIMEOUT = 0.5   # seconds: each notification to a peer while shutting down
DUP_CONNECTION_KEY = "dataport.allow_dup_connection"

_shutting_down = False
_helpers = set()              # live helper threads that may be inside a peer call
_helpers_lock = threading.Lock()


def set_call_timeout(objref, seconds):
    """Bound every later call made through objref (remote peers only; colocated calls run inline)."""
    if objref is not None:
        omniORB.setClientCallTimeout(objref, max(1, int(seconds * 1000)))


def set_peer_call_timeout(seconds):
    """The bound of port-to-port notifications (the manager passes the ORB's call timeout)."""
    global PEER_CALL_TIMEOUT
    PEER_CALL_TIMEOUT = float(seconds)


def peer_call_timeout():
    """PEER_CALL_TIMEOUT, or SHUTDOWN_CALL_TIMEOUT once begin_shutdown() was called."""
    return SHUTDOWN_CALL_TIMEOUT if _shutting_down else PEER_CALL_TIMEOUT


def begin_shutdown():
    """The process is shutting down: from now on every notification to a peer is bounded
    by SHUTDOWN_CALL_TIMEOUT, and no new dead-peer check starts."""
    global _shutting_down
    _shutting_down = True


def end_shutdown():
    """Back to normal bounds (a manager created again in the same process, as the tests do)."""
    global _shutting_down
    _shutting_down = False


def private_ref(objref):
    """A reference of its own to the same object, so that a call timeout set on it does not
    change the one other threads use on objref; objref itself when that fails."""
    try:
        the_orb = orb.orb()
        return the_orb.string_to_object(the_orb.object_to_string(objref))
    except Exception:
        return objref


def start_helper(target, args=(), name="rtmlite-helper"):
    """Run target(*args) in a daemon thread that wait_helpers() knows; the thread, or None
    when no thread can be started (the interpreter is exiting)."""
    def run():
        try:
            target(*args)
        except Exception:
            _log.exception("%s failed", name)
        finally:
            with _helpers_lock:
                _helpers.discard(thread)
    thread = threading.Thread(target=run, daemon=True, name=name)
    with _helpers_lock:
        _helpers.add(thread)
    try:
        thread.start()
    except RuntimeError:
        with _helpers_lock:
            _helpers.discard(thread)
        return None
    return thread


def wait_helpers(timeout):
    """Wait up to timeout s for every helper thread to end; the names of those still running."""
    deadline = time.monotonic() + timeout
    while True:
        with _helpers_lock:
            running = [t for t in _helpers if t.is_alive()]
        if not running or time.monotonic() >= deadline:
            return sorted(t.name for t in running)
        running[0].join(max(0.0, min(0.05, deadline - time.monotonic())))


def _hung(err):
    """True for a call that timed out (the peer may be alive but stopped, or behind a cut
    link), False for an answer that the object or its process is gone."""
    return isinstance(err, CORBA.TIMEOUT) or (
        isinstance(err, CORBA.TRANSIENT) and err.minor == omniORB.TRANSIENT_CallTimedout)


def release_ports(ports, timeout=None):
    """Drop every connector of ports at once: each connector's peers are notified in a
    thread of its own, each call bounded (peer_call_timeout()); waits at most timeout s
    (default: that bound plus 0.5 s), then drops what is left of this process's halves
    without the peers. Used by a component's exit, so that shutdown with hung peers takes
    one call timeout, not one per connector."""
    bound = peer_call_timeout() + 0.5 if timeout is None else timeout
    threads = []
    for port in ports:
        for prof in port.getConnectorProfiles():
            thread = start_helper(port.disconnect, (prof.connector_id,),
                                  "rtmlite-release-%s" % prof.connector_id[:8])
            if thread is not None:
                threads.append(thread)
    deadline = time.monotonic() + bound
    for thread in threads:
        thread.join(max(0.0, deadline - time.monotonic()))
    for port in ports:
        for prof in port.getConnectorProfiles():
            _log.info("port %s: the peers of connector %s did not answer in time; dropping "
                      "this side", port.getName(), prof.connector_id)
            port.drop_local(prof.connector_id)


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
        self._probing = False   # a dead-peer check is running
        self._probed_at = -PROBE_INTERVAL   # time.monotonic() at the last check's start
        self._silent_since = {}  # connector id -> when its peer first did not answer a check
        self._probe_refs = {}   # connector id -> private references of its peer ports
        self.rtshell_paths = None   # callable: the owner's rtshell paths (for messages)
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
        release_ports([self])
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

    def _same_peer_connectors(self, cp):
        """[(stored profile, its ports that are also in cp)] for this port's connectors to a
        port of cp (OpenRTM 2.x's already_connected), unless allow_dup_connection."""
        allowed = nvutil.find_value(cp.properties, DUP_CONNECTION_KEY)
        if allowed is None:
            allowed = self._config.get("allow_dup_connection", "NO")
        if yes_no(allowed, False):
            return []
        others = [port for port in cp.ports if port is not None and not self._is_own(port)]
        found = []
        for stored in self.getConnectorProfiles():
            shared = []
            for known in stored.ports:
                if known is None or self._is_own(known):
                    continue
                for port in others:
                    try:
                        if known._is_equivalent(port):
                            shared.append(known)
                            break
                    except Exception:
                        continue
            if shared:
                found.append((stored, shared))
        return found

    def _listed_by(self, peer, connector_id):
        """Whether peer still lists connector_id: True, False, or the exception that kept
        it from answering within STALE_CHECK_TIMEOUT."""
        ref = private_ref(peer)
        set_call_timeout(ref, STALE_CHECK_TIMEOUT)
        try:
            return ref.get_connector_profile(connector_id).connector_id == connector_id
        except Exception as err:
            return err

    def _replace_stale(self, stored, peers, cp, why):
        """An existing connector (``why``: same peer port, or same id) met by the connection
        cp: drop it when no peer lists it any more; RTC_OK to go ahead, else the refusal."""
        for peer in peers:
            listed = self._listed_by(peer, stored.connector_id)
            if listed is True:
                if why == "id":
                    return RTC.PRECONDITION_NOT_MET
                _log.error("port %s: already connected to a port of connector %s by "
                           "connector %s (set %s: YES to allow)", self._profile_name,
                           cp.connector_id, stored.connector_id, DUP_CONNECTION_KEY)
                return RTC.PRECONDITION_NOT_MET
            if listed is not False:
                _log.error("port %s: refusing connector %s: connector %s (%s) to the same "
                           "port may be a stale half, but that port did not say within "
                           "%.1f s whether it still lists it (%s). If its peer is gone or was "
                           "restarted, clear it: %s -- then connect again",
                           self._profile_name, cp.connector_id, stored.connector_id,
                           stored.name, STALE_CHECK_TIMEOUT, _describe(listed),
                           self._clear_command(stored.connector_id))
                return RTC.PRECONDITION_NOT_MET
        _log.warning("port %s: connector %s (%s) is no longer listed by its peer (a "
                     "disconnect notification was lost): dropping this stale half, "
                     "accepting connector %s", self._profile_name, stored.connector_id,
                     stored.name, cp.connector_id)
        self.drop_local(stored.connector_id)
        return RTC.RTC_OK

    def _id_free(self, cp):
        """Whether cp's id is free here: unknown, or (rtresurrect reuses the saved ids) held
        by a stale half of ours that its peers no longer list, which is then dropped."""
        with self._lock:
            known = self._profiles.get(cp.connector_id)
        if known is None:
            return True
        peers = [p for p in known.ports if p is not None and not self._is_own(p)]
        if peers and self._replace_stale(known, peers, cp, "id") == RTC.RTC_OK:
            return True
        _log.error("port %s: connector id %s already exists", self._profile_name,
                   cp.connector_id)
        return False

    def _clear_command(self, connector_id):
        """The rtshell line that disconnects connector_id from this port."""
        paths = self.rtshell_paths() if self.rtshell_paths is not None else []
        port = self._name
        path = paths[0] if paths else "<this component's path>"
        return "rtdis -i %s %s:%s" % (connector_id, path, port)

    def drop_local(self, connector_id):
        """Remove this port's half of a connector without calling any peer."""
        with self._lock:
            prof = self._profiles.pop(connector_id, None)
            self._silent_since.pop(connector_id, None)
            self._probe_refs.pop(connector_id, None)
        if prof is None:
            return False
        self._guarded(self._unsubscribe_interfaces, prof)
        self._tell_observers("DISCONNECT")
        return True

    def _notify_disconnect_on(self, port, connector_id):
        if self._is_own(port):
            return self.notify_disconnect(connector_id)
        set_call_timeout(port, peer_call_timeout())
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
        """OpenRTM's updateConnectors, off the caller's path: profile calls (rtcat, rtls -l,
        RTSystemEditor's poll) answer at once with what is known, and a check of the peers
        starts in a helper thread (one at a time per port, at most every PROBE_INTERVAL)."""
        now = time.monotonic()
        with self._lock:
            if (self._probing or not self._profiles or _shutting_down
                    or now - self._probed_at < PROBE_INTERVAL):
                return
            self._probing, self._probed_at = True, now
        if start_helper(self._probe_peers, (), "rtmlite-probe-%s" % self._profile_name) is None:
            with self._lock:
                self._probing = False

    def _probe_peers(self):
        try:
            self._disconnect_dead_peers()
        finally:
            with self._lock:
                self._probing = False

    def _peer_refs(self, prof):
        """Private references (PROBE_TIMEOUT set) of prof's peer ports, made once."""
        with self._lock:
            refs = self._probe_refs.get(prof.connector_id)
        if refs is None:
            refs = []
            for port in prof.ports:
                if port is None or self._is_own(port):
                    continue
                ref = private_ref(port)
                set_call_timeout(ref, PROBE_TIMEOUT)
                refs.append(ref)
            with self._lock:
                if prof.connector_id in self._profiles:
                    self._probe_refs[prof.connector_id] = refs
        return refs

    def _disconnect_dead_peers(self):
        """Disconnect connectors with a port that no longer exists, or that has not answered
        for PEER_CALL_TIMEOUT (OpenRTM drops a peer whose check fails after the ORB's call
        timeout); a peer that is only slow is kept."""
        for prof in self.getConnectorProfiles():
            if any(port is None for port in prof.ports):
                dead = "a nil port"
            else:
                dead = self._check_peers(prof)
            if dead:
                _log.info("port %s: peer of connector %s %s; disconnecting",
                          self._profile_name, prof.connector_id, dead)
                self.disconnect(prof.connector_id)

    def _check_peers(self, prof):
        """Why prof's peers are dead, or "" while they live (or are only silent)."""
        for ref in self._peer_refs(prof):
            try:
                if ref._non_existent():
                    return "is gone (OBJECT_NOT_EXIST)"
            except Exception as err:
                if not _hung(err):
                    return "is gone (%s)" % _describe(err)
                now = time.monotonic()
                with self._lock:
                    since = self._silent_since.setdefault(prof.connector_id, now)
                if now - since >= PEER_CALL_TIMEOUT:
                    return "has not answered for %.0f s" % (now - since)
                return ""
        with self._lock:
            self._silent_since.pop(prof.connector_id, None)
        return ""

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
        elif not self._id_free(cp):
            return RTC.PRECONDITION_NOT_MET, cp
        if not cp.ports:
            return RTC.BAD_PARAMETER, cp
        self._prepare_connect(cp)
        first = cp.ports[0]
        try:
            if self._is_own(first):
                code, cp = self.notify_connect(cp)
            else:
                set_call_timeout(first, peer_call_timeout())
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
        if self._own_index(cp.ports) < 0:
            _log.error("port %s: not in the port list of connector %s", self._profile_name,
                       cp.connector_id)
            return RTC.BAD_PARAMETER, cp
        if not self._id_free(cp):
            return RTC.PRECONDITION_NOT_MET, cp
        code = self._check_connect(cp)
        if code != RTC.RTC_OK:
            return code, cp
        for stored, peers in self._same_peer_connectors(cp):
            code = self._replace_stale(stored, peers, cp, "peer")
            if code != RTC.RTC_OK:
                return code, cp
        codes = [self._guarded(self._publish_interfaces, cp)]
        code, cp = self._connect_next(cp)
        codes.append(code)
        codes.append(self._guarded(self._subscribe_interfaces, cp))
        for port in cp.ports:
            if not self._is_own(port):
                set_call_timeout(port, peer_call_timeout())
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
            set_call_timeout(port, peer_call_timeout())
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
            self._silent_since.pop(connector_id, None)
            self._probe_refs.pop(connector_id, None)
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


def _describe(err):
    """A short form of a CORBA exception: its minor code's name, or its type."""
    if isinstance(err, CORBA.SystemException):
        return omniORB.minorCodeToString(err) or type(err).__name__
    return type(err).__name__

"""CORBA naming for the Manager: bind component names at every listed naming service.

OpenRTM semantics (CorbaNaming.py / NamingManager.py): a name such as
``vm.host_cxt/Probe0.rtc`` is split at ``/``, each part at its last ``.`` into id
and kind; missing contexts are created on demand and the object is bound with
``rebind``, so a stale entry left by a killed process is overwritten. A naming
service that is down does not stop the component: the error is logged once and
``update()`` (called every ``naming.update.interval``) binds the names again as
soon as the service answers -- which also covers a naming service restarted
without its old entries.
"""
import logging
import threading

import CosNaming
import omniORB
from omniORB import CORBA

log = logging.getLogger(__name__)

DEFAULT_PORT = 2809

# What a dead, unreachable or wrong naming service raises; anything else is a bug.
_NAMING_FAILURES = (CORBA.SystemException, CosNaming.NamingContext.NotFound,
                    CosNaming.NamingContext.CannotProceed, CosNaming.NamingContext.InvalidName,
                    CosNaming.NamingContext.AlreadyBound)


class NamingError(RuntimeError):
    """A naming service could not be reached or refused an operation."""


def to_name(path):
    """``"a.k1/b"`` -> [NameComponent("a", "k1"), NameComponent("b", "")]; ValueError if empty."""
    parts = [part for part in str(path).strip().strip("/").split("/")]
    if not parts or any(not part for part in parts):
        raise ValueError("invalid naming path %r" % path)
    name = []
    for part in parts:
        ident, dot, kind = part.rpartition(".")
        name.append(CosNaming.NameComponent(ident, kind) if dot else CosNaming.NameComponent(part, ""))
    return name


def corbaloc(address):
    """``host[:port]`` (default port 2809) -> the NameService corbaloc URL."""
    host, sep, port = str(address).strip().rpartition(":")
    if not sep:
        host, port = port, ""
    if not host:
        raise ValueError("invalid naming service address %r (want host[:port])" % address)
    if port:
        if not port.isdigit() or not 0 < int(port) < 65536:
            raise ValueError("invalid port in naming service address %r" % address)
    else:
        port = str(DEFAULT_PORT)
    return "corbaloc:iiop:%s:%s/NameService" % (host, port)


def _describe(err):
    """A short human form of a CORBA or naming exception."""
    if isinstance(err, CORBA.TRANSIENT):
        return "%s: is the naming service running?" % (omniORB.minorCodeToString(err) or "TRANSIENT")
    if isinstance(err, CORBA.SystemException):
        return omniORB.minorCodeToString(err) or type(err).__name__
    return type(err).__name__


class NameServer:
    """One naming service, addressed as ``host[:port]``."""

    def __init__(self, orb, address):
        self.address = address.strip()
        self._url = corbaloc(self.address)
        self._orb = orb
        self.call_timeout = None    # seconds; None: the ORB's (set while shutting down)

    def _root(self):
        root = self._bounded(self._orb.string_to_object(self._url))
        root = self._bounded(root._narrow(CosNaming.NamingContext))
        if root is None:
            raise NamingError("%s is not a naming service" % self.address)
        return root

    def _bounded(self, objref):
        if self.call_timeout and objref is not None:
            omniORB.setClientCallTimeout(objref, max(1, int(self.call_timeout * 1000)))
        return objref

    def _call(self, operation, *args):
        """operation(*args), once more after COMM_FAILURE: a restarted naming service first
        fails on the connection the ORB kept from before."""
        try:
            return operation(*args)
        except CORBA.COMM_FAILURE:
            return operation(*args)

    def bind(self, path, obj):
        """Rebind obj at path, creating intermediate contexts; NamingError on failure."""
        try:
            self._call(self._bind, to_name(path), obj)
        except _NAMING_FAILURES as err:
            raise NamingError("naming service %s: binding %s failed (%s)"
                              % (self.address, path, _describe(err))) from err

    def _bind(self, name, obj):
        context = self._root()
        for component in name[:-1]:
            try:
                context = context.bind_new_context([component])
            except CosNaming.NamingContext.AlreadyBound:
                context = context.resolve([component])._narrow(CosNaming.NamingContext)
                if context is None:
                    raise NamingError("%s.%s on %s is bound but is not a naming context"
                                      % (component.id, component.kind, self.address)) from None
        context.rebind(name[-1:], obj)

    def unbind(self, path):
        """Remove the binding at path; a name that is not bound is not an error."""
        try:
            self._call(lambda name: self._root().unbind(name), to_name(path))
        except CosNaming.NamingContext.NotFound:
            pass
        except _NAMING_FAILURES as err:
            raise NamingError("naming service %s: unbinding %s failed (%s)"
                              % (self.address, path, _describe(err))) from err

    def resolve(self, path):
        """The object bound at path, or None when nothing is bound there."""
        try:
            return self._call(lambda name: self._root().resolve(name), to_name(path))
        except CosNaming.NamingContext.NotFound:
            return None
        except _NAMING_FAILURES as err:
            raise NamingError("naming service %s: resolving %s failed (%s)"
                              % (self.address, path, _describe(err))) from err

    def is_bound(self, path, obj):
        """True if path is bound to (an object equivalent to) obj."""
        bound = self.resolve(path)
        return bound is not None and bound._is_equivalent(obj)


class NamingManager:
    """The names of this process's components at every naming service in corba.nameservers.

    Keeps what it bound so that update() can bring back entries of a naming service that
    was down or restarted, and unbind_all() can clean up on shutdown.
    """

    def __init__(self, orb, addresses, retry_interval=None):
        self._retry = retry_interval
        self._servers = [NameServer(orb, address) for address in addresses if address.strip()]
        self._bound = {}                      # path -> objref, in binding order
        self._down = set()                    # addresses whose last operation failed
        self._lock = threading.RLock()

    def bind(self, path, obj):
        """Bind path at every naming service; return the addresses where it succeeded."""
        to_name(path)
        with self._lock:
            self._bound[path] = obj
            return [server.address for server in self._servers
                    if self._try(server, server.bind, path, obj)]

    def unbind(self, path):
        """Forget path and unbind it wherever it can be reached."""
        with self._lock:
            if self._bound.pop(path, None) is None:
                return
            for server in self._servers:
                try:
                    server.unbind(path)
                except NamingError as err:      # nothing to retry: the name is forgotten
                    log.warning("%s; the entry may be left behind there", err)

    @property
    def addresses(self):
        """The naming services' ``host[:port]`` addresses, in corba.nameservers order."""
        return [server.address for server in self._servers]

    def set_call_timeout(self, seconds):
        """Bound every later call to the naming services (the manager's shutdown)."""
        for server in self._servers:
            server.call_timeout = seconds

    def unbind_all(self):
        with self._lock:
            for path in list(self._bound):
                self.unbind(path)

    def update(self):
        """Re-bind every name that a naming service lost (it was down, or restarted empty)."""
        with self._lock:
            for server in self._servers:
                for path, obj in list(self._bound.items()):
                    try:
                        if server.is_bound(path, obj):
                            self._mark_up(server)
                            continue
                    except NamingError as err:
                        self._mark_down(server, err)
                        break
                    if not self._try(server, server.bind, path, obj):
                        break
                    log.info("registered %s at naming service %s again", path, server.address)

    def _try(self, server, operation, *args):
        try:
            operation(*args)
        except NamingError as err:
            self._mark_down(server, err)
            return False
        self._mark_up(server)
        return True

    def _mark_down(self, server, err):
        """Log the first failure of a naming service loudly, repeats only at debug level."""
        if server.address in self._down:
            log.debug("%s", err)
            return
        self._down.add(server.address)
        if self._retry:
            log.error("%s; the component runs on without this registration, retried every %s s "
                      "(naming.update.interval)", err, self._retry)
        else:
            log.error("%s; the component runs on without this registration (naming.update.enable "
                      "is NO: no retries)", err)

    def _mark_up(self, server):
        if server.address in self._down:
            self._down.discard(server.address)
            log.info("naming service %s reachable again", server.address)

"""Finding components as rtshell does: naming service addresses (``host:port``),
rtshell-style paths (``/127.0.0.1:2809/host.host_cxt/X.rtc``) and OpenRTM's naming formats
(``%n.rtc``, ``%h.host_cxt/%n.rtc``)."""
from __future__ import annotations

import os
import socket

import CosNaming
from omniORB import CORBA
from rtctree.rtc import RTC

from rh_client.errors import NotFoundError, RTCError, describe
from rh_client.orb import get_orb

DEFAULT_NAMING = "127.0.0.1:2809"


ENDPOINT_HELP = ("address this process's ORB listens on and publishes, where components "
                 "call it back (default: 127.0.0.1 for a local naming service, else the "
                 "local address of the route to it)")


def add_network_options(parser, naming_help, short=True, endpoint_help=ENDPOINT_HELP):
    """The tools' shared ``--naming`` and ``--endpoint`` options (rh-gripper, rh-port,
    rh-demo); ``naming_help`` says what the tool does with the naming service."""
    names = ("--naming", "-n") if short else ("--naming",)
    parser.add_argument(*names, default=DEFAULT_NAMING, metavar="HOST:PORT",
                        help=naming_help + " (default %(default)s)")
    parser.add_argument("--endpoint", metavar="ADDR", help=endpoint_help)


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

    def rtshell_path(self, name):
        """The rtshell path of the component ``name`` (as find_component finds it), e.g.
        ``/127.0.0.1:2809/RHUnitSim0.rtc``."""
        path, _ = self.find_component(name)
        return "/%s/%s" % (self.address, path)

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


def naming_answers(address, timeout=1.0):
    """Whether a naming service answers at host:port."""
    host, _, port = address.rpartition(":")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            pass
    except (OSError, ValueError):
        return False
    try:
        Naming(get_orb(), address).list()
        return True
    except RTCError:
        return False

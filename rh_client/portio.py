"""Data ports of running components, from this process: find a port by an rtshell-style
path, read OutPorts (one stream of samples, in arrival order), send to an InPort.

The reading and sending are rh_client.ports' Tap and Injector, given the codec of the
port's own type (rh_client.datatypes); rh-port and rh-gripper's ``watch`` use this.
"""
from __future__ import annotations

import collections
import queue
import threading
import time

from omniORB import CORBA

from rh_client import datatypes
from rh_client.errors import NotFoundError, RTCError, describe
from rh_client.naming import Naming, split_rtshell_path
from rh_client.ports import Injector, Tap, find_port, nv_dict

Sample = collections.namedtuple("Sample", "arrival label value")
"""One received sample: ``arrival`` (time.monotonic()), the port's label, the value."""

OUTPORT, INPORT = "DataOutPort", "DataInPort"
SUBSCRIPTIONS = ("new", "flush", "periodic")


class PortUsageError(RTCError):
    """A port that cannot be used so (an InPort to read, a subscription it does not offer)."""


class SilentPortError(RTCError):
    """A port that sent nothing for the given time."""


def split_target(target):
    """``/host:2809/ctx/Name.rtc:Port`` or ``Name:Port`` -> (component, port)."""
    component, colon, port = target.rpartition(":")
    if not colon or not component or not port or "/" in port:
        raise PortUsageError("%s names no port (COMPONENT:PORT, e.g. %s:Th or "
                             "/127.0.0.1:2809/%s.rtc:Th)" % (target, "RH_HandCtrlWrapper0",
                                                            "RH_HandCtrlWrapper0"))
    return component, port


class PortRef:
    """A component's data port: its profile name (``Instance.Port``), kind, data type."""

    def __init__(self, port, data_type=None):
        self.port = port
        try:
            profile = port.get_port_profile()
        except CORBA.Exception as err:
            raise NotFoundError("the port does not answer: %s" %
                                       describe(err)) from err
        self.label = profile.name
        self.properties = nv_dict(profile.properties)
        self.kind = self.properties.get("port.port_type", "")
        self.published_type = data_type or self.properties.get("dataport.data_type", "")
        self.data_type = datatypes.lookup(self.published_type)

    def expect(self, kind, doing):
        if self.kind != kind:
            raise PortUsageError("%s is a %s, not a %s: %s" % (
                self.label, self.kind or "port of unknown kind", kind, doing))

    def check_subscription(self, subscription):
        offered = [s.strip().lower() for s in
                   self.properties.get("dataport.subscription_type", "").split(",") if s.strip()]
        if offered and subscription not in offered:
            raise PortUsageError("%s offers the subscriptions %s, not %s" % (
                self.label, ", ".join(offered), subscription))

    def connector_properties(self):
        """What our end of a connector declares: the port's own type name."""
        return {"dataport.data_type": self.published_type}


def find(orb, naming, target, data_type=None):
    """The PortRef of ``COMPONENT:PORT`` (instance name, naming path or rtshell path;
    ``naming`` is the naming service when the path names none); ``data_type`` overrides
    the port's ``dataport.data_type``."""
    component, port_name = split_target(target)
    address, path = split_rtshell_path(component, naming)
    _, rtc = Naming(orb, address).find_component(path)
    return PortRef(find_port(rtc, port_name), data_type)


class Reader:
    """Taps on OutPorts, their samples in one queue; ``close()`` releases the connectors."""

    def __init__(self, orb, refs, subscription="new", push_rate=None, name="rh_port"):
        labels = [ref.label for ref in refs]
        for ref in refs:
            ref.expect(OUTPORT, "only an OutPort can be read")
            ref.check_subscription(subscription)
            if labels.count(ref.label) > 1:
                raise PortUsageError("%s is given more than once" % ref.label)
        self._queue = queue.SimpleQueue()
        self._arrival_order = threading.Lock()
        self._taps = {}
        try:
            for ref in refs:
                extra = ref.connector_properties()
                if push_rate:
                    extra["dataport.publisher.push_rate"] = "%g" % push_rate
                self._taps[ref.label] = Tap(
                    orb, ref.port, self._receiver(ref.label), name=name,
                    subscription=subscription, extra=extra, decode=ref.data_type.decode)
        except BaseException:
            self.close()
            raise
        self.types = {ref.label: ref.data_type for ref in refs}

    def _receiver(self, label):
        """The tap callback of one port. Taps call on ORB threads of their own: stamping
        and queueing under one lock keeps the queue in arrival order across ports."""
        put, lock = self._queue.put, self._arrival_order

        def receive(value):
            with lock:
                put(Sample(time.monotonic(), label, value))
        return receive

    def samples(self, count=None, duration=None, silence=None):
        """Samples as they arrive, until ``count`` of them or ``duration`` s; a port
        that sent nothing for ``silence`` s ends it with SilentPortError."""
        start = time.monotonic()
        end = start + duration if duration is not None else None
        last = dict.fromkeys(self._taps, start)
        received = 0
        while count is None or received < count:
            now = time.monotonic()
            wait = 0.2 if end is None else min(0.2, end - now)
            if wait <= 0:
                return
            try:
                sample = self._queue.get(timeout=wait)
            except queue.Empty:
                sample = None
            if sample is not None:
                last[sample.label] = sample.arrival
                received += 1
                yield sample
            if silence is not None:
                self._check_silence(last, silence)

    def _check_silence(self, last, silence):
        now = time.monotonic()
        for label, arrival in last.items():
            if now - arrival > silence:
                tap = self._taps[label]
                bad = (", and %d samples could not be decoded as %s" % (
                    tap.decode_errors, self.types[label].name)) if tap.decode_errors else ""
                raise SilentPortError("nothing from %s for %.1f s (is the component active? "
                                      "does it write this port?)%s" % (label, silence, bad))

    def close(self):
        taps, self._taps = list(self._taps.values()), {}
        for tap in taps:
            tap.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def injector(orb, ref, name="rh_port"):
    """A ports.Injector on an InPort, sending values of its type."""
    ref.expect(INPORT, "only an InPort can be written")
    return Injector(orb, ref.port, name=name, extra=ref.connector_properties(),
                           encode=ref.data_type.encode)

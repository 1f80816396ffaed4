"""The benchmark's control client: find components in the naming service, connect data
ports, activate, change the EC rate -- the calls rtcon/rtact make, without paying an
rtshell start-up per call."""
import time

from omniORB import CORBA, any as corba_any
from rtctree.rtc import RTC, SDOPackage

from rh_client.errors import RTCError
from rh_client.naming import Naming
from rh_client.orb import get_orb, shutdown_orb
from rh_client.ports import DATA_TYPE, Connection, find_port


def _push_properties(subscription, call_timeout=None):
    """A corba_cdr push connector's properties, as rtcon gives them; with call_timeout
    (seconds) the flush puts' deadline as well."""
    properties = {"dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr",
                  "dataport.subscription_type": subscription, "dataport.data_type": DATA_TYPE}
    if call_timeout is not None:
        properties["dataport.corba_cdr.call_timeout"] = "%g" % call_timeout
    return properties


class LinkError(RuntimeError):
    """A component, port or connection the benchmark needs is not there."""


class Link:
    """The process's client ORB and the naming service at ``address`` (host:port)."""

    def __init__(self, address):
        self.orb = get_orb()
        self.naming = Naming(self.orb, address)

    def resolve(self, instance, timeout=30.0):
        """The RTObject bound as ``<instance>.rtc``, waiting for it to appear."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                obj = self.naming.resolve(instance + ".rtc")
                rtc = obj._narrow(RTC.RTObject) if obj is not None else None
                if rtc is not None and rtc.get_owned_contexts():
                    return rtc
            except (RTCError, CORBA.TRANSIENT, CORBA.OBJECT_NOT_EXIST, CORBA.COMM_FAILURE):
                pass
            if time.monotonic() > deadline:
                raise LinkError("%s.rtc did not appear in the naming service in %.0f s"
                                % (instance, timeout))
            time.sleep(0.05)

    @staticmethod
    def port(rtc, name):
        try:
            return find_port(rtc, name)
        except RTCError as err:
            raise LinkError(str(err)) from err

    def connect(self, out_rtc, out_name, in_rtc, in_name, subscription="flush",
                call_timeout=None):
        """Connect out_rtc.out_name -> in_rtc.in_name with corba_cdr push, as rtcon does."""
        out_port, in_port = self.port(out_rtc, out_name), self.port(in_rtc, in_name)
        props = [SDOPackage.NameValue(key, corba_any.to_any(value))
                 for key, value in _push_properties(subscription, call_timeout).items()]
        profile = RTC.ConnectorProfile(out_name + in_name, "", [out_port, in_port], props)
        code, _ = out_port.connect(profile)
        if code != RTC.RTC_OK:
            raise LinkError("connect %s -> %s: %s" % (out_name, in_name, code))

    def attach(self, rtc, name, published=None, subscription="flush", call_timeout=None):
        """Connect rtc's port `name` alone (rh_client's one-sided Connection), corba_cdr
        push, with the `published` entries as the other end's (e.g. an InPortCdr's
        ``dataport.corba_cdr.inport_ior``): how a bare CORBA process stands in for the
        other port. The returned profile's properties (what the port published itself,
        such as its InPort's IOR), as {key: string}."""
        properties = {**_push_properties(subscription, call_timeout), **(published or {})}
        try:
            return Connection(self.port(rtc, name), name + "-attached", properties).properties
        except RTCError as err:
            raise LinkError("attach %s: %s" % (name, err)) from err

    @staticmethod
    def ec(rtc):
        return rtc.get_owned_contexts()[0]

    def activate(self, rtc):
        code = self.ec(rtc).activate_component(rtc)
        if code != RTC.RTC_OK:
            raise LinkError("activate_component: %s" % code)

    def deactivate(self, rtc):
        self.ec(rtc).deactivate_component(rtc)

    def set_rate(self, rtc, rate_hz):
        code = self.ec(rtc).set_rate(float(rate_hz))
        if code != RTC.RTC_OK:
            raise LinkError("set_rate(%s): %s" % (rate_hz, code))

    def exit(self, rtc):
        """Ask the component to exit; a process that dies while answering is fine."""
        try:
            rtc.exit()
        except CORBA.SystemException:
            pass

    def close(self):
        shutdown_orb()

"""The benchmark's control client: find components in the naming service, connect data
ports, activate, change the EC rate -- the calls rtcon/rtact make, without paying an
rtshell start-up per call."""
import time

import CosNaming
from omniORB import CORBA, any as corba_any
from rtctree.rtc import RTC, SDOPackage

DATA_TYPE = "IDL:RTC/TimedDoubleSeq:1.0"


class LinkError(RuntimeError):
    """A component, port or connection the benchmark needs is not there."""


class Link:
    """One client ORB on loopback and the naming service at ``address`` (host:port)."""

    def __init__(self, address):
        self.orb = CORBA.ORB_init(["bench", "-ORBendPoint", "giop:tcp:127.0.0.1:"], CORBA.ORB_ID)
        obj = self.orb.string_to_object("corbaloc:iiop:%s/NameService" % address)
        self.naming = obj._narrow(CosNaming.NamingContext)

    def resolve(self, instance, timeout=30.0):
        """The RTObject bound as ``<instance>.rtc``, waiting for it to appear."""
        name = [CosNaming.NameComponent(instance, "rtc")]
        deadline = time.monotonic() + timeout
        while True:
            try:
                rtc = self.naming.resolve(name)._narrow(RTC.RTObject)
                if rtc is not None and rtc.get_owned_contexts():
                    return rtc
            except (CosNaming.NamingContext.NotFound, CORBA.TRANSIENT, CORBA.OBJECT_NOT_EXIST,
                    CORBA.COMM_FAILURE):
                pass
            if time.monotonic() > deadline:
                raise LinkError("%s.rtc did not appear in the naming service in %.0f s"
                                % (instance, timeout))
            time.sleep(0.05)

    @staticmethod
    def port(rtc, name):
        for port in rtc.get_ports():
            if port.get_port_profile().name.rpartition(".")[2] == name:
                return port
        raise LinkError("no port %r" % name)

    def connect(self, out_rtc, out_name, in_rtc, in_name, subscription="flush"):
        """Connect out_rtc.out_name -> in_rtc.in_name with corba_cdr push, as rtcon does."""
        out_port, in_port = self.port(out_rtc, out_name), self.port(in_rtc, in_name)
        props = [SDOPackage.NameValue(key, corba_any.to_any(value)) for key, value in (
            ("dataport.dataflow_type", "push"),
            ("dataport.interface_type", "corba_cdr"),
            ("dataport.subscription_type", subscription),
            ("dataport.data_type", DATA_TYPE))]
        profile = RTC.ConnectorProfile(out_name + in_name, "", [out_port, in_port], props)
        code, _ = out_port.connect(profile)
        if code != RTC.RTC_OK:
            raise LinkError("connect %s -> %s: %s" % (out_name, in_name, code))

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
        self.orb.destroy()

#!/usr/bin/env python3
"""Probe: a small data-flow component for the rtshell integration tests.

Written for OpenRTM-aist-Python; only the import picks the runtime (rtmlite or OpenRTM).
It prints one ``PROBE <instance> <event>`` line per callback and per received sample,
so a test reads what ran from the process output:
- OutPort ``out`` (TimedDoubleSeq) sends ``[count, gain]`` every tick while ACTIVE;
- InPort ``in`` prints every new sample as ``received [..]``;
- configuration ``gain`` (double), ``label`` (string), ``fail`` (int: 1 makes onExecute
  return RTC_ERROR); the bound values are printed whenever onExecute/onActivated sees them change;
- service port ``svc`` provides ``com_tool_ctrl`` (interface instance ``probe_svc``): each call
  prints ``served <op>`` and returns the number of calls served so far;
- service port ``req`` requires it: once per activation, when connected, onExecute calls
  ``get_mode()`` and prints ``called get_mode -> <result>`` (a failed call is retried each tick).
Run directly (``python Probe.py -f rtc.conf``) or preload it in an rtcd.
"""

from omniORB import CORBA

from rh_idl import _GlobalIDL, _GlobalIDL__POA
from rtmlite.runtime import RTC, OpenRTM_aist, run_standalone

probe_spec = ["implementation_id", "Probe",
              "type_name", "Probe",
              "description", "rtmlite test probe",
              "version", "1.0.0",
              "vendor", "rtmlite",
              "category", "test",
              "activity_type", "PERIODIC",
              "kind", "DataFlowComponent",
              "max_instance", "10",
              "language", "Python",
              "lang_type", "SCRIPT",
              "conf.default.gain", "2.0",
              "conf.default.label", "probe",
              "conf.default.fail", "0",
              "conf.fast.gain", "10.0",
              "conf.fast.label", "fast",
              "conf.__widget__.gain", "text",
              ""]


class ProbeService(_GlobalIDL__POA.com_tool_ctrl):
    """Counts and reports the calls it serves."""

    def __init__(self, note):
        self._note = note
        self._served = 0

    def _serve(self, op):
        self._served += 1
        self._note("served %s" % op)
        return self._served

    def gripper_open(self):
        return self._serve("gripper_open")

    def gripper_close(self):
        return self._serve("gripper_close")

    def gripper_stop(self):
        return self._serve("gripper_stop")

    def get_cond(self):
        return self._serve("get_cond")

    def get_mode(self):
        return self._serve("get_mode")


class Probe(OpenRTM_aist.DataFlowComponentBase):
    """Echoes what happens to it on stdout."""

    def __init__(self, manager):
        OpenRTM_aist.DataFlowComponentBase.__init__(self, manager)
        self._d_in = RTC.TimedDoubleSeq(RTC.Time(0, 0), [])
        self._inIn = OpenRTM_aist.InPort("in", self._d_in)
        self._d_out = RTC.TimedDoubleSeq(RTC.Time(0, 0), [])
        self._outOut = OpenRTM_aist.OutPort("out", self._d_out)
        self._gain = [2.0]
        self._label = ["probe"]
        self._fail = [0]
        self._svcPort = OpenRTM_aist.CorbaPort("svc")
        self._service = ProbeService(self._note)
        self._reqPort = OpenRTM_aist.CorbaPort("req")
        self._required = OpenRTM_aist.CorbaConsumer(interfaceType=_GlobalIDL.com_tool_ctrl)
        self._called = False
        self._count = 0
        self._seen = None

    def _note(self, event):
        print("PROBE %s %s" % (self.getInstanceName(), event), flush=True)

    def _note_config(self):
        current = (self._gain[0], self._label[0], self._fail[0])
        if current != self._seen:
            self._seen = current
            self._note("config gain=%r label=%s fail=%r" % current)

    def onInitialize(self):
        self.bindParameter("gain", self._gain, "2.0")
        self.bindParameter("label", self._label, "probe")
        self.bindParameter("fail", self._fail, "0")
        self.addInPort("in", self._inIn)
        self.addOutPort("out", self._outOut)
        self._svcPort.registerProvider("probe_svc", "com_tool_ctrl", self._service)
        self.addPort(self._svcPort)
        self._reqPort.registerConsumer("probe_svc", "com_tool_ctrl", self._required)
        self.addPort(self._reqPort)
        self._note("onInitialize")
        return RTC.RTC_OK

    def onFinalize(self):
        self._note("onFinalize")
        return RTC.RTC_OK

    def onStartup(self, ec_id):
        self._note("onStartup")
        return RTC.RTC_OK

    def onShutdown(self, ec_id):
        self._note("onShutdown")
        return RTC.RTC_OK

    def onActivated(self, ec_id):
        self._note("onActivated")
        self._note_config()
        self._called = False
        return RTC.RTC_OK

    def onDeactivated(self, ec_id):
        self._note("onDeactivated")
        return RTC.RTC_OK

    def onAborting(self, ec_id):
        self._note("onAborting")
        return RTC.RTC_OK

    def onError(self, ec_id):
        if self._count >= 0:
            self._note("onError")
            self._count = -1          # once per stay in ERROR
        return RTC.RTC_OK

    def onReset(self, ec_id):
        self._note("onReset")
        self._count = 0
        return RTC.RTC_OK

    def onExecute(self, ec_id):
        self._note_config()
        if self._fail[0]:
            return RTC.RTC_ERROR
        if not self._called and self._required._ptr() is not None:
            try:
                self._note("called get_mode -> %s" % self._required._ptr().get_mode())
                self._called = True
            except CORBA.SystemException as err:     # the provider's RTC is not ACTIVE yet
                if self._called is False:
                    self._note("call failed (%s), retrying" % type(err).__name__)
                    self._called = None
        if self._inIn.isNew():
            data = self._inIn.read()
            self._note("received %s" % list(data.data))
        self._count += 1
        self._d_out.data = [float(self._count), self._gain[0]]
        OpenRTM_aist.setTimestamp(self._d_out)
        self._outOut.write()
        return RTC.RTC_OK


def ProbeInit(manager):
    profile = OpenRTM_aist.Properties(defaults_str=probe_spec)
    manager.registerFactory(profile, Probe, OpenRTM_aist.Delete)


def MyModuleInit(manager):
    ProbeInit(manager)
    manager.createComponent("Probe")


def main():
    return run_standalone(MyModuleInit)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""MciClient: a JARA MCI client component, as the ones RTCBuilder generates, for the tests.

Written for OpenRTM-aist-Python; only the import picks the runtime (rtmlite or OpenRTM).
Two component types, which differ only in their consumers' interface instance names:

- ``MciBuilderClient``: RTCBuilder's ``<module>_<interface>``
  (``JARA_ARM_ManipulatorCommonInterface_Middle``, ``..._Common``);
- ``MciPlainClient``: the interface names (``ManipulatorCommonInterface_Middle``, ...).

Service ports ``manipMiddle`` and ``manipCommon`` require
``JARA_ARM::ManipulatorCommonInterface_Middle`` and ``..._Common``. Once per activation,
when both consumers hold a reference, the component runs the steps of its ``steps``
parameter (a comma list) in order, one call per cycle, and prints one line per step,
``MCI <instance> <json>`` with ``n`` (the step's index), ``step`` and what it answered:

- ``info``: getManipInfo; ``state``: getState; ``feedback``: getFeedbackPosJoint;
  ``alarms``: getActiveAlarm; ``clear``: clearAlarms;
- ``move50``, ``close``, ``open``: moveGripper(50), closeGripper, openGripper, then getState
  every cycle until the moving bit is clear: ``moving_state`` is the first word read after
  the call, ``state`` the word the motion ended with;
- ``pause``: 1.5 s without calls (time for the test to act on the system).

After the last step it prints ``{"step": "done"}``. A call that raises is printed as
``failed`` and tried again the next cycle.
"""
import json
import time

from omniORB import CORBA

from rh_idl import JARA_ARM
from rtmlite.runtime import RTC, OpenRTM_aist, run_standalone

MOVING = 0x02
PAUSE = 1.5
SETTLE_TIMEOUT = 30.0
MOTIONS = {"move50": ("moveGripper", (50,)), "close": ("closeGripper", ()),
           "open": ("openGripper", ())}


def spec(type_name):
    return ["implementation_id", type_name, "type_name", type_name,
            "description", "JARA MCI test client", "version", "1.0.0",
            "vendor", "rh-handctrlwrapper", "category", "Test", "activity_type", "PERIODIC",
            "kind", "DataFlowComponent", "max_instance", "1", "language", "Python",
            "lang_type", "SCRIPT", "conf.default.steps", "info", ""]


def _returned(answer):
    return {"id": answer.id, "comment": answer.comment}


class MciClient(OpenRTM_aist.DataFlowComponentBase):
    """Calls the MCI providers it is connected to, step by step (see the module docstring)."""

    PREFIX = ""     # the consumers' instance names are PREFIX + the interface name

    def __init__(self, manager):
        OpenRTM_aist.DataFlowComponentBase.__init__(self, manager)
        self._steps = ["info"]
        self._middle_port = OpenRTM_aist.CorbaPort("manipMiddle")
        self._common_port = OpenRTM_aist.CorbaPort("manipCommon")
        self._middle = OpenRTM_aist.CorbaConsumer(
            interfaceType=JARA_ARM.ManipulatorCommonInterface_Middle)
        self._common = OpenRTM_aist.CorbaConsumer(
            interfaceType=JARA_ARM.ManipulatorCommonInterface_Common)
        self._index = None
        self._settling = None     # (moving_state, started) while a motion is awaited
        self._until = 0.0

    def onInitialize(self):
        self.bindParameter("steps", self._steps, "info")
        for port, consumer, interface in ((self._middle_port, self._middle, "Middle"),
                                          (self._common_port, self._common, "Common")):
            name = "ManipulatorCommonInterface_" + interface
            port.registerConsumer(self.PREFIX + name, "JARA_ARM::" + name, consumer)
            self.addPort(port)
        return RTC.RTC_OK

    def onActivated(self, ec_id):
        self._index = None
        self._settling = None
        return RTC.RTC_OK

    def _print(self, **fields):
        print("MCI %s %s" % (self.getInstanceName(), json.dumps(fields)), flush=True)

    def onExecute(self, ec_id):
        if self._index is None:
            if self._middle._ptr() is None or self._common._ptr() is None:
                return RTC.RTC_OK
            self._index = 0
        steps = [s.strip() for s in str(self._steps[0]).split(",") if s.strip()]
        if self._index >= len(steps):
            if self._index == len(steps):
                self._print(n=self._index, step="done")
                self._index += 1
            return RTC.RTC_OK
        step = steps[self._index]
        try:
            done = self._run(step)
        except CORBA.Exception as err:
            self._print(n=self._index, step=step, failed=type(err).__name__)
            return RTC.RTC_OK
        if done:
            self._index += 1
        return RTC.RTC_OK

    def _run(self, step):
        """One cycle of ``step``; whether it is over."""
        middle, common, n = self._middle._ptr(), self._common._ptr(), self._index
        now = time.monotonic()
        if step == "pause":
            if self._settling is None:
                self._settling, self._until = ("pause", now), now + PAUSE
                self._print(n=n, step=step)
            if now < self._until:
                return False
            self._settling = None
            return True
        if step in MOTIONS:
            if self._settling is None:
                operation, args = MOTIONS[step]
                answer = getattr(middle, operation)(*args)
                self._settling = (common.getState()[1], now)
                self._print(n=n, step=step, answer=_returned(answer),
                            moving_state=self._settling[0])
                return False
            _, state = common.getState()
            if state & MOVING and now - self._settling[1] < SETTLE_TIMEOUT:
                return False
            self._print(n=n, step=step + " settled", state=state,
                        seconds=round(now - self._settling[1], 3))
            self._settling = None
            return True
        if step == "info":
            answer, info = common.getManipInfo()
            self._print(n=n, step=step, answer=_returned(answer), manufactur=info.manufactur,
                        type=info.type, axisNum=info.axisNum, cmdCycle=info.cmdCycle,
                        isGripper=info.isGripper)
        elif step == "state":
            answer, state = common.getState()
            self._print(n=n, step=step, answer=_returned(answer), state=state)
        elif step == "feedback":
            answer, angles = common.getFeedbackPosJoint()
            self._print(n=n, step=step, answer=_returned(answer), angles=list(angles))
        elif step == "alarms":
            answer, alarms = common.getActiveAlarm()
            self._print(n=n, step=step, answer=_returned(answer), alarms=[
                {"code": a.code, "type": str(a.type), "description": a.description}
                for a in alarms])
        elif step == "clear":
            self._print(n=n, step=step, answer=_returned(common.clearAlarms()))
        else:
            self._print(n=n, step=step, failed="unknown step")
        return True


class MciBuilderClient(MciClient):
    PREFIX = "JARA_ARM_"


class MciPlainClient(MciClient):
    PREFIX = ""


def MciClientInit(manager):
    for cls in (MciBuilderClient, MciPlainClient):
        profile = OpenRTM_aist.Properties(defaults_str=spec(cls.__name__))
        manager.registerFactory(profile, cls, OpenRTM_aist.Delete)


def MyModuleInit(manager):
    MciClientInit(manager)
    manager.createComponent("MciBuilderClient")


def main():
    return run_standalone(MyModuleInit)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Typed: data ports of several RTC types, for the rh-port tests.

Written for OpenRTM-aist-Python; only the import picks the runtime (rtmlite or OpenRTM).
While ACTIVE, every tick:
- OutPort ``count`` (TimedLong) sends the tick number;
- InPort ``pose`` (TimedPose3D): each new sample is printed as ``TYPED received pose
  [x, y, z, r, p, y]`` and sent on at once on OutPort ``pose_echo`` (TimedPose3D);
- InPort ``text`` (TimedString): each new sample is printed as ``TYPED received text
  '...'``.
Run directly (``python Typed.py -f rtc.conf``).
"""

from rtmlite.runtime import RTC, OpenRTM_aist, run_standalone

typed_spec = ["implementation_id", "Typed",
              "type_name", "Typed",
              "description", "data ports of several types",
              "version", "1.0.0",
              "vendor", "rh-handctrlwrapper",
              "category", "test",
              "activity_type", "PERIODIC",
              "kind", "DataFlowComponent",
              "max_instance", "1",
              "language", "Python",
              "lang_type", "SCRIPT",
              ""]


def _pose():
    return RTC.TimedPose3D(RTC.Time(0, 0), RTC.Pose3D(RTC.Point3D(0.0, 0.0, 0.0),
                                                      RTC.Orientation3D(0.0, 0.0, 0.0)))


class Typed(OpenRTM_aist.DataFlowComponentBase):
    def __init__(self, manager):
        OpenRTM_aist.DataFlowComponentBase.__init__(self, manager)
        self._d_count = RTC.TimedLong(RTC.Time(0, 0), 0)
        self._count_out = OpenRTM_aist.OutPort("count", self._d_count)
        self._d_pose = _pose()
        self._pose_in = OpenRTM_aist.InPort("pose", self._d_pose)
        self._d_echo = _pose()
        self._echo_out = OpenRTM_aist.OutPort("pose_echo", self._d_echo)
        self._d_text = RTC.TimedString(RTC.Time(0, 0), "")
        self._text_in = OpenRTM_aist.InPort("text", self._d_text)

    def onInitialize(self):
        self.addOutPort("count", self._count_out)
        self.addInPort("pose", self._pose_in)
        self.addOutPort("pose_echo", self._echo_out)
        self.addInPort("text", self._text_in)
        return RTC.RTC_OK

    def onExecute(self, ec_id):
        self._d_count.data += 1
        OpenRTM_aist.setTimestamp(self._d_count)
        self._count_out.write()
        while self._pose_in.isNew():
            pose = self._pose_in.read().data
            values = [pose.position.x, pose.position.y, pose.position.z,
                      pose.orientation.r, pose.orientation.p, pose.orientation.y]
            print("TYPED received pose %s" % values, flush=True)
            self._d_echo.data = pose
            OpenRTM_aist.setTimestamp(self._d_echo)
            self._echo_out.write()
        while self._text_in.isNew():
            print("TYPED received text %r" % self._text_in.read().data, flush=True)
        return RTC.RTC_OK


def MyModuleInit(manager):
    profile = OpenRTM_aist.Properties(defaults_str=typed_spec)
    manager.registerFactory(profile, Typed, OpenRTM_aist.Delete)
    manager.createComponent("Typed")


def main():
    return run_standalone(MyModuleInit)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""RHUnitSim: the RH manipulation unit, simulated, as an RT-Component.

JointGripVel (jointnum+1: joint velocities [rad/s], gripper velocity [length_unit/s]) in,
ThPos (jointnum+1: joint angles [rad], gripper width [length_unit]) out, every cycle;
the unit is the hardware backend ``backend`` names (:func:`rh_unit.open_backend`), by
default :class:`rh_unit.SimulatedUnit`, which integrates the commands. An object of
``object_width`` (0: none) sits between the fingers: closing stops on it.

Configuration (strings, checked here; a bad value is logged and the previous one kept):

    backend          sim://  the unit, as a backend URL (python-can's ``interface=``
                             style): ``sim://``, with options such as
                             ``sim://?speed_limit=0.1``; a scheme that is not
                             implemented (``rs485://``) is refused   (at activation *)
    jointnum         6      joints of the arm                       (at activation)
    length_unit      m      unit of the width and gripper velocity  (at activation)
    width            0.07   width at the start                      (at activation *)
    joint_angles     0      joint angles at the start [rad]: one for all, or a comma list (*)
    object_width     0      object between the fingers; 0 = none     (live)
    command_timeout  0.1    s without a valid JointGripVel before the unit stops (live)

(*) The unit is opened at the first activation and again at a later activation only
when one of backend, jointnum, length_unit, width, joint_angles has changed: a deactivation alone
leaves the hand where it is, as the real one would.
"""
import logging
import math
import sys
import time

import rh_hardware as rh
import rh_unit
from rh_sim import bind_parameters, component_spec, per_joint
from rtmlite.ratelimit import RateLimitedLog
from rtmlite.runtime import RTC, OpenRTM_aist, run_standalone

log = logging.getLogger("RHUnitSim")

TYPE_NAME = "RHUnitSim"
PARAMS = (("backend", "sim://"), ("jointnum", "6"), ("length_unit", "m"), ("width", "0.07"),
          ("joint_angles", "0"), ("object_width", "0"), ("command_timeout", "0.1"))
INITIAL_STATE = ("backend", "jointnum", "length_unit", "width", "joint_angles")
WARNING_INTERVAL = 5.0

rhunitsim_spec = component_spec(TYPE_NAME, "Simulated RH manipulation unit (JointGripVel in, "
                                "ThPos out)", PARAMS)


def build_unit(raw):
    """(unit, LengthUnit) from the initial-state strings: the backend the ``backend`` URL
    names, opened with the other values; ValueError naming the parameters, also for a
    backend that is not implemented."""
    try:
        jointnum = int(raw["jointnum"])
        length_unit = rh.LengthUnit.parse(raw["length_unit"])
        width = length_unit.to_metres(float(raw["width"]))
        angles = per_joint(raw["joint_angles"], jointnum, "joint_angles")
        unit = rh_unit.open_backend(raw["backend"].strip(), jointnum=jointnum, width=width,
                                    joint_angles=angles)
    except (TypeError, ValueError, rh_unit.BackendError) as err:
        raise ValueError("initial state %s refused: %s" % (
            ", ".join("%s=%r" % (k, raw[k]) for k in INITIAL_STATE), err)) from None
    return unit, length_unit


def parse_live(raw, length_unit):
    """(object width in m or None, command timeout s) from the live strings; ValueError."""
    object_width = length_unit.to_metres(float(raw["object_width"]))
    timeout = float(raw["command_timeout"])
    if not (math.isfinite(object_width) and object_width >= 0.0):
        raise ValueError("object_width=%r: must be >= 0" % raw["object_width"])
    if not (math.isfinite(timeout) and timeout > 0.0):
        raise ValueError("command_timeout=%r: must be > 0" % raw["command_timeout"])
    return (object_width or None), timeout


class RHUnitSim(OpenRTM_aist.DataFlowComponentBase):
    """The simulated unit behind two ports."""

    def __init__(self, manager):
        OpenRTM_aist.DataFlowComponentBase.__init__(self, manager)
        self._d_cmd = RTC.TimedDoubleSeq(RTC.Time(0, 0), [])
        self._d_thpos = RTC.TimedDoubleSeq(RTC.Time(0, 0), [])
        self._cmd_in = OpenRTM_aist.InPort("JointGripVel", self._d_cmd)
        self._thpos_out = OpenRTM_aist.OutPort("ThPos", self._d_thpos)
        self._conf = {}
        self._unit = None
        self._length_unit = rh.LengthUnit.METRE
        self._built_from = None
        self._live_raw = None
        self._command_timeout = 0.1
        self._last_command = -math.inf
        self._stopped = True
        self._dropped = 0
        self._drop_warning = RateLimitedLog(log, WARNING_INTERVAL)
        self._gripping = False
        self._last_time = 0.0

    def onInitialize(self):
        self._conf = bind_parameters(self, PARAMS)
        self.addInPort("JointGripVel", self._cmd_in)
        self.addOutPort("ThPos", self._thpos_out)
        return RTC.RTC_OK

    def _raw(self):
        return {name: str(holder[0]) for name, holder in self._conf.items()}

    def onActivated(self, ec_id):
        raw = self._raw()
        initial = tuple(raw[k] for k in INITIAL_STATE)
        if self._unit is None or initial != self._built_from:
            try:
                unit, length_unit = build_unit(raw)
            except ValueError as err:
                log.error("%s", err)
                if self._unit is None:
                    return RTC.RTC_ERROR
                log.error("keeping the unit as it is")
            else:
                if self._unit is not None:
                    self._unit.close()
                self._unit, self._length_unit = unit, length_unit
                self._built_from = initial
                log.info("unit built: %r, width %.4g m", unit, unit.read()[1])
        self._live_raw = None
        self._apply_live()
        self._last_command = -math.inf
        self._stopped = True
        self._last_time = time.monotonic()
        while self._cmd_in.isNew():
            self._cmd_in.read()
        return RTC.RTC_OK

    def onDeactivated(self, ec_id):
        if self._unit is not None:
            self._unit.command((0.0,) * self._unit.jointnum, 0.0)
        return RTC.RTC_OK

    def onFinalize(self):
        if self._unit is not None:
            self._unit.close()
        return RTC.RTC_OK

    def _apply_live(self):
        raw = {k: str(self._conf[k][0]) for k in ("object_width", "command_timeout")}
        if raw == self._live_raw:
            return
        self._live_raw = raw
        try:
            object_width, timeout = parse_live(raw, self._length_unit)
            self._unit.object_width = object_width
        except ValueError as err:
            log.error("configuration refused, previous value kept: %s", err)
            return
        self._command_timeout = timeout
        log.info("object between the fingers: %s", "none" if object_width is None
                 else "%.4g m" % object_width)

    def onExecute(self, ec_id):
        now = time.monotonic()
        dt = max(now - self._last_time, 0.0)
        self._last_time = now
        unit = self._unit
        self._apply_live()
        n = unit.jointnum
        while self._cmd_in.isNew():
            values = self._cmd_in.read().data
            try:
                joints, grip = rh.split_joint_grip_vel(values, n, self._length_unit)
                unit.command(joints, grip)
            except rh.PortDataError as err:
                self._dropped += 1
                self._drop_warning.warning(
                    "JointGripVel: dropped a sample: %s; %d dropped since start",
                    err, self._dropped, now=now)
                continue
            self._last_command = now
            self._stopped = False
        if not self._stopped and now - self._last_command > self._command_timeout:
            self._stopped = True
            unit.command((0.0,) * n, 0.0)
            log.warning("no JointGripVel for %.3f s: the unit stops", self._command_timeout)
        unit.step(dt)
        angles, width = unit.read()
        if unit.gripping != self._gripping:
            self._gripping = unit.gripping
            log.info("fingers %s the object at %.4g m", "touch" if self._gripping else "leave",
                     width)
        self._d_thpos.data = rh.join_thpos(angles, width, n, self._length_unit)
        OpenRTM_aist.setTimestamp(self._d_thpos)
        self._thpos_out.write()
        return RTC.RTC_OK


def RHUnitSimInit(manager):
    profile = OpenRTM_aist.Properties(defaults_str=rhunitsim_spec)
    manager.registerFactory(profile, RHUnitSim, OpenRTM_aist.Delete)


def MyModuleInit(manager):
    RHUnitSimInit(manager)
    manager.createComponent(TYPE_NAME)


def main(argv=None):
    """``python -m rh_sim.RHUnitSim -f rtc.conf``."""
    return run_standalone(MyModuleInit, argv)


if __name__ == "__main__":
    sys.exit(main())

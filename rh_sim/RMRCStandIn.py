#!/usr/bin/env python3
"""RMRCStandIn: a joint-velocity source in place of the RMRC component.

Th (jointnum joint angles [rad]) in, JointVel (jointnum joint velocities [rad/s]) out,
every cycle. Configuration (strings; a bad value is logged and the previous one kept):

    jointnum   6     joints                                    (at activation)
    pattern    zero  zero | constant | sine                    (live)
    velocity   0     constant: [rad/s], one for all joints or a comma list
    amplitude  0.05  sine: peak velocity [rad/s]
    period     10.0  sine: period [s]; joint i lags by i/jointnum of a period

The sine moves each joint by at most amplitude * period / 2 pi (0.08 rad by default)
around where it started. Th is only watched (its arrival is logged), as RMRC would use
it for its kinematics.
"""
import logging
import math
import sys
import time

import rh_hardware as rh
from rh_sim import bind_parameters, component_spec, per_joint
from rtmlite.runtime import RTC, OpenRTM_aist, run_standalone

log = logging.getLogger("RMRCStandIn")

TYPE_NAME = "RMRCStandIn"
PARAMS = (("jointnum", "6"), ("pattern", "zero"), ("velocity", "0"),
          ("amplitude", "0.05"), ("period", "10.0"))
PATTERNS = ("zero", "constant", "sine")
LIVE = ("pattern", "velocity", "amplitude", "period")

rmrcstandin_spec = component_spec(TYPE_NAME, "RMRC stand-in: joint velocity source (Th in, "
                                  "JointVel out)", PARAMS)


def parse_pattern(raw, jointnum):
    """(pattern, velocities, amplitude, period) from the live strings; ValueError."""
    pattern = raw["pattern"].strip()
    if pattern not in PATTERNS:
        raise ValueError("pattern=%r: use one of %s" % (pattern, ", ".join(PATTERNS)))
    velocities = per_joint(raw["velocity"], jointnum, "velocity")
    amplitude, period = float(raw["amplitude"]), float(raw["period"])
    if not all(math.isfinite(v) for v in velocities + [amplitude]):
        raise ValueError("velocity and amplitude must be finite")
    if not (math.isfinite(period) and period > 0.0):
        raise ValueError("period=%r: must be > 0" % raw["period"])
    return pattern, velocities, amplitude, period


class RMRCStandIn(OpenRTM_aist.DataFlowComponentBase):
    """Writes joint velocities by pattern; reads Th."""

    def __init__(self, manager):
        OpenRTM_aist.DataFlowComponentBase.__init__(self, manager)
        self._d_th = RTC.TimedDoubleSeq(RTC.Time(0, 0), [])
        self._d_vel = RTC.TimedDoubleSeq(RTC.Time(0, 0), [])
        self._th_in = OpenRTM_aist.InPort("Th", self._d_th)
        self._vel_out = OpenRTM_aist.OutPort("JointVel", self._d_vel)
        self._conf = {}
        self._jointnum = 6
        self._live_raw = None
        self._pattern = ("zero", [0.0] * 6, 0.05, 10.0)
        self._start = 0.0
        self._th_seen = False

    def onInitialize(self):
        self._conf = bind_parameters(self, PARAMS)
        self.addInPort("Th", self._th_in)
        self.addOutPort("JointVel", self._vel_out)
        return RTC.RTC_OK

    def onActivated(self, ec_id):
        try:
            jointnum = rh.check_jointnum(int(self._conf["jointnum"][0]))
        except ValueError as err:
            log.error("jointnum=%r refused: %s", self._conf["jointnum"][0], err)
            return RTC.RTC_ERROR
        if jointnum != self._jointnum:
            self._jointnum = jointnum
            self._pattern = ("zero", [0.0] * jointnum, 0.05, 10.0)
        self._live_raw = None
        self._apply_live()
        self._start = time.monotonic()
        self._th_seen = False
        return RTC.RTC_OK

    def onDeactivated(self, ec_id):
        self._d_vel.data = [0.0] * self._jointnum
        OpenRTM_aist.setTimestamp(self._d_vel)
        self._vel_out.write()
        return RTC.RTC_OK

    def _apply_live(self):
        raw = {k: str(self._conf[k][0]) for k in LIVE}
        if raw == self._live_raw:
            return
        self._live_raw = raw
        try:
            self._pattern = parse_pattern(raw, self._jointnum)
        except ValueError as err:
            log.error("configuration refused, previous pattern kept: %s", err)
            return
        log.info("pattern %s", ", ".join("%s=%s" % (k, raw[k]) for k in LIVE))

    def velocities(self, t):
        """The joint velocities at t seconds after activation."""
        pattern, constant, amplitude, period = self._pattern
        n = self._jointnum
        if pattern == "constant":
            return list(constant)
        if pattern == "sine":
            return [amplitude * math.sin(2.0 * math.pi * (t / period - i / n)) for i in range(n)]
        return [0.0] * n

    def onExecute(self, ec_id):
        self._apply_live()
        while self._th_in.isNew():
            self._th_in.read()
            if not self._th_seen:
                self._th_seen = True
                log.info("Th arriving: %s", list(self._d_th.data))
        self._d_vel.data = self.velocities(time.monotonic() - self._start)
        OpenRTM_aist.setTimestamp(self._d_vel)
        self._vel_out.write()
        return RTC.RTC_OK


def RMRCStandInInit(manager):
    profile = OpenRTM_aist.Properties(defaults_str=rmrcstandin_spec)
    manager.registerFactory(profile, RMRCStandIn, OpenRTM_aist.Delete)


def MyModuleInit(manager):
    RMRCStandInInit(manager)
    manager.createComponent(TYPE_NAME)


def main(argv=None):
    """``python -m rh_sim.RMRCStandIn -f rtc.conf``."""
    return run_standalone(MyModuleInit, argv)


if __name__ == "__main__":
    sys.exit(main())

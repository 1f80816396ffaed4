"""The benchmark's live peer: one component on all four ports of RH_HandCtrlWrapper.

It writes ThPos and JointVel every cycle of its own EC, with a sequence number encoded in
the first joints (three decimal digits per joint, ``digit / 1000`` rad or rad/s: inside
every joint limit and exact through a float), and records when each was sent. It records
every Th and JointGripVel sample when it arrives (in the port's receive callback, not at
the next cycle), with the component's time stamp and the sequence number carried back:
Th carries ThPos's joint angles, JointGripVel JointVel's joint velocities.

Written with the project runtime's OpenRTM API, so it runs on either runtime
(``RH_RTM_RUNTIME``); the benchmark runs it on the project's. On SIGTERM it writes its
recordings to ``--out`` (``.npz``) and exits.

    python -m bench.peer -f rtc.conf --out peer.npz [--jointnum 6] [--width 0.035]
"""
import argparse
import signal
import sys
import threading
import time
from array import array

import numpy as np

from rtmlite.runtime import RTC, OpenRTM_aist

DIGITS = 3           # joints that carry the sequence number
BASE = 1000          # values per joint: digit / BASE

PEER_SPEC = ["implementation_id", "BenchPeer", "type_name", "BenchPeer",
             "description", "benchmark peer of RH_HandCtrlWrapper", "version", "1.0.0",
             "vendor", "RH_HandCtrlWrapper project", "category", "bench",
             "activity_type", "PERIODIC", "kind", "DataFlowComponent", "max_instance", "1",
             "language", "Python", "lang_type", "SCRIPT", ""]


def encode(seq, values, digits):
    """Write seq into values[0:digits] (least significant digit first)."""
    for i in range(digits):
        values[i] = (seq % BASE) / BASE
        seq //= BASE


def decode(values, digits):
    seq, scale = 0, 1
    for i in range(digits):
        seq += round(values[i] * BASE) * scale
        scale *= BASE
    return seq


class Recording:
    """Samples that arrived on one InPort: seq, arrival (monotonic and wall ns), stamp (ns)."""

    def __init__(self, digits):
        self.digits = digits
        self.seq, self.mono, self.wall, self.stamp = (array("q") for _ in range(4))
        self.bad = 0

    def add(self, data):
        mono, wall = time.monotonic_ns(), time.time_ns()
        try:
            seq = decode(data.data, self.digits)
        except (IndexError, TypeError, ValueError, OverflowError):
            self.bad += 1
            return
        self.seq.append(seq)
        self.mono.append(mono)
        self.wall.append(wall)
        self.stamp.append(data.tm.sec * 1_000_000_000 + data.tm.nsec)

    def arrays(self, prefix):
        count = len(self.stamp)  # appended last: every other array has at least as many
        return {prefix + "_" + name: getattr(self, name)[:count]
                for name in ("seq", "mono", "wall", "stamp")}


class _OnReceived(OpenRTM_aist.ConnectorDataListenerT):
    """OpenRTM's data listener: called in the ORB thread that received the sample."""

    def __init__(self, recording):
        self._recording = recording

    def __call__(self, info, data):
        self._recording.add(data)
        return OpenRTM_aist.ConnectorListenerStatus.NO_CHANGE, data


def recording_inport(name, value, recording):
    """An InPort that hands every sample to recording.add as it arrives (ON_RECEIVED)."""
    port = OpenRTM_aist.InPort(name, value)
    port.addConnectorDataListener(OpenRTM_aist.ConnectorDataListenerType.ON_RECEIVED,
                                  _OnReceived(recording))
    return port


class BenchPeer(OpenRTM_aist.DataFlowComponentBase):
    """Writes ThPos/JointVel each cycle, records Th/JointGripVel as they arrive."""

    jointnum = 6
    width = 0.035

    def __init__(self, manager):
        OpenRTM_aist.DataFlowComponentBase.__init__(self, manager)
        n = self.jointnum
        self.digits = min(DIGITS, n)
        self.seq = 0
        self.sent_seq, self.sent_mono, self.sent_wall = array("q"), array("q"), array("q")
        self.th = Recording(self.digits)
        self.jgv = Recording(self.digits)
        self._thpos = RTC.TimedDoubleSeq(RTC.Time(0, 0), [0.0] * n + [self.width])
        self._jointvel = RTC.TimedDoubleSeq(RTC.Time(0, 0), [0.0] * n)
        self._th_in = RTC.TimedDoubleSeq(RTC.Time(0, 0), [])
        self._jgv_in = RTC.TimedDoubleSeq(RTC.Time(0, 0), [])

    def onInitialize(self):
        self._thpos_port = OpenRTM_aist.OutPort("ThPos", self._thpos)
        self._jointvel_port = OpenRTM_aist.OutPort("JointVel", self._jointvel)
        th_port = recording_inport("Th", self._th_in, self.th)
        jgv_port = recording_inport("JointGripVel", self._jgv_in, self.jgv)
        self.addOutPort("ThPos", self._thpos_port)
        self.addOutPort("JointVel", self._jointvel_port)
        self.addInPort("Th", th_port)
        self.addInPort("JointGripVel", jgv_port)
        return RTC.RTC_OK

    def onExecute(self, ec_id):
        seq = self.seq = self.seq + 1
        encode(seq, self._thpos.data, self.digits)
        encode(seq, self._jointvel.data, self.digits)
        self.sent_seq.append(seq)
        self.sent_mono.append(time.monotonic_ns())
        self.sent_wall.append(time.time_ns())
        OpenRTM_aist.setTimestamp(self._thpos)
        self._jointvel.tm = self._thpos.tm
        self._thpos_port.write()
        self._jointvel_port.write()
        return RTC.RTC_OK

    def arrays(self):
        count = len(self.sent_wall)
        out = {"sent_seq": self.sent_seq[:count], "sent_mono": self.sent_mono[:count],
               "sent_wall": self.sent_wall[:count]}
        out.update(self.th.arrays("th"))
        out.update(self.jgv.arrays("jgv"))
        return out


def main(argv=None):
    parser = argparse.ArgumentParser(description="benchmark peer of RH_HandCtrlWrapper")
    parser.add_argument("-f", dest="conf", required=True, help="rtc.conf")
    parser.add_argument("--out", required=True, help="where to write the recordings (.npz)")
    parser.add_argument("--jointnum", type=int, default=6)
    parser.add_argument("--width", type=float, default=0.035, help="ThPos width [m]")
    args = parser.parse_args(argv)
    BenchPeer.jointnum, BenchPeer.width = args.jointnum, args.width
    created = []

    def module_init(manager):
        manager.registerFactory(OpenRTM_aist.Properties(defaults_str=PEER_SPEC), BenchPeer,
                                OpenRTM_aist.Delete)
        created.append(manager.createComponent("BenchPeer"))

    manager = OpenRTM_aist.Manager.init(["bench-peer", "-f", args.conf])
    manager.setModuleInitProc(module_init)
    manager.activateManager()
    manager.runManager(True)
    stop = threading.Event()
    for signum in (signal.SIGTERM, signal.SIGINT):
        signal.signal(signum, lambda *_: stop.set())
    while not stop.wait(0.2):
        pass
    peer = created[0]
    recordings = peer.arrays()
    np.savez(args.out, bad=np.array([peer.th.bad, peer.jgv.bad]),
             **{key: np.frombuffer(value, dtype=np.int64) for key, value in recordings.items()})
    manager.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""What a ComponentObserver costs the component: the ``main`` setup (the unmodified
component with the peer on all four ports, flush, 1 kHz) run once per variant, each in
fresh processes, measuring the EC period (from the JointGripVel time stamps the component
writes each cycle) and the component's CPU over one window:

- ``none``: no observer (the baseline);
- ``rtse``: RTSystemEditor's registration (heartbeat every 1 s, ``observed_status=ALL``,
  port events at most once per second per port), a servant in this process counting calls;
- ``hung``: the same registration, but the servant blocks in ``update_status`` (an observer
  process that stopped answering): the component must notice nothing on its EC.

On a loaded machine those windows mostly show the load; ``--micro`` adds what does not
depend on it: the time of one ``OutPort.write`` (flush, to an InPort in this process) with
no observer and with RTSE's observer attached (best of several rounds), i.e. what the
observer adds to each write on the EC path.

    python -m bench.observer [--duration 20] [--rate 1000] [--micro] [--out observer.json]
"""
import argparse
import json
import shutil
import sys
import tempfile
import threading
import time
import uuid

from omniORB import CORBA
from rtctree.rtc import RTC__POA, SDOPackage

from bench import profile
from bench.cases import Session, Settings, analyse_window
from bench.procs import ProcSampler

VARIANTS = ("none", "rtse", "hung")
RTSE_PROPERTIES = (("observed_status", "ALL"), ("heartbeat.enable", "YES"), ("heartbeat.interval", "1.0"),
                   ("port_profile.send_event.min_interval", "1.0"),
                   ("port_profile.receive_event.min_interval", "1.0"))


class CountingObserver(RTC__POA.ComponentObserver):
    """Counts update_status calls; blocked, it holds the call until released (hung).

    The rtctree stubs' RTC::ComponentObserver: its operation and first six status kinds are
    OpenRTM::ComponentObserver's, so the component's calls are the ones RTSE receives."""

    def __init__(self, hung):
        self.calls = 0
        self._release = threading.Event()
        if not hung:
            self._release.set()

    def update_status(self, status_kind, hint):
        self.calls += 1
        self._release.wait()

    def release(self):
        self._release.set()


def attach(link, rtc, hung):
    poa = link.orb.resolve_initial_references("RootPOA")
    poa._get_the_POAManager().activate()
    servant = CountingObserver(hung)
    poa.activate_object(servant)
    props = [SDOPackage.NameValue(k, CORBA.Any(CORBA.TC_string, v)) for k, v in RTSE_PROPERTIES]
    profile_ = SDOPackage.ServiceProfile(str(uuid.uuid4()), "IDL:OpenRTM/ComponentObserver:1.0", props,
                                         servant._this())
    if not rtc.get_configuration().add_service_profile(profile_):
        raise RuntimeError("add_service_profile answered false")
    return servant


def run(settings, variant):
    session = Session(settings, "embedded", sys.executable, "observer-" + variant)
    observer = None
    with session:
        if variant != "none":
            observer = attach(session.link, session.refs["comp"], hung=variant == "hung")
        time.sleep(settings.warmup)
        session.check_alive()
        sampler = ProcSampler(session.comp.pid, settings.sample_interval, profile.thread_names(session.comp.pid))
        with sampler:
            start = time.time_ns()
            time.sleep(settings.duration)
            end = time.time_ns()
        session.check_alive()
        if observer is not None:
            observer.release()
    window = analyse_window(session.recordings, start, end, settings.rate)
    resources = sampler.result()
    resources.pop("series", None)
    return {"variant": variant, "observer_calls": observer.calls if observer else 0,
            "output_timing": window["output_timing"], "cpu_pct": resources["cpu_pct"],
            "threads": resources["threads"][:6]}


def micro(writes=20000, rounds=7):
    """Seconds per OutPort.write without and with an observer (min over rounds)."""
    from rtctree.rtc import RTC

    from rtmlite import orb
    from rtmlite.dataports import InPort, OutPort
    from rtmlite.observer import ObserverHub
    orb.init(["-ORBendPoint", "giop:tcp:127.0.0.1:"])
    value = RTC.TimedDoubleSeq(RTC.Time(0, 0), [0.0] * 7)
    out, inp = OutPort("JointGripVel", value), InPort("in", RTC.TimedDoubleSeq(RTC.Time(0, 0), []))
    out.setOwner(None, "Bench0")
    inp.setOwner(None, "Peer0")
    props = [SDOPackage.NameValue(k, CORBA.Any(CORBA.TC_string, v)) for k, v in (
        ("dataport.dataflow_type", "push"), ("dataport.interface_type", "corba_cdr"),
        ("dataport.subscription_type", "flush"))]
    code, _ = out.getPortRef().connect(RTC.ConnectorProfile("c", "", [out.getPortRef(), inp.getPortRef()], props))
    assert code == RTC.RTC_OK
    hub = ObserverHub(lambda: [out, inp])

    def per_write():
        best = float("inf")
        for _ in range(rounds):
            start = time.perf_counter()
            for _ in range(writes):
                out.write()
            best = min(best, (time.perf_counter() - start) / writes)
        return best
    alone = per_write()
    poa = orb.poa()
    servant = CountingObserver(hung=False)
    poa.activate_object(servant)
    props = [SDOPackage.NameValue(k, CORBA.Any(CORBA.TC_string, v)) for k, v in RTSE_PROPERTIES]
    assert hub.add(SDOPackage.ServiceProfile("bench", "IDL:OpenRTM/ComponentObserver:1.0", props, servant._this()))
    observed = per_write()
    hub.remove_all()
    out.finalize()
    inp.finalize()
    return {"write_us": alone * 1e6, "write_with_observer_us": observed * 1e6,
            "added_us": (observed - alone) * 1e6, "observer_calls": servant.calls}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--rate", type=float, default=1000.0)
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--micro", action="store_true", help="also time OutPort.write in this process")
    parser.add_argument("--out", default="observer.json")
    args = parser.parse_args(argv)
    if args.micro:
        m = micro()
        print("OutPort.write (flush, local InPort): %.2f us alone, %.2f us with RTSE's observer "
              "(+%.2f us; %d observer calls)" % (m["write_us"], m["write_with_observer_us"], m["added_us"],
                                                 m["observer_calls"]))
    workdir = tempfile.mkdtemp(prefix="bench-observer-")
    settings = Settings(duration=args.duration, rate=args.rate, workdir=workdir)
    results = [run(settings, v.strip()) for v in args.variants.split(",") if v.strip()]
    with open(args.out, "w") as f:
        json.dump({"micro": m if args.micro else None, "windows": results}, f, indent=1)
    print("%-6s %8s %9s %9s %9s %8s %7s" % ("variant", "calls", "p50 ms", "p99 ms", "max ms", "overrun%", "CPU %"))
    for r in results:
        t = r["output_timing"]
        print("%-6s %8d %9.3f %9.3f %9.3f %8.3f %7.1f" % (
            r["variant"], r["observer_calls"], t["period_ms"]["p50"], t["period_ms"]["p99"],
            t["period_ms"]["max"], t["overrun_pct"], r["cpu_pct"]))
    shutil.rmtree(workdir, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""rtmlite core: the component servant (RTObject/SDO), its periodic EC, the state machine
and the Configuration interface, driven through object references on a loopback ORB."""
import logging
import math
import os
import resource
import shutil
import subprocess
import sys
import textwrap
import threading
import time

import pytest
from hypothesis import given, strategies as st
from omniORB import CORBA
from rtctree.rtc import RTC, RTC__POA, SDOPackage

from rtmlite import orb
from rtmlite.config import ConfigAdmin, string_to
from rtmlite.properties import Properties
from rtmlite.rtobject import DataFlowComponentBase
from rtsupport import REPO, child_env, wait_until

EC_CALLBACKS = ("onStartup", "onShutdown", "onActivated", "onDeactivated", "onAborting", "onError",
                "onReset", "onExecute", "onStateUpdate", "onRateChanged")


@pytest.fixture(scope="module", autouse=True)
def loopback_orb():
    orb.init(["-ORBendPoint", "giop:tcp:127.0.0.1:"])


class StandInManager:
    """What a component needs of the Manager: notifyFinalized."""

    def __init__(self):
        self.finalized = []

    def notifyFinalized(self, comp):
        self.finalized.append((comp.getInstanceName(), threading.current_thread().name))


class Recorder(DataFlowComponentBase):
    """Records (callback, ec_id, thread name); behaviour per callback from self.results:
    a ReturnCode_t to return, an exception instance to raise, or a callable(ec_id)."""

    def __init__(self, manager):
        super().__init__(manager)
        self.calls = []
        self.results = {}
        self.gain = [1.5]
        self.count = [3]
        self.name = ["abc"]
        self.flag = [False]
        self.vec = [[1.0, 2.0]]
        self.seen_in_execute = []
        self.refuse = {}

    def _record(self, name, ec_id=None):
        self.calls.append((name, ec_id, threading.current_thread().name))
        result = self.results.get(name, RTC.RTC_OK)
        if isinstance(result, BaseException):
            raise result
        return result(ec_id) if callable(result) else result

    def names(self, *only):
        return [c[0] for c in self.calls if not only or c[0] in only]

    def onInitialize(self):
        for name, var, default in (("gain", self.gain, "1.5"), ("count", self.count, "3"),
                                   ("name", self.name, "abc"), ("flag", self.flag, "false"),
                                   ("vec", self.vec, "1.0,2.0")):
            assert self.bindParameter(name, var, default)
        return self._record("onInitialize")

    def onFinalize(self):
        return self._record("onFinalize")

    def onExecute(self, ec_id):
        self.seen_in_execute.append(self.gain[0])
        return self._record("onExecute", ec_id)

    def onConfigurationValue(self, name, value_str):
        return self.refuse.get((name, value_str))


for _name in EC_CALLBACKS:
    if _name != "onExecute":
        setattr(Recorder, _name, lambda self, ec_id, _n=_name: self._record(_n, ec_id))


@pytest.fixture
def make():
    """make(cls=Recorder, rate=200, **props) -> (component, its objref); exited at teardown."""
    made = []

    def factory(cls=Recorder, name=None, rate=200, conf=None, **props):
        manager = StandInManager()
        comp = cls(manager)
        comp.manager = manager
        p = Properties()
        props = {key.replace("__", "."): value for key, value in props.items()}
        for key, value in dict({"type_name": "Recorder", "category": "Test", "vendor": "rtmlite",
                                "version": "1.0.0", "description": "records callbacks",
                                "exec_cxt.periodic.rate": str(rate)}, **props, **(conf or {})).items():
            p.setProperty(key, value)
        comp.setProperties(p)
        comp.setInstanceName(name or "Recorder%d" % len(made))
        made.append(comp)
        assert comp.initialize() == RTC.RTC_OK
        return comp, orb.orb().string_to_object(orb.orb().object_to_string(comp.getObjRef()))

    yield factory
    for comp in made:
        comp.exit()


def ec_of(ref):
    return ref.get_owned_contexts()[0]


def string_any(value):
    return CORBA.Any(CORBA.TC_string, value)


def conf_set(set_id, **values):
    return SDOPackage.ConfigurationSet(set_id, "", [SDOPackage.NameValue(k, string_any(v)) for k, v in values.items()])


def set_dict(cs):
    return {nv.name: nv.value.value() for nv in cs.configuration_data}


def nv_dict(nvlist):
    return {nv.name: nv.value.value() for nv in nvlist}


# --- profile, SDO, contexts -------------------------------------------------------------

def test_component_profile_is_what_tools_read(make):
    comp, ref = make(name="Probe0", **{"conf__default__gain": "2.0"})
    prof = ref.get_component_profile()
    assert (prof.instance_name, prof.type_name, prof.description, prof.version, prof.vendor,
            prof.category) == ("Probe0", "Recorder", "records callbacks", "1.0.0", "rtmlite", "Test")
    assert prof.parent is None and prof.port_profiles == []
    props = {nv.name: nv.value for nv in prof.properties}
    assert all(v.typecode().kind() == CORBA.tk_string for v in props.values())
    assert props["conf.default.gain"].value() == "2.0"
    assert props["exec_cxt.periodic.rate"].value() == "200"
    assert props["exec_cxt.sync_transition"].value() == "YES"
    assert ref._is_a("IDL:openrtm.aist.go.jp/OpenRTM/DataFlowComponent:1.0")
    assert ref._is_a("IDL:omg.org/RTC/RTObject:1.0") and ref._is_a("IDL:org.omg/SDOPackage/SDO:1.0")
    assert ref.get_sdo_id() == "Probe0" and ref.get_sdo_type() == "records callbacks"
    assert ref.get_device_profile().device_type == "" and ref.get_device_profile().properties == []
    assert ref.get_service_profiles() == [] and ref.get_status_list() == []
    assert ref.get_organizations() == [] and ref.get_owned_organizations() == []
    assert ref.get_ports() == []
    assert ref.get_configuration()._is_a("IDL:org.omg/SDOPackage/Configuration:1.0")
    assert ref.get_configuration().add_service_profile(
        SDOPackage.ServiceProfile("obs", "IDL:RTC/ComponentObserver:1.0", [], None)) is False


def test_owned_context_handles_and_liveness(make):
    comp, ref = make()
    owned = ref.get_owned_contexts()
    assert len(owned) == 1 and ref.get_participating_contexts() == []
    assert ref.get_context_handle(owned[0]) == 0 and ref.is_alive(owned[0])
    assert ref.get_context(0)._is_equivalent(owned[0])
    assert ref.get_context(1) is None and ref.get_context(1000) is None
    assert ref.detach_context(0) == RTC.BAD_PARAMETER and ref.detach_context(1000) == RTC.BAD_PARAMETER
    assert ref.finalize() == RTC.PRECONDITION_NOT_MET
    assert comp.getExecutionContext(0)._is_equivalent(owned[0])


def test_ec_profile_and_kind(make):
    comp, ref = make(rate=250)
    ec = ec_of(ref)
    assert ec._is_a("IDL:omg.org/RTC/ExecutionContextService:1.0")
    prof = ec.get_profile()
    assert prof.kind == RTC.PERIODIC and prof.rate == 250.0 and prof.participants == []
    assert prof.owner._is_equivalent(ref)
    props = nv_dict(prof.properties)
    assert props["type"] == "PeriodicExecutionContext" and props["rate"] == "250"
    assert props["sync_transition"] == "YES" and props["transition_timeout"] == "0.5"
    assert {"stats.ticks", "stats.overruns", "stats.skipped", "stats.max_lateness_us"} <= set(props)
    assert ec.get_kind() == RTC.PERIODIC and ec.is_running() and ec.get_rate() == 250.0


# --- lifecycle: §2.1 action table and tick order, §2.2 results, §2.3 threads ---------

def test_initialize_runs_startup_in_the_caller_thread(make):
    comp, ref = make()
    main = threading.current_thread().name
    assert comp.calls[:2] == [("onInitialize", None, main), ("onStartup", 0, main)]
    assert ec_of(ref).get_component_state(ref) == RTC.INACTIVE_STATE


def test_activation_tick_runs_activated_execute_state_update_on_the_ec_thread(make):
    comp, ref = make()
    ec = ec_of(ref)
    assert ec.activate_component(ref) == RTC.RTC_OK
    assert ec.get_component_state(ref) == RTC.ACTIVE_STATE   # synchronous: no polling needed
    wait_until(lambda: comp.names().count("onStateUpdate") >= 3, what="three ticks")
    ticking = comp.calls[2:]
    assert [c[0] for c in ticking[:4]] == ["onActivated", "onExecute", "onStateUpdate", "onExecute"]
    assert {c[2] for c in ticking} == {"rtmlite-Recorder0.ec0"}
    assert {c[1] for c in ticking} == {0}
    assert ec.activate_component(ref) == RTC.PRECONDITION_NOT_MET
    assert ec.reset_component(ref) == RTC.PRECONDITION_NOT_MET
    assert ec.deactivate_component(ref) == RTC.RTC_OK
    assert ec.get_component_state(ref) == RTC.INACTIVE_STATE
    assert comp.names()[-1] == "onDeactivated"
    settled = len(comp.calls)
    ticks = comp.getExecutionContextStats()["ticks"]
    wait_until(lambda: comp.getExecutionContextStats()["ticks"] > ticks + 5, what="more ticks")
    assert len(comp.calls) == settled           # INACTIVE: no actions at all
    assert ec.deactivate_component(ref) == RTC.PRECONDITION_NOT_MET


def test_requests_for_a_foreign_component_are_bad_parameter(make):
    comp_a, ref_a = make()
    comp_b, ref_b = make()
    ec = ec_of(ref_a)
    for op in (ec.activate_component, ec.deactivate_component, ec.reset_component):
        assert op(ref_b) == RTC.BAD_PARAMETER
    assert ec.get_component_state(ref_b) == RTC.CREATED_STATE


def test_exception_in_on_execute_goes_to_error_and_logs_one_traceback(make, caplog):
    comp, ref = make()
    ec = ec_of(ref)
    comp.results["onExecute"] = RuntimeError("boom")
    with caplog.at_level(logging.ERROR, logger="rtmlite"):
        assert ec.activate_component(ref) == RTC.PRECONDITION_NOT_MET   # first onExecute failed
        wait_until(lambda: ec.get_component_state(ref) == RTC.ERROR_STATE, what="ERROR")
        wait_until(lambda: comp.names().count("onError") >= 3, what="onError ticks")
    after_start = comp.names()[2:]
    assert after_start[:6] == ["onActivated", "onExecute", "onDeactivated", "onAborting", "onError", "onError"]
    tracebacks = [r for r in caplog.records if r.exc_info]
    assert len(tracebacks) == 1 and "onExecute" in tracebacks[0].getMessage()
    assert "boom" in caplog.text and "goes to ERROR" in caplog.text
    # reset: on_reset on the EC thread, then INACTIVE; activation works again
    comp.results["onExecute"] = RTC.RTC_OK
    assert ec.reset_component(ref) == RTC.RTC_OK
    assert ec.get_component_state(ref) == RTC.INACTIVE_STATE
    assert comp.calls[-1][0] == "onReset" and comp.calls[-1][2].startswith("rtmlite-")
    assert ec.activate_component(ref) == RTC.RTC_OK


@pytest.mark.parametrize("callback, value", [
    ("onActivated", RTC.RTC_ERROR), ("onActivated", ValueError("bad")), ("onExecute", None),
    ("onExecute", RTC.BAD_PARAMETER), ("onStateUpdate", RTC.RTC_ERROR), ("onStateUpdate", 0)])
def test_failing_callbacks_that_move_to_error(make, callback, value, caplog):
    # a slow EC leaves 0.2 s between the failing tick and the one that enters ERROR: the
    # answer must wait for the latter, so the state read right after it agrees (as OpenRTM)
    comp, ref = make(rate=5, exec_cxt__transition_timeout="10")
    ec = ec_of(ref)
    comp.results[callback] = value
    assert ec.activate_component(ref) == RTC.PRECONDITION_NOT_MET
    assert ec.get_component_state(ref) == RTC.ERROR_STATE
    names = comp.names()
    failed = names.index(callback)
    assert names[failed + 1:failed + 4] == ["onDeactivated", "onAborting", "onError"]
    if callback == "onActivated":
        assert "onExecute" not in names          # the failing tick runs no do/post-do
    if value is None or value == 0:
        assert "not an RTC.ReturnCode_t" in caplog.text


@pytest.mark.parametrize("callback", ["onDeactivated", "onAborting", "onError", "onStartup"])
def test_ignored_return_codes(make, callback):
    comp, ref = make()
    ec = ec_of(ref)
    comp.results[callback] = RTC.RTC_ERROR
    assert ec.activate_component(ref) == RTC.RTC_OK
    assert ec.deactivate_component(ref) == RTC.RTC_OK
    assert ec.get_component_state(ref) == RTC.INACTIVE_STATE
    comp.results["onExecute"] = RTC.RTC_ERROR
    assert ec.activate_component(ref) == RTC.PRECONDITION_NOT_MET
    wait_until(lambda: comp.names().count("onError") >= 2, what="onError twice")
    assert ec.get_component_state(ref) == RTC.ERROR_STATE


def test_failing_reset_stays_in_error(make):
    comp, ref = make()
    ec = ec_of(ref)
    comp.results["onExecute"] = RTC.RTC_ERROR
    comp.results["onReset"] = RTC.RTC_ERROR
    ec.activate_component(ref)
    wait_until(lambda: ec.get_component_state(ref) == RTC.ERROR_STATE, what="ERROR")
    assert ec.reset_component(ref) == RTC.RTC_ERROR
    assert ec.get_component_state(ref) == RTC.ERROR_STATE
    n = comp.names().count("onError")
    wait_until(lambda: comp.names().count("onError") > n, what="still onError")
    comp.results["onReset"] = RTC.RTC_OK
    assert ec.reset_component(ref) == RTC.RTC_OK


def test_deactivating_itself_from_on_execute_is_asynchronous(make):
    comp, ref = make()
    ec = ec_of(ref)
    results = []
    comp.results["onExecute"] = lambda ec_id: results.append(comp.deactivate(ec_id)) or RTC.RTC_OK
    assert ec.activate_component(ref) == RTC.RTC_OK
    wait_until(lambda: ec.get_component_state(ref) == RTC.INACTIVE_STATE, what="INACTIVE")
    assert results[0] == RTC.RTC_OK and comp.names()[-1] == "onDeactivated"


def test_sync_transition_off_returns_at_once(make):
    comp, ref = make(rate=2, exec_cxt__sync_transition="NO")
    ec = ec_of(ref)
    assert ec.activate_component(ref) == RTC.RTC_OK
    wait_until(lambda: ec.get_component_state(ref) == RTC.ACTIVE_STATE, what="ACTIVE")


def test_timeout_when_the_ec_cannot_tick(make):
    comp, ref = make(rate=1, exec_cxt__transition_timeout="0.1")
    ec = ec_of(ref)
    wait_until(lambda: comp.getExecutionContextStats()["ticks"] >= 1, what="first tick")
    assert ec.activate_component(ref) == RTC.RTC_ERROR      # next tick is ~1 s away
    wait_until(lambda: ec.get_component_state(ref) == RTC.ACTIVE_STATE, what="late activation")


# --- the EC: rate, start/stop, scheduling ---------------------------------------------------

def test_set_rate_calls_on_rate_changed_in_the_caller_thread(make):
    comp, ref = make(rate=100)
    ec = ec_of(ref)
    assert ec.set_rate(20.0) == RTC.RTC_OK
    assert comp.calls[-1] == ("onRateChanged", 0, threading.current_thread().name)
    assert ec.get_rate() == 20.0 and nv_dict(ec.get_profile().properties)["rate"] == "20"
    assert ec.get_profile().rate == 20.0
    for bad in (-1.0, 0.0, float("nan"), float("inf")):
        assert ec.set_rate(bad) == RTC.BAD_PARAMETER
    assert ec.get_rate() == 20.0
    assert comp.getExecutionRate(0) == 20.0


def test_set_rate_takes_effect_without_waiting_for_a_long_period(make):
    comp, ref = make(rate=0.2)               # one tick every 5 s
    ec = ec_of(ref)
    wait_until(lambda: comp.getExecutionContextStats()["ticks"] >= 1, what="first tick")
    assert ec.set_rate(200.0) == RTC.RTC_OK
    wait_until(lambda: comp.getExecutionContextStats()["ticks"] >= 20, timeout=2, what="fast ticks")


def test_failing_on_rate_changed_moves_an_active_component_to_error(make):
    comp, ref = make()
    ec = ec_of(ref)
    assert ec.activate_component(ref) == RTC.RTC_OK
    comp.results["onRateChanged"] = RTC.RTC_ERROR
    assert ec.set_rate(50.0) == RTC.RTC_ERROR
    wait_until(lambda: ec.get_component_state(ref) == RTC.ERROR_STATE, what="ERROR")


def test_stop_and_start(make):
    comp, ref = make()
    ec = ec_of(ref)
    main = threading.current_thread().name
    assert ec.start() == RTC.PRECONDITION_NOT_MET
    assert ec.stop() == RTC.RTC_OK and not ec.is_running()
    assert comp.calls[-1] == ("onShutdown", 0, main)
    assert ec.stop() == RTC.PRECONDITION_NOT_MET
    ticks = comp.getExecutionContextStats()["ticks"]
    assert ec.activate_component(ref) == RTC.PRECONDITION_NOT_MET
    assert comp.getExecutionContextStats()["ticks"] == ticks          # really stopped
    assert ec.start() == RTC.RTC_OK and ec.is_running()
    assert comp.calls[-1] == ("onStartup", 0, main)
    assert ec.activate_component(ref) == RTC.RTC_OK


def test_absolute_deadlines_do_not_drift(make):
    comp, ref = make(rate=200)
    ec = ec_of(ref)
    ec.stop()
    ec.start()
    t0 = time.monotonic()
    time.sleep(1.0)     # measuring a duration, not synchronising
    stats = comp.getExecutionContextStats()
    elapsed = time.monotonic() - t0
    slots = stats["ticks"] + stats["skipped"]
    assert abs(slots - elapsed * 200) <= 3, (stats, elapsed)


def test_overrun_is_counted_and_skips_missed_slots_without_a_burst(make):
    comp, ref = make(rate=100)
    ec = ec_of(ref)
    starts = []

    def slow(ec_id):
        starts.append(time.monotonic())
        if len(starts) == 3:
            time.sleep(0.055)               # 5.5 periods in one tick
        return RTC.RTC_OK
    comp.results["onExecute"] = slow
    assert ec.activate_component(ref) == RTC.RTC_OK
    wait_until(lambda: len(starts) >= 8, what="ticks after the overrun")
    stats = comp.getExecutionContextStats()
    assert stats["overruns"] >= 1 and stats["skipped"] >= 4 and stats["max_tick_us"] > 50000
    gaps = [b - a for a, b in zip(starts[3:], starts[4:8], strict=False)]
    assert min(gaps) > 0.004, gaps          # one catch-up tick at most, then the 10 ms grid
    props = nv_dict(ec.get_profile().properties)
    assert int(props["stats.overruns"]) >= 1


def test_max_catchup_runs_that_many_missed_slots_late_then_keeps_the_grid(make):
    comp, ref = make(rate=100, exec_cxt__periodic__max_catchup="3")
    ec = ec_of(ref)
    starts = []

    def slow(ec_id):
        starts.append(time.monotonic())
        if len(starts) == 3:
            time.sleep(0.055)               # 5.5 periods in one tick: 4 slots missed completely
        return RTC.RTC_OK
    comp.results["onExecute"] = slow
    before = comp.getExecutionContextStats()["skipped"]
    assert ec.activate_component(ref) == RTC.RTC_OK
    wait_until(lambda: len(starts) >= 10, what="ticks after the overrun")
    stats = comp.getExecutionContextStats()
    assert stats["skipped"] - before == 1                     # 4 missed, 3 caught up
    gaps = [b - a for a, b in zip(starts[3:], starts[4:9], strict=False)]
    assert max(gaps[:3]) < 0.004, gaps      # the next tick and 3 catch-up ticks back to back
    assert min(gaps[4:]) > 0.006, gaps      # then the 10 ms grid again
    assert nv_dict(ec.get_profile().properties)["max_catchup"] == "3"


@pytest.mark.parametrize("key, value, message", [
    ("periodic.max_catchup", "-1", "max_catchup must be a whole number"),
    ("periodic.max_catchup", "lots", "max_catchup 'lots' is not a whole number"),
    ("periodic.priority", "0", "priority 0 is outside 1..99"),
    ("periodic.priority", "high", "priority 'high' is not a whole number"),
    ("periodic.policy", "idle", "policy 'idle' is not one of fifo, rr"),
    ("cpu_affinity", "0,x", "exec_cxt.cpu_affinity '0,x': 'x' is not a CPU number")])
def test_bad_ec_scheduling_options_are_refused_with_a_message(caplog, key, value, message):
    comp = Recorder(None)
    p = Properties()
    p.setProperty("exec_cxt." + key, value)
    comp.setProperties(p)
    assert comp.initialize() == RTC.BAD_PARAMETER
    assert message in caplog.text


def _ec_thread_id(comp):
    name = "rtmlite-%s.ec0" % comp.getInstanceName()
    tid, = [t.native_id for t in threading.enumerate() if t.name == name]
    return tid


def _may_use_real_time():
    return os.geteuid() == 0 or resource.getrlimit(resource.RLIMIT_RTPRIO)[0] >= 5


@pytest.mark.skipif(not _may_use_real_time(), reason="needs root or an rtprio limit >= 5")
def test_priority_puts_the_ec_thread_in_the_real_time_class(make):
    comp, ref = make(rate=100, exec_cxt__periodic__priority="5", exec_cxt__periodic__policy="rr")
    wait_until(lambda: nv_dict(ec_of(ref).get_profile().properties)["scheduling"] == "rr 5",
               what="the EC thread's scheduling")
    tid = _ec_thread_id(comp)
    assert os.sched_getscheduler(tid) == os.SCHED_RR and os.sched_getparam(tid).sched_priority == 5
    assert os.sched_getscheduler(threading.get_native_id()) == os.SCHED_OTHER   # only the EC


@pytest.mark.skipif(shutil.which("setpriv") is None, reason="needs setpriv (util-linux)")
def test_priority_without_the_privilege_runs_at_normal_priority_and_says_so(tmp_path):
    """A process that may not use real-time scheduling: no CAP_SYS_NICE, rtprio limit 0."""
    script = tmp_path / "unprivileged.py"
    script.write_text(textwrap.dedent("""
        import logging, os, resource, sys, time
        resource.setrlimit(resource.RLIMIT_RTPRIO, (0, 0))
        logging.basicConfig(level=logging.INFO, stream=sys.stdout)
        from rtmlite import orb
        from rtmlite.ec import PeriodicExecutionContext
        orb.init(["-ORBendPoint", "giop:tcp:127.0.0.1:"])
        ec = PeriodicExecutionContext(100, priority=10, name="probe")
        ec.start()
        time.sleep(0.2)
        print("scheduling:", ec._scheduling, os.sched_getscheduler(ec._thread.native_id))
        ec.stop()
        """))
    out = subprocess.run(["setpriv", "--bounding-set=-sys_nice", sys.executable, str(script)],
                         capture_output=True, text=True, timeout=60, env=child_env(), cwd=REPO)
    assert out.returncode == 0, out.stderr
    assert "cannot run the execution context at FIFO priority 10" in out.stdout
    assert "scheduling: normal (fifo 10 refused) %d" % os.SCHED_OTHER in out.stdout


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two CPUs to tell a bound thread")
def test_cpu_affinity_binds_the_ec_thread_only(make):
    allowed = os.sched_getaffinity(0)
    cpu = max(allowed)
    comp, ref = make(rate=100, exec_cxt__cpu_affinity=str(cpu))
    tid = _ec_thread_id(comp)
    wait_until(lambda: os.sched_getaffinity(tid) == {cpu}, what="the EC thread bound")
    assert os.sched_getaffinity(0) == allowed                     # this thread: not bound


def test_cpu_affinity_on_a_cpu_not_available_warns_and_runs_unbound(make, caplog):
    allowed = os.sched_getaffinity(0)
    absent = max(allowed) + 1
    comp, ref = make(rate=100, exec_cxt__cpu_affinity="%d" % absent)
    wait_until(lambda: "not available to this process" in caplog.text, what="the warning")
    assert "exec_cxt.cpu_affinity: CPU %d not available" % absent in caplog.text
    assert os.sched_getaffinity(_ec_thread_id(comp)) == allowed
    starts = []
    comp.results["onExecute"] = lambda ec_id: starts.append(1) or RTC.RTC_OK
    assert ec_of(ref).activate_component(ref) == RTC.RTC_OK
    wait_until(lambda: len(starts) >= 5, what="ticks on the unbound EC")


def test_1khz_median_period_and_switch_interval(make):
    import sys
    comp, ref = make(rate=1000)
    assert sys.getswitchinterval() <= 1e-4        # lowered so a busy thread cannot hold the GIL 5 ms
    starts = []
    comp.results["onExecute"] = lambda ec_id: starts.append(time.monotonic()) or RTC.RTC_OK
    assert ec_of(ref).activate_component(ref) == RTC.RTC_OK
    wait_until(lambda: len(starts) >= 1001, what="1000 ticks")
    gaps = sorted(b - a for a, b in zip(starts[:1000], starts[1:1001], strict=True))
    assert abs(gaps[500] - 0.001) < 50e-6, gaps[500]
    stats = comp.getExecutionContextStats()
    assert stats["max_tick_us"] > 0 and stats["mean_lateness_us"] >= 0


@pytest.mark.filterwarnings("ignore::pytest.PytestUnhandledThreadExceptionWarning")   # SystemExit, on purpose
def test_system_exit_in_a_callback_stops_the_ec_with_a_message(make, caplog):
    comp, ref = make()
    ec = ec_of(ref)
    comp.results["onExecute"] = SystemExit(3)
    ec.activate_component(ref)
    wait_until(lambda: not ec.is_running(), what="EC stopped")
    assert "ended unexpectedly" in caplog.text
    comp.results["onExecute"] = RTC.RTC_OK
    assert ec.start() == RTC.RTC_OK and ec.get_component_state(ref) == RTC.ACTIVE_STATE


class Empty(DataFlowComponentBase):
    def onExecute(self, ec_id):
        return RTC.RTC_OK


def test_the_tick_path_allocates_nothing(make):
    """pre/do/post of an ACTIVE member with an empty onExecute: no memory kept, ~none used."""
    import tracemalloc
    comp, ref = make(cls=Empty)
    ec = comp._owned[0]
    assert ec.activate_component(ref) == RTC.RTC_OK
    ec.stop()
    (member,) = ec._members

    def ticks(n):
        for _ in range(n):
            member.pre()
            member.do()
            member.post()
    ticks(100)
    tracemalloc.start()
    try:
        before, _ = tracemalloc.get_traced_memory()
        ticks(5000)
        after, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert after - before <= 0 and peak - before < 1024, (after - before, peak - before)
    assert member.curr == RTC.ACTIVE_STATE


# --- joining a foreign EC ---------------------------------------------------------------------

def test_add_and_remove_component(make):
    comp_a, ref_a = make()
    comp_b, ref_b = make()
    ec_a = ec_of(ref_a)
    assert ec_a.add_component(ref_b) == RTC.RTC_OK
    assert ec_a.add_component(ref_b) == RTC.BAD_PARAMETER
    part = ref_b.get_participating_contexts()
    assert len(part) == 1 and part[0]._is_equivalent(ec_a)
    assert ref_b.get_context_handle(ec_a) == 1000 and ref_b.is_alive(ec_a)
    assert [p._is_equivalent(ref_b) for p in ec_a.get_profile().participants] == [True]
    assert comp_b.calls[-1][0] == "onStartup"        # on_startup only at start
    assert ec_a.activate_component(ref_b) == RTC.RTC_OK
    wait_until(lambda: "onExecute" in comp_b.names(), what="B ticked by A's EC")
    ticked = [c for c in comp_b.calls if c[0] == "onExecute"]
    assert ticked[0][1] == 1000 and ticked[0][2] == "rtmlite-Recorder0.ec0"
    assert ec_of(ref_b).get_component_state(ref_b) == RTC.INACTIVE_STATE
    assert ec_a.deactivate_component(ref_b) == RTC.RTC_OK
    assert ec_a.remove_component(ref_b) == RTC.RTC_OK
    assert ref_b.get_participating_contexts() == [] and not ref_b.is_alive(ec_a)
    assert ec_a.remove_component(ref_b) == RTC.BAD_PARAMETER
    assert ec_a.remove_component(ref_a) == RTC.BAD_PARAMETER     # the owner stays


def test_exit_of_a_participant_leaves_the_foreign_ec(make):
    comp_a, ref_a = make()
    comp_b, ref_b = make()
    ec_a = ec_of(ref_a)
    ec_a.add_component(ref_b)
    assert ec_a.activate_component(ref_b) == RTC.RTC_OK
    assert ref_b.exit() == RTC.RTC_OK
    assert ec_a.get_profile().participants == []
    assert "onDeactivated" in comp_b.names() and comp_b.names()[-2:] == ["onFinalize", "onShutdown"]


# --- exit (§2.6) --------------------------------------------------------------------------------

def test_exit_from_active(make):
    comp, ref = make()
    ec = ec_of(ref)
    ec.activate_component(ref)
    main = threading.current_thread().name
    assert ref.exit() == RTC.RTC_OK
    tail = comp.calls[-3:]
    assert [c[0] for c in tail] == ["onDeactivated", "onFinalize", "onShutdown"]
    assert tail[0][2].startswith("rtmlite-") and tail[1][2] == main and tail[2][2] == main
    assert comp.manager.finalized == [("Recorder0", main)]
    assert comp.exit() == RTC.RTC_OK                      # already exiting
    with pytest.raises(CORBA.OBJECT_NOT_EXIST):
        ref.get_component_profile()
    with pytest.raises(CORBA.OBJECT_NOT_EXIST):
        ec.get_rate()


def test_exit_from_error_resets_first(make):
    comp, ref = make()
    ec = ec_of(ref)
    comp.results["onExecute"] = RTC.RTC_ERROR
    ec.activate_component(ref)
    wait_until(lambda: ec.get_component_state(ref) == RTC.ERROR_STATE, what="ERROR")
    assert ref.exit() == RTC.RTC_OK
    assert comp.names()[-3:] == ["onReset", "onFinalize", "onShutdown"]


def test_exit_from_a_callback_on_the_ec_thread(make):
    comp, ref = make()
    comp.results["onExecute"] = lambda ec_id: comp.exit()
    assert ec_of(ref).activate_component(ref) == RTC.RTC_OK
    wait_until(lambda: comp.manager.finalized, what="finalized")
    assert comp.names()[-3:] == ["onDeactivated", "onFinalize", "onShutdown"]


def test_exit_before_initialize_and_failed_initialize():
    manager = StandInManager()
    comp = Recorder(manager)
    assert comp.exit() == RTC.PRECONDITION_NOT_MET
    comp.results["onInitialize"] = RTC.RTC_ERROR
    assert comp.initialize() == RTC.RTC_ERROR
    assert "onStartup" not in comp.names() and not comp.getExecutionContext(0).is_running()
    assert comp.exit() == RTC.RTC_OK and len(manager.finalized) == 1


def test_bad_rate_is_refused_with_a_message(caplog):
    comp = Recorder(None)
    p = Properties()
    p.setProperty("exec_cxt.periodic.rate", "fast")
    comp.setProperties(p)
    assert comp.initialize() == RTC.BAD_PARAMETER
    assert "exec_cxt.periodic.rate 'fast'" in caplog.text


# --- configuration (§7) ------------------------------------------------------------------------

CONF = {"conf.default.gain": "2.5", "conf.default.count": "7", "conf.default.name": "x",
        "conf.default.flag": "yes", "conf.default.vec": "4.5, 6",
        "conf.mode1.gain": "9.0", "conf.mode1.count": "1",
        "conf.__widget__.gain": "slider.0.1", "conf.__constraints__.gain": "0<=x<=10"}


def test_sets_come_from_conf_properties(make):
    comp, ref = make(conf=CONF)
    cfg = ref.get_configuration()
    sets = cfg.get_configuration_sets()
    assert [s.id for s in sets] == ["default", "mode1", "__widget__", "__constraints__"]
    assert set_dict(sets[0]) == {"gain": "2.5", "count": "7", "name": "x", "flag": "yes", "vec": "4.5, 6"}
    assert all(s.description == "" for s in sets)
    assert cfg.get_active_configuration_set().id == "default"
    assert set_dict(cfg.get_configuration_set("__widget__")) == {"gain": "slider.0.1"}
    with pytest.raises(SDOPackage.InternalError):
        cfg.get_configuration_set("nope")
    # applied in on_initialize, converted by the bound variable's type
    assert (comp.gain, comp.count, comp.name, comp.flag, comp.vec) == ([2.5], [7], ["x"], [True], [[4.5, 6.0]])


def test_active_config_property_selects_the_initial_set(make):
    comp, ref = make(configuration__active_config="mode1", conf=CONF)
    assert ref.get_configuration().get_active_configuration_set().id == "mode1"
    assert comp.gain == [9.0] and comp.count == [1] and comp.name == ["x"]


def test_set_values_merge_and_apply_at_the_update_points(make):
    comp, ref = make(conf=CONF)
    cfg = ref.get_configuration()
    ec = ec_of(ref)
    assert cfg.set_configuration_set_values(conf_set("default", gain="3.25")) is True
    assert set_dict(cfg.get_configuration_set("default"))["count"] == "7"      # merged
    # edited, not activated: still answered (RTSystemEditor's poll must never fail)
    assert set_dict(cfg.get_active_configuration_set())["gain"] == "3.25"
    assert cfg.activate_configuration_set("default") is True
    assert comp.gain == [2.5]              # INACTIVE: nothing applies it yet ...
    assert ec.activate_component(ref) == RTC.RTC_OK
    assert comp.seen_in_execute[0] == 3.25     # ... on_activated applies it before user code
    # while ACTIVE: applied after on_state_update, first seen by the next on_execute
    cfg.set_configuration_set_values(conf_set("default", gain="4.0"))
    cfg.activate_configuration_set("default")
    wait_until(lambda: 4.0 in comp.seen_in_execute, what="new gain")
    assert set(comp.seen_in_execute) == {3.25, 4.0}
    assert comp.getConfigService().changedParameters() in ([], ["gain"])


def test_switching_sets(make):
    comp, ref = make(conf=CONF)
    cfg = ref.get_configuration()
    assert cfg.activate_configuration_set("mode1") is True
    comp.getConfigService().update()
    assert (comp.gain, comp.count) == ([9.0], [1])
    for bad in ("__widget__", "nope"):
        with pytest.raises(SDOPackage.InternalError):
            cfg.activate_configuration_set(bad)
    assert cfg.get_active_configuration_set().id == "mode1"


def test_unknown_set_and_added_sets(make):
    comp, ref = make(conf=CONF)
    cfg = ref.get_configuration()
    assert cfg.set_configuration_set_values(conf_set("nope", gain="1")) is False
    assert cfg.add_configuration_set(conf_set("extra", gain="0.5")) is True
    assert cfg.add_configuration_set(conf_set("extra", gain="0.5")) is False
    cfg.activate_configuration_set("extra")
    assert cfg.remove_configuration_set("extra") is False       # active
    cfg.activate_configuration_set("default")
    assert cfg.remove_configuration_set("extra") is True
    assert cfg.remove_configuration_set("default") is False and cfg.remove_configuration_set("mode1") is False


@pytest.mark.parametrize("param, value, why", [
    ("gain", "abc", "not a number"), ("count", "1.5", "not an integer"), ("flag", "maybe", "not a boolean"),
    ("vec", "1, x", "item 2"), ("gain", "", "empty value")])
def test_a_value_that_does_not_convert_is_refused_and_nothing_changes(make, param, value, why, caplog):
    comp, ref = make(conf=CONF)
    cfg = ref.get_configuration()
    before = set_dict(cfg.get_configuration_set("default"))
    with pytest.raises(SDOPackage.InvalidParameter) as err:
        cfg.set_configuration_set_values(conf_set("default", **{param: value, "name": "changed"}))
    assert param in err.value.description and why in err.value.description
    assert set_dict(cfg.get_configuration_set("default")) == before      # not even 'name'
    assert cfg.get_active_configuration_set().id == "default"
    assert param in caplog.text and why in caplog.text


def test_unchanged_bad_values_and_hidden_sets_are_not_checked(make):
    comp, ref = make(conf=dict(CONF, **{"conf.default.count": "seven"}))
    cfg = ref.get_configuration()
    assert comp.count == [3]                      # .conf value refused: the bound default stays
    assert cfg.set_configuration_set_values(conf_set("default", count="seven", gain="1.0")) is True
    assert cfg.set_configuration_set_values(conf_set("__widget__", gain="spin")) is True


def test_conf_file_value_that_does_not_convert_keeps_the_old_value(make, caplog):
    comp, ref = make(conf=dict(CONF, **{"conf.mode1.gain": "fast"}))
    assert comp.gain == [2.5]
    ref.get_configuration().activate_configuration_set("mode1")
    comp.getConfigService().update()
    assert comp.gain == [2.5] and comp.count == [1]
    assert "'gain'" in caplog.text and "'fast'" in caplog.text and "keeping 2.5" in caplog.text


def test_component_validator_refuses_values(make):
    comp, ref = make(conf=CONF)
    comp.refuse[("gain", "11")] = "gain must be at most 10"
    cfg = ref.get_configuration()
    with pytest.raises(SDOPackage.InvalidParameter) as err:
        cfg.set_configuration_set_values(conf_set("default", gain="11"))
    assert "gain must be at most 10" in err.value.description
    assert cfg.set_configuration_set_values(conf_set("default", gain="10")) is True


def test_bind_parameter_rules():
    admin = ConfigAdmin(Properties().getNode("conf"))
    var = [0]
    assert admin.bindParameter("n", var, "5") and var == [5]
    assert not admin.bindParameter("n", [0], "6")                 # duplicate
    assert not admin.bindParameter("m", [0], "")                  # no default
    assert not admin.bindParameter("k", [0], "x")                 # default does not convert
    assert not admin.bindParameter("o", [object()], "x")          # no conversion for the type
    custom = [(0, 0)]
    assert admin.bindParameter("pair", custom, "1:2", lambda cur, s: (True, tuple(map(int, s.split(":")))))
    assert custom == [(1, 2)]


def test_list_is_updated_in_place():
    inner = [1.0, 2.0]
    conf = Properties()
    conf.setProperty("conf.default.v", "3, 4, 5")
    admin = ConfigAdmin(conf.getNode("conf"))
    assert admin.bindParameter("v", [inner], "1,2")
    assert inner == [3.0, 4.0, 5.0]


@given(st.integers(-10**12, 10**12))
def test_int_round_trip(n):
    assert string_to(0, str(n)) == n and string_to(0, " %d " % n) == n


@given(st.floats(allow_nan=False))
def test_float_round_trip(x):
    assert string_to(0.0, repr(x)) == x


@given(st.lists(st.integers(-1000, 1000), min_size=1, max_size=8))
def test_list_round_trip(items):
    assert string_to([0], ", ".join(map(str, items))) == items


@given(st.sampled_from(["true", "YES", "On", "1", "false", "no", "OFF", "0"]))
def test_bool_words(word):
    assert string_to(False, word) is (word.lower() in ("true", "yes", "on", "1"))


def test_nan_and_inf_are_floats():
    assert math.isinf(string_to(1.0, "inf")) and math.isnan(string_to(1.0, "nan"))


# --- ports (the real rtmlite ports) -------------------------------------------------------------

class EchoRate(RTC__POA.ExecutionContext):
    """A provided service: any IDL interface will do; ExecutionContext has a simple getter."""

    def get_rate(self):
        return 42.0


class PortedRecorder(Recorder):
    """InPort 'in', OutPort 'out', provider CorbaPort 'svc', consumer CorbaPort 'req'; the
    ports record when the component (de)activates their interfaces."""

    def onInitialize(self):
        from rtmlite.corbaport import CorbaConsumer, CorbaPort
        from rtmlite.dataports import InPort, OutPort
        self.port_calls = []
        self.consumer = CorbaConsumer(interfaceType=RTC.ExecutionContext)
        ports = (self._recording(InPort)("in", RTC.TimedDoubleSeq(RTC.Time(0, 0), [])),
                 self._recording(OutPort)("out", RTC.TimedDoubleSeq(RTC.Time(0, 0), [])),
                 self._recording(CorbaPort)("svc"), self._recording(CorbaPort)("req"))
        assert ports[2].registerProvider("rate0", "ExecutionContext", EchoRate())
        assert ports[3].registerConsumer("rate0", "ExecutionContext", self.consumer)
        self.added = [self.addInPort("in", ports[0]), self.addOutPort("out", ports[1]),
                      self.addPort(ports[2]), self.addPort(ports[3])]
        from rtmlite.dataports import OutPort as Out
        self.clash = self.addOutPort("in", Out("in", RTC.TimedDoubleSeq(RTC.Time(0, 0), [])))
        return super().onInitialize()

    def _recording(self, cls):
        owner = self

        class Recording(cls):
            def activateInterfaces(self):
                owner.calls.append(("activateInterfaces", self.getName(), threading.current_thread().name))
                return super().activateInterfaces()

            def deactivateInterfaces(self):
                owner.calls.append(("deactivateInterfaces", self.getName(), threading.current_thread().name))
                return super().deactivateInterfaces()
        return Recording


def test_ports_are_owned_and_a_name_clash_is_refused(make, caplog):
    comp, ref = make(cls=PortedRecorder, name="Ported0")
    assert comp.added == [True] * 4 and comp.clash is False
    assert "Ported0: cannot add port 'in'" in caplog.text
    ports = ref.get_ports()
    names = [p.get_port_profile().name for p in ports]
    assert names == ["Ported0.in", "Ported0.out", "Ported0.svc", "Ported0.req"]
    assert all(p.get_port_profile().owner._is_equivalent(ref) for p in ports)
    types = [nv_dict(p.get_port_profile().properties)["port.port_type"] for p in ports]
    assert types == ["DataInPort", "DataOutPort", "CorbaPort", "CorbaPort"]
    assert [pp.name for pp in ref.get_component_profile().port_profiles] == names


def test_port_interfaces_follow_the_active_state(make):
    comp, ref = make(cls=PortedRecorder, name="Ported0")
    ec = ec_of(ref)
    assert ec.activate_component(ref) == RTC.RTC_OK
    names = comp.names()
    first = names.index("onActivated")
    assert names[first + 1:first + 5] == ["activateInterfaces"] * 4     # after the user code
    assert ec.deactivate_component(ref) == RTC.RTC_OK
    assert comp.names()[-5:] == ["deactivateInterfaces"] * 4 + ["onDeactivated"]   # before it
    assert {c[2] for c in comp.calls if "Interfaces" in c[0]} == {"rtmlite-Ported0.ec0"}


def test_a_provider_is_reachable_only_while_active(make):
    prov, prov_ref = make(cls=PortedRecorder, name="Prov0")
    cons, cons_ref = make(cls=PortedRecorder, name="Cons0")
    svc, req = prov_ref.get_ports()[2], cons_ref.get_ports()[3]
    profile = RTC.ConnectorProfile("svcreq", "", [svc, req],
                                   [SDOPackage.NameValue("port.port_type", string_any("CorbaPort"))])
    ret, profile = svc.connect(profile)
    assert ret == RTC.RTC_OK
    remote = cons.consumer._ptr()
    with pytest.raises(CORBA.OBJECT_NOT_EXIST):
        remote.get_rate()
    assert ec_of(prov_ref).activate_component(prov_ref) == RTC.RTC_OK
    assert remote.get_rate() == 42.0
    assert ec_of(prov_ref).deactivate_component(prov_ref) == RTC.RTC_OK
    with pytest.raises(CORBA.OBJECT_NOT_EXIST):
        remote.get_rate()
    ec_of(prov_ref).activate_component(prov_ref)
    assert prov_ref.exit() == RTC.RTC_OK         # exit finalises the ports: connections dropped
    assert req.get_connector_profiles() == []
    with pytest.raises(CORBA.OBJECT_NOT_EXIST):
        svc.get_port_profile()


# --- another process, driven by rtshell (a client nobody here wrote) ----------------------------

CHILD = r'''
import sys, threading
import CosNaming
from rtctree.rtc import RTC
from rtmlite import orb
from rtmlite.properties import Properties
from rtmlite.rtobject import DataFlowComponentBase

orb.init(["-ORBendPoint", "giop:tcp:127.0.0.1:",
          "-ORBInitRef", "NameService=corbaloc:iiop:%s/NameService" % sys.argv[1]])


class Probe(DataFlowComponentBase):
    def __init__(self, manager):
        DataFlowComponentBase.__init__(self, manager)
        self.gain = [1.5]
        self.seen = None

    def onInitialize(self):
        self.bindParameter("gain", self.gain, "1.5")
        return RTC.RTC_OK

    def onExecute(self, ec_id):
        if self.gain[0] != self.seen:
            self.seen = self.gain[0]
            print("gain", self.seen, flush=True)
        return RTC.RTC_OK

    def onConfigurationValue(self, name, value_str):
        return "gain must be positive" if name == "gain" and float(value_str) <= 0 else None


class Manager:
    done = threading.Event()

    def notifyFinalized(self, comp):
        print("finalized", comp.getInstanceName(), flush=True)
        self.done.set()


manager = Manager()
comp = Probe(manager)
props = Properties()
for key, value in (("type_name", "Probe"), ("conf.default.gain", "1.5"), ("conf.fast.gain", "8"),
                   ("exec_cxt.periodic.rate", "100")):
    props.setProperty(key, value)
comp.setProperties(props)
comp.setInstanceName("CoreProbe0")
assert comp.initialize() == RTC.RTC_OK
ns = orb.orb().resolve_initial_references("NameService")._narrow(CosNaming.NamingContext)
name = [CosNaming.NameComponent("CoreProbe0", "rtc")]
ns.rebind(name, comp.getObjRef())
print("READY", flush=True)
manager.done.wait()
ns.unbind(name)
orb.shutdown()
'''


def test_rtshell_against_a_component_in_another_process(naming_service, processes):
    import sys

    from rtsupport import rtshell
    child = processes.start([sys.executable, "-c", CHILD, naming_service.address], name="coreprobe")
    wait_until(lambda: "READY" in child.output() or not child.alive(), 20, what="child ready")
    assert child.alive(), child.output()
    path = "/%s/CoreProbe0.rtc" % naming_service.address
    assert rtshell("rtconf", path, "get", "gain").stdout.strip() == "1.5"
    refused = rtshell("rtconf", path, "set", "gain", "abc", check=False)
    assert refused.returncode == 1 and "gain='abc' refused: not a number" in refused.stderr
    refused = rtshell("rtconf", path, "set", "gain", "0", check=False)
    assert refused.returncode == 1 and "gain must be positive" in refused.stderr
    assert rtshell("rtconf", path, "get", "gain").stdout.strip() == "1.5"
    rtshell("rtconf", path, "set", "gain", "3.5")
    rtshell("rtact", path)
    assert "Active" in rtshell("rtls", "-l", path).stdout
    wait_until(lambda: "gain 3.5" in child.output(), what="the new gain in onExecute")
    rtshell("rtconf", "-s", "fast", path, "act")
    wait_until(lambda: "gain 8.0" in child.output(), what="set 'fast' applied")
    cat = rtshell("rtcat", "-ll", path).stdout
    assert "Kind   Periodic" in cat and "Rate   100.0" in cat and "stats.ticks" in cat
    rtshell("rtdeact", path)
    assert "Inactive" in rtshell("rtls", "-l", path).stdout
    rtshell("rtexit", path)
    wait_until(lambda: not child.alive(), 20, what="child exits after rtexit")
    assert child.popen.returncode == 0 and "finalized CoreProbe0" in child.output(), child.output()


# --- ComponentObserver (observer.py) -------------------------------------------------------

class RecordingObserver(RTC__POA.ComponentObserver):
    def __init__(self):
        self.events = []

    def update_status(self, status_kind, hint):
        self.events.append((str(status_kind), hint))


def test_observer_filters_by_observed_status_and_leaves_on_remove(make):
    comp, ref = make(conf=CONF)
    servant = RecordingObserver()
    orb.poa().activate_object(servant)
    cfg = ref.get_configuration()
    props = [SDOPackage.NameValue("observed_status", string_any("rtc_status, CONFIGURATION")),
             SDOPackage.NameValue("heartbeat.enable", string_any("NO"))]
    for refused in (SDOPackage.ServiceProfile("", "IDL:OpenRTM/ComponentObserver:1.0", props, servant._this()),
                    SDOPackage.ServiceProfile("x", "IDL:SomethingElse:1.0", props, servant._this()),
                    SDOPackage.ServiceProfile("x", "IDL:OpenRTM/ComponentObserver:1.0", props, None)):
        assert cfg.add_service_profile(refused) is False
    assert cfg.add_service_profile(SDOPackage.ServiceProfile(
        "obs", "IDL:omg.org/RTC/ComponentObserver:1.0", props, servant._this())) is True
    assert ec_of(ref).activate_component(ref) == RTC.RTC_OK
    cfg.set_configuration_set_values(conf_set("mode1", gain="8.5"))
    cfg.activate_configuration_set("mode1")
    wait_until(lambda: ("CONFIGURATION", "UPDATE_CONFIG_PARAM: mode1.gain") in servant.events,
               what="the parameter update event")
    assert ec_of(ref).deactivate_component(ref) == RTC.RTC_OK
    wait_until(lambda: ("RTC_STATUS", "INACTIVE:0") in servant.events, what="INACTIVE:0")
    wanted = [("RTC_STATUS", "ACTIVE:0"), ("CONFIGURATION", "SET_CONFIG_SET: mode1"),
              ("CONFIGURATION", "ACTIVATE_CONFIG_SET: mode1"), ("CONFIGURATION", "UPDATE_CONFIG_SET: mode1"),
              ("CONFIGURATION", "UPDATE_CONFIG_PARAM: mode1.gain"), ("RTC_STATUS", "INACTIVE:0")]
    assert [e for e in servant.events if e in wanted] == wanted
    assert {kind for kind, _ in servant.events} == {"RTC_STATUS", "CONFIGURATION"}   # no PORT_PROFILE, HEARTBEAT
    assert cfg.remove_service_profile("obs") is True and cfg.remove_service_profile("obs") is False
    count = len(servant.events)
    assert ec_of(ref).activate_component(ref) == RTC.RTC_OK
    assert ec_of(ref).deactivate_component(ref) == RTC.RTC_OK
    assert len(servant.events) == count

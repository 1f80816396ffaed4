"""The periodic execution context: one thread that ticks the state machines of its member
components at a fixed rate (docs/openrtm-wire.md §2, §8).

Scheduling keeps **absolute deadlines** on ``time.monotonic()``: deadline k+1 = deadline k +
period, so sleeping late or a slow tick never shifts the phase (OpenRTM-Python instead
sleeps "the rest of the period" after each tick, so every oversleep adds up). The thread
sleeps until just before the deadline with 1 ns timer slack (Linux), then spins the last
~20 µs. When a tick ends after the next deadline that is an *overrun*: the next tick
starts at once; of the slots that were missed completely, up to ``max_catchup``
(``exec_cxt.periodic.max_catchup``, default 0) are run late, back to back, and the rest
are skipped (counted in ``skipped``), keeping the phase grid. Skipping is the default
because a burst of catch-up ticks queues that many samples at every flush consumer that
reads one sample per cycle (OpenRTM's FIFO InPort buffer): the backlog is extra latency
that never drains while both run at the same rate. ``stats()`` and the EC profile
properties (``stats.*``) show ticks, overruns, skipped slots, mean/worst lateness and the
longest tick.

Real-time priority (``exec_cxt.periodic.priority`` 1-99 with ``exec_cxt.periodic.policy``
``fifo`` or ``rr``, the keys of OpenRTM C++'s RTPreemptEC; none by default): the EC
thread asks Linux for that scheduling class when it starts. Without the privilege
(root, CAP_SYS_NICE or an ``rtprio`` limit) it logs a warning and runs at normal
priority; the profile property ``scheduling`` says which applies.

CPU affinity (``exec_cxt.cpu_affinity``, OpenRTM's key: CPU numbers, comma-separated):
the EC thread binds itself to those CPUs when it starts (:mod:`rtmlite.affinity`).

The GIL: a thread waking up waits for the GIL up to ``sys.getswitchinterval()`` (5 ms by
default) when another Python thread is busy — five periods at 1 kHz. ``start()`` and
``set_rate()`` therefore lower the process's switch interval to a tenth of the period
(never below 50 µs, never raising it). Measured with a busy Python thread beside a 1 kHz
EC: 5 ms → 2/3 of the slots lost; 100 µs → mean lateness ~120 µs, p99 period ~1.03 ms.

State changes requested from ORB threads (activate/deactivate/reset) are applied at the
start of the next tick, as OpenRTM does; the caller then waits (at most
``transition_timeout``, 0.5 s by default) until the state machine has come to rest after
it (``curr`` is ``next``), so the call returns the real outcome (synchronous transitions
of OpenRTM 1.2/2.x) and a state query right after agrees with it. Called from the EC thread
itself (a callback deactivating its own component) the request is queued and the call
returns ``RTC_OK`` at once instead of dead-locking.

Differences from OpenRTM-aist-Python 2.1.0, on purpose:
* ``add_component``/``remove_component`` take effect immediately (PY commits an add only
  at the next tick, so a remove right after an add failed).
* ``activate_component`` etc. on a stopped EC return ``PRECONDITION_NOT_MET`` (PY queued it).
* landing in ERROR (``on_activated`` or the first ``on_execute`` failed) gives
  ``PRECONDITION_NOT_MET`` deterministically, not depending on when the caller polled; the
  call returns once the state machine is at rest, so the state then already reads ERROR
  (the tick after the failure, which runs ``on_aborting``).
"""
import ctypes
import functools
import logging
import math
import os
import sys
import threading
import time

from omniORB import CORBA
from rtctree.rtc import RTC, RTC__POA, SDOPackage

from rtmlite import affinity, orb
from rtmlite.ratelimit import RateLimitedLogs

_log = logging.getLogger(__name__)

ECOTHER_OFFSET = 1000
_SPIN = 20e-6          # the last part of a sleep is spent spinning on the clock (~ the usual oversleep)
_MIN_SWITCH = 50e-6    # lowest GIL switch interval an EC asks for
_SLEEP_CHUNK = 0.05    # long sleeps are cut so stop() and set_rate() are noticed quickly
_ACTIVATE, _DEACTIVATE, _RESET = "activate", "deactivate", "reset"
POLICIES = {"fifo": getattr(os, "SCHED_FIFO", None), "rr": getattr(os, "SCHED_RR", None)}
_CALLBACKS = ("on_activated", "on_deactivated", "on_aborting", "on_error", "on_reset", "on_execute",
              "on_state_update", "on_rate_changed", "on_startup", "on_shutdown")

OK = RTC.RTC_OK
INACTIVE, ACTIVE, ERROR = RTC.INACTIVE_STATE, RTC.ACTIVE_STATE, RTC.ERROR_STATE


_throttle = RateLimitedLogs(_log, interval=10.0)


def _set_fine_timer_slack():
    """Ask Linux for 1 ns timer slack on this thread (default 50 µs of oversleep)."""
    try:
        ctypes.CDLL(None).prctl(29, 1, 0, 0, 0)      # PR_SET_TIMERSLACK
    except (OSError, AttributeError):
        pass


def _real_time_scheduling(name, policy, priority):
    """Put the calling thread in the real-time class; the profile's ``scheduling`` text."""
    wanted = "%s %d" % (policy, priority)
    try:
        os.sched_setscheduler(0, POLICIES[policy], os.sched_param(priority))  # 0: this thread
    except (OSError, AttributeError, TypeError) as err:
        _log.warning("%s: cannot run the execution context at %s priority %d (%s; needs root, "
                     "CAP_SYS_NICE or an rtprio limit): running at normal priority",
                     name, policy.upper(), priority, getattr(err, "strerror", None) or err)
        return "normal (%s refused)" % wanted
    _log.info("%s: execution context thread at %s priority %d", name, policy.upper(), priority)
    return wanted


def check_scheduling(priority, policy):
    """(priority or None, policy) from the property texts; ValueError saying what is wrong."""
    policy = (policy or "fifo").strip().lower()
    if policy not in POLICIES:
        raise ValueError("exec_cxt.periodic.policy %r is not one of %s" % (policy, ", ".join(POLICIES)))
    text = (priority or "").strip()
    if not text:
        return None, policy
    try:
        value = int(text)
    except ValueError:
        raise ValueError("exec_cxt.periodic.priority %r is not a whole number" % text) from None
    if not 1 <= value <= 99:
        raise ValueError("exec_cxt.periodic.priority %d is outside 1..99 (Linux real-time "
                         "priorities)" % value)
    return value, policy


class _RemoteAction:
    """ComponentAction calls on a component in another process: an exception is logged
    (rate-limited) and swallowed without a state transition, as OpenRTM does."""

    _DATAFLOW_OPS = ("on_execute", "on_state_update", "on_rate_changed")

    def __init__(self, ref, name):
        self._ca = ref._narrow(RTC.ComponentAction)
        self._dfc = ref._narrow(RTC.DataFlowComponentAction)
        self._name = name

    def bind(self, op):
        """A callable handle -> ReturnCode_t for the operation op."""
        target = self._dfc if op in self._DATAFLOW_OPS else self._ca
        return functools.partial(self._call, target, op)

    def _call(self, target, op, handle):
        if target is None:
            return OK
        try:
            return getattr(target, op)(handle)
        except Exception as err:       # TRANSIENT, COMM_FAILURE, anything: no transition
            _throttle.log(logging.ERROR, (self._name, op), "%s: %s(%d) on a member failed: %r",
                          self._name, op, handle, err)
            return OK


class _Member:
    """One component's state machine in this EC (OpenRTM's RTObjectStateMachine).

    ``curr`` is the state, ``next`` the state the next tick's pre-do moves to (set by a
    failed callback or an applied request).
    """

    __slots__ = ("ref", "handle", "owner", "curr", "next", "lock", "request", "request_seq",
                 "consumed_seq", "settled_seq", "outcome") + _CALLBACKS

    def __init__(self, ref, handle, lock, servant=None, owner=False, name="?"):
        self.ref = ref
        self.handle = handle
        self.owner = owner
        self.curr = self.next = INACTIVE
        self.lock = lock              # the EC's condition: guards request* and settle
        self.request = None
        self.request_seq = self.consumed_seq = self.settled_seq = 0
        self.outcome = INACTIVE       # the state a settled request came to rest in
        remote = _RemoteAction(ref, name) if servant is None else None
        for op in _CALLBACKS:
            setattr(self, op, getattr(servant, op) if remote is None else remote.bind(op))

    def pre(self):
        """Apply a pending request, then exit/entry actions of a state change."""
        if self.request is not None:
            with self.lock:
                self._consume()
        curr = self.curr
        if curr is self.next:
            return
        if curr is ACTIVE:
            self.on_deactivated(self.handle)
        elif curr is ERROR and self.on_reset(self.handle) != OK:
            self.next = ERROR
            return
        self.curr = new = self.next
        if new is ACTIVE:
            if self.on_activated(self.handle) != OK:
                self.next = ERROR
        elif new is ERROR:
            self.on_aborting(self.handle)

    def _consume(self):
        request = self.request
        if request is _ACTIVATE:
            if self.curr is INACTIVE and self.next is not ERROR:
                self.next = ACTIVE
        elif request is _DEACTIVATE:
            if self.curr is ACTIVE and self.next is not ERROR:
                self.next = INACTIVE
        elif self.curr is ERROR:
            self.next = INACTIVE
        self.request = None
        self.consumed_seq = self.request_seq

    def settle(self):
        """End of a tick: once an applied request has come to rest (``curr`` is ``next``),
        record the outcome for its waiter. A failed ``on_activated`` or first ``on_execute``
        leaves ``next`` ERROR for one more tick; waiting for it means the caller's
        PRECONDITION_NOT_MET comes with the state already ERROR, as OpenRTM answers it
        only once the state reads ERROR."""
        if self.settled_seq != self.consumed_seq and self.curr is self.next:
            self.outcome = self.curr
            self.settled_seq = self.consumed_seq

    def do(self):
        curr = self.curr
        if curr is ACTIVE:
            if self.next is ACTIVE:
                ret = self.on_execute(self.handle)
                if ret is not OK and ret != OK:
                    self.next = ERROR
        elif curr is ERROR:
            self.on_error(self.handle)

    def post(self):
        if self.curr is ACTIVE and self.next is ACTIVE:
            ret = self.on_state_update(self.handle)
            if ret is not OK and ret != OK:
                self.next = ERROR


def _local_servant(ref):
    """The servant of ref if it lives in this process's POA (then calls skip CORBA)."""
    try:
        return orb.poa().reference_to_servant(ref)
    except Exception:
        return None


class PeriodicExecutionContext(RTC__POA.ExecutionContextService):
    """An owned periodic EC (``ExecutionKind PERIODIC``), one thread, absolute deadlines."""

    def __init__(self, rate=1000.0, sync_activation=True, sync_deactivation=True, sync_reset=True,
                 activation_timeout=0.5, deactivation_timeout=0.5, reset_timeout=0.5, name="ec",
                 max_catchup=0, priority=None, policy="fifo", cpus=None):
        rate = float(rate)
        if not (rate > 0 and math.isfinite(rate)):
            raise ValueError("execution rate must be a positive number of Hz, not %r" % rate)
        if not (isinstance(max_catchup, int) and max_catchup >= 0):
            raise ValueError("max_catchup must be a whole number of slots >= 0, not %r" % (max_catchup,))
        self._max_catchup = max_catchup
        self._priority, self._policy = priority, policy
        self._cpus = cpus
        self._scheduling = "normal"
        self._rate = rate
        self._period = 1.0 / rate
        self._sync = {_ACTIVATE: sync_activation, _DEACTIVATE: sync_deactivation, _RESET: sync_reset}
        self._timeout = {_ACTIVATE: activation_timeout, _DEACTIVATE: deactivation_timeout,
                         _RESET: reset_timeout}
        self._name = name
        self._objref = None
        self._owner_ref = None
        self._members = ()
        self._lock = threading.RLock()       # members, start/stop
        self._cv = threading.Condition()     # transition waiters
        self._waiters = 0
        self._running = False
        self._interrupt = False
        self._thread = None
        self._thread_ident = None
        self._reset_stats()

    def _tune_switch_interval(self):
        wanted = max(_MIN_SWITCH, self._period / 10)
        if sys.getswitchinterval() > wanted:
            sys.setswitchinterval(wanted)
            _log.info("%s: GIL switch interval lowered to %.0f us for %g Hz", self._name, wanted * 1e6, self._rate)

    def _reset_stats(self):
        self._ticks = 0
        self._overruns = 0
        self._skipped = 0
        self._max_late = 0.0
        self._sum_late = 0.0
        self._max_busy = 0.0

    # ---- rtmlite API -----------------------------------------------------------------
    def getObjRef(self):
        """The EC's object reference (activates the servant on first use)."""
        with self._lock:
            if self._objref is None:
                self._objref = orb.activate(self)
            return self._objref

    def bindComponent(self, servant, handle):
        """Make the local component servant this EC's owner, known to it as handle."""
        self._owner_ref = servant.getObjRef()
        with self._lock:
            self._members = (_Member(self._owner_ref, handle, self._cv, servant, True, self._name),) + self._members

    def isCurrentThread(self):
        """True when called on this EC's own thread (inside a callback it runs)."""
        return threading.get_ident() == self._thread_ident

    def stats(self):
        """Timing counters since the EC was started: a fresh dict (not for the tick path)."""
        ticks = self._ticks
        return {"ticks": ticks, "overruns": self._overruns, "skipped": self._skipped,
                "mean_lateness_us": self._sum_late / ticks * 1e6 if ticks else 0.0,
                "max_lateness_us": self._max_late * 1e6, "max_tick_us": self._max_busy * 1e6,
                "rate": self._rate}

    def finalize(self):
        """Stop (on_shutdown), detach foreign members, deactivate the servant."""
        if self._running:
            self.stop()
        with self._lock:
            members, self._members = self._members, ()
        for m in members:
            if not m.owner:
                try:
                    m.ref.detach_context(m.handle)
                except Exception as err:
                    _log.warning("%s: detach_context on a member failed: %r", self._name, err)
        orb.deactivate(self)

    # ---- the thread ------------------------------------------------------------------
    def _run(self):
        _set_fine_timer_slack()
        if self._priority is not None:
            self._scheduling = _real_time_scheduling(self._name, self._policy, self._priority)
        if self._cpus:
            affinity.bind_this_thread(self._cpus, "%s: exec_cxt.cpu_affinity" % self._name)
        self._thread_ident = threading.get_ident()
        try:
            self._loop()
        finally:
            self._thread_ident = None
            if self._running:       # only a BaseException (SystemExit in a callback …) gets here
                self._running = False
                _log.error("%s: the execution context thread ended unexpectedly; EC stopped", self._name)

    def _loop(self):
        monotonic = time.monotonic
        deadline = monotonic()
        while self._running:
            start = monotonic()
            late = start - deadline
            self._sum_late += late
            if late > self._max_late:
                self._max_late = late
            tick = self._ticks
            members = self._members
            try:
                for m in members:
                    m.pre()
                for m in members:
                    m.do()
                for m in members:
                    m.post()
            except Exception:
                _throttle.log(logging.ERROR, "tick", "%s: unexpected error in a tick", self._name, exc_info=True)
            self._ticks = tick + 1
            if self._waiters:
                with self._cv:
                    for m in members:
                        m.settle()
                    self._cv.notify_all()
            end = monotonic()
            if end - start > self._max_busy:
                self._max_busy = end - start
            period = self._period
            deadline += period
            if end > deadline:
                self._overruns += 1
                skip = int((end - deadline) / period) - self._max_catchup
                if skip > 0:
                    self._skipped += skip
                    deadline += skip * period
                _throttle.log(logging.WARNING, (self._name, "overrun"),
                              "%s: overrun: a tick ended after the next deadline (it started %.0f us late "
                              "and took %.0f us; period %.0f us)", self._name, late * 1e6,
                              (end - start) * 1e6, period * 1e6)
                continue
            deadline = self._sleep_until(deadline, start)

    def _sleep_until(self, deadline, start):
        """Sleep to deadline; on set_rate/stop return the re-anchored deadline early."""
        monotonic, sleep = time.monotonic, time.sleep
        while True:
            if self._interrupt:
                if not self._running:
                    return deadline
                self._interrupt = False
                deadline = start + self._period
            remaining = deadline - monotonic()
            if remaining > _SLEEP_CHUNK + _SPIN:
                sleep(_SLEEP_CHUNK)
                continue
            if remaining > _SPIN:
                sleep(remaining - _SPIN)
            while monotonic() < deadline:
                pass
            return deadline

    # ---- state requests ------------------------------------------------------------
    def _find(self, comp):
        for m in self._members:
            if m.ref._is_equivalent(comp):
                return m
        return None

    def _request(self, comp, kind, required):
        with self._cv:
            m = self._find(comp)
            if m is None:
                _log.error("%s: %s_component: the component is not a participant of this EC", self._name, kind)
                return RTC.BAD_PARAMETER
            if m.curr is not required or m.next is not required:
                _log.warning("%s: %s_component refused: the component is %s, not %s",
                             self._name, kind, m.curr, required)
                return RTC.PRECONDITION_NOT_MET
            if not self._running:
                _log.warning("%s: %s_component refused: the execution context is stopped", self._name, kind)
                return RTC.PRECONDITION_NOT_MET
            m.request_seq += 1
            seq = m.request_seq
            m.request = kind
            if not self._sync[kind] or self.isCurrentThread():
                return OK
            self._waiters += 1
            try:
                done = self._cv.wait_for(lambda: m.settled_seq >= seq, self._timeout[kind])
            finally:
                self._waiters -= 1
            if done:
                state = m.outcome
            else:                     # a tick may still have come to rest right after the timeout
                state = m.curr if m.curr is m.next else None
        target = ACTIVE if kind is _ACTIVATE else INACTIVE
        if state is target:
            return OK
        if not done:
            _log.error("%s: %s_component: no transition within %.3f s (EC blocked?)",
                       self._name, kind, self._timeout[kind])
        elif state is ERROR:
            _log.error("%s: %s_component: the component went to ERROR", self._name, kind)
            return RTC.PRECONDITION_NOT_MET if kind is not _RESET else RTC.RTC_ERROR
        return RTC.RTC_ERROR

    # ---- CORBA: ExecutionContext ------------------------------------------------------
    def is_running(self):
        return self._running

    def start(self):
        """on_startup for every member in the caller's thread, then start ticking."""
        with self._lock:
            if self._running:
                return RTC.PRECONDITION_NOT_MET
            for m in self._members:
                m.on_startup(m.handle)
            self._reset_stats()
            self._tune_switch_interval()
            self._running = True
            self._interrupt = False
            self._thread = threading.Thread(target=self._run, name="rtmlite-%s" % self._name, daemon=True)
            self._thread.start()
        return OK

    def stop(self):
        """Stop ticking (after the current tick), then on_shutdown in the caller's thread."""
        with self._lock:
            if not self._running:
                return RTC.PRECONDITION_NOT_MET
            self._running = False
            self._interrupt = True
            thread = self._thread
        if thread is not threading.current_thread():
            thread.join()
        for m in self._members:
            m.on_shutdown(m.handle)
        return OK

    def get_rate(self):
        return self._rate

    def set_rate(self, rate):
        """New rate from the next tick on; on_rate_changed for every member, synchronously."""
        if not (rate > 0 and math.isfinite(rate)):
            return RTC.BAD_PARAMETER
        self._rate = float(rate)
        self._period = 1.0 / self._rate
        self._interrupt = True
        self._tune_switch_interval()
        ret = OK
        for m in self._members:
            result = m.on_rate_changed(m.handle)
            if result != OK:
                m.next = ERROR
                ret = result
        return ret

    def add_component(self, comp):
        """Join a foreign component (attach_context gives its handle); effective at once."""
        if CORBA.is_nil(comp):
            return RTC.BAD_PARAMETER
        with self._lock:
            if self._find(comp) is not None:
                _log.error("%s: add_component: the component is already a participant", self._name)
                return RTC.BAD_PARAMETER
            try:
                handle = comp.attach_context(self.getObjRef())
            except Exception as err:
                _log.error("%s: add_component: attach_context failed: %r", self._name, err)
                return RTC.BAD_PARAMETER
            if handle < 0:
                return RTC.BAD_PARAMETER
            servant = _local_servant(comp)
            self._members = self._members + (_Member(comp, handle, self._cv, servant, False, self._name),)
        return OK

    def remove_component(self, comp):
        """Leave a foreign component (detach_context); the owner cannot be removed."""
        with self._lock:
            m = self._find(comp)
            if m is None or m.owner:
                return RTC.BAD_PARAMETER
            self._members = tuple(x for x in self._members if x is not m)
        try:
            return comp.detach_context(m.handle)
        except Exception as err:
            _log.error("%s: remove_component: detach_context failed: %r", self._name, err)
            return RTC.RTC_OK

    def activate_component(self, comp):
        return self._request(comp, _ACTIVATE, INACTIVE)

    def deactivate_component(self, comp):
        return self._request(comp, _DEACTIVATE, ACTIVE)

    def reset_component(self, comp):
        return self._request(comp, _RESET, ERROR)

    def get_component_state(self, comp):
        m = self._find(comp)
        return m.curr if m is not None else RTC.CREATED_STATE

    def get_kind(self):
        return RTC.PERIODIC

    # ---- CORBA: ExecutionContextService -------------------------------------------------
    def get_profile(self):
        participants = [m.ref for m in self._members if not m.owner]
        yes_no = "YES" if self._sync[_ACTIVATE] else "NO"
        props = [("type", "PeriodicExecutionContext"), ("rate", "%g" % self._rate),
                 ("sync_transition", yes_no), ("transition_timeout", "%g" % self._timeout[_ACTIVATE]),
                 ("max_catchup", "%d" % self._max_catchup), ("scheduling", self._scheduling)]
        props += [("stats." + key, "%g" % value) for key, value in self.stats().items() if key != "rate"]
        nvlist = [SDOPackage.NameValue(name, CORBA.Any(CORBA.TC_string, value)) for name, value in props]
        return RTC.ExecutionContextProfile(RTC.PERIODIC, self._rate, self._owner_ref, participants, nvlist)

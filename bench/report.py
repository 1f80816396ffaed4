"""Figures, ratios, targets and the printed table, from the results dict (pure)."""
import math

from bench.stats import ratio

# (key path in a runtime's results, label, unit, which way is better)
# better: "low", "high", "zero" (closer to 0 is better; compared by absolute value),
# "nominal" (closer to the nominal period), "noise" (like zero, but values within
# MEMORY_NOISE_KIB count as 0), "info" (shown, not compared)
FIGURES = (
    ("timing.achieved_rate_hz", "achieved rate", "Hz", "high"),
    ("timing.mean_period_error_pct", "mean period error (abs)", "%", "zero"),
    ("timing.drift_ms", "drift over the window (abs)", "ms", "zero"),
    ("timing.period_ms.p50", "period p50", "ms", "nominal"),
    ("timing.period_ms.p99", "period p99", "ms", "low"),
    ("timing.period_ms.p99_9", "period p99.9", "ms", "low"),
    ("timing.period_ms.max", "period max", "ms", "low"),
    ("timing.error_p99_pct", "p99 of abs(period error)", "%", "low"),
    ("timing.overrun_pct", "overruns (>1.5 T)", "%", "low"),
    ("output_timing.period_ms.p99", "JointGripVel stamp period p99", "ms", "low"),
    ("output_timing.period_ms.p99_9", "JointGripVel stamp period p99.9", "ms", "low"),
    ("cost.on_execute_ms.p50", "onExecute p50", "ms", "low"),
    ("cost.on_execute_ms.p99", "onExecute p99", "ms", "low"),
    ("cost.on_execute_ms.max", "onExecute max", "ms", "low"),
    ("cost.in_port_writes_ms.p50", "- of which OutPort.write p50", "ms", "low"),
    ("cost.in_port_reads_ms.p50", "- of which InPort.isNew/read p50", "ms", "low"),
    ("cost.rest_ms.p50", "- of which the rest p50 (component code)", "ms", "info"),
    ("cost.on_execute_cpu_ms.p50", "onExecute CPU p50 (thread CPU clock)", "ms", "low"),
    ("cost.ec_thread_cpu_us_per_cycle", "EC thread CPU per cycle", "us", "low"),
    ("cost.ec_outside_on_execute_cpu_us", "- of which outside onExecute", "us", "low"),
    ("latency.thpos_th.p50", "ThPos->Th p50", "ms", "low"),
    ("latency.thpos_th.p99", "ThPos->Th p99", "ms", "low"),
    ("latency.thpos_th.max", "ThPos->Th max", "ms", "low"),
    ("latency_split.wait_for_cycle.p50", "- ThPos->cycle start p50 (wait)", "ms", "low"),
    ("latency_split.reaction.p50", "- cycle start->Th p50 (reaction)", "ms", "low"),
    ("latency_split.reaction.p99", "- cycle start->Th p99 (reaction)", "ms", "low"),
    ("latency.jointvel_jointgripvel.p50", "JointVel->JointGripVel p50", "ms", "low"),
    ("latency.jointvel_jointgripvel.p99", "JointVel->JointGripVel p99", "ms", "low"),
    ("latency.component_stamp_to_peer.p50", "JointGripVel write->arrival p50", "ms", "low"),
    ("resources.cpu_pct", "CPU (share of one core)", "%", "low"),
    ("resources.cpu_us_per_cycle", "CPU per delivered cycle", "us", "low"),
    ("resources.cpu_per_peer_cpu", "CPU / the peer process's CPU (same window)", "x", "low"),
    ("resources.host_steal_pct", "host steal time (whole machine)", "%", "info"),
    ("resources.rss_kib.max", "RSS max", "KiB", "low"),
    ("resources.rss_growth_kib", "RSS growth over the window (abs)", "KiB", "noise"),
    ("resources.rss_growth_kib_per_h", "RSS growth rate (2nd half, fit)", "KiB/h", "info"),
    ("throughput.limit_hz", "throughput limit (p99 error < 10 %)", "Hz", "high"),
    ("throughput.rate_kept_hz", "highest rate kept (>= 99 % of cycles)", "Hz", "high"),
)
BARE_FIGURES = ("throughput.limit_hz", "throughput.rate_kept_hz", "timing.achieved_rate_hz",
                "timing.mean_period_error_pct", "timing.drift_ms",
                "timing.period_ms.p50", "timing.period_ms.p99", "timing.period_ms.p99_9",
                "timing.period_ms.max", "timing.error_p99_pct", "timing.overrun_pct",
                "resources.cpu_pct")
MEMORY_NOISE_KIB = 256   # one pymalloc arena: growth below this over a window is noise
STEAL_NOTICE_PCT = 5.0   # host steal time (% of the machine's CPU time) the report points out


def get(tree, path):
    for key in path.split("."):
        if not isinstance(tree, dict) or key not in tree:
            return math.nan
        tree = tree[key]
    return tree if isinstance(tree, (int, float)) and not isinstance(tree, bool) else math.nan


def at_least_as_good(ours, theirs, better, nominal=None):
    """Whether ours is at least as good as theirs for a figure (None when not comparable)."""
    if not (math.isfinite(ours) and math.isfinite(theirs)):
        return None
    if better == "low":
        return ours <= theirs
    if better == "high":
        return ours >= theirs
    if better == "zero":
        return abs(ours) <= abs(theirs)
    if better == "noise":
        return max(abs(ours) - MEMORY_NOISE_KIB, 0) <= max(abs(theirs) - MEMORY_NOISE_KIB, 0)
    if better == "nominal":
        return abs(ours - nominal) <= abs(theirs - nominal)
    return None


def comparisons(results, ours="embedded", theirs="openrtm", base="bare_loop"):
    """{path: {"ours", "theirs", "bare", "ours/theirs", "ours/bare", "as_good"}}."""
    runtimes = results.get("runtimes", {})
    nominal = 1e3 / results["settings"]["rate_hz"]
    out = {}
    for path, _, _, better in FIGURES:
        a = get(runtimes.get(ours, {}), path)
        b = get(runtimes.get(theirs, {}), path)
        c = get(results.get(base, {}), path) if path in BARE_FIGURES else math.nan
        if better in ("zero", "noise"):  # sizes of an error: compare magnitudes
            a, b, c = abs(a), abs(b), abs(c)
        # a ratio to a near-zero error of the bare loop says nothing: left out
        to_bare = ratio(a, c) if better not in ("zero", "noise") else math.nan
        out[path] = {"ours": a, "theirs": b, "bare": c, "ours/theirs": ratio(a, b),
                     "ours/bare": to_bare, "as_good": at_least_as_good(a, b, better, nominal)}
    return out


def targets(results, ours="embedded", theirs="openrtm"):
    """The benchmark's targets, each {"target", "value", "limit", "met"} (met None: not measured)."""
    r = dict(results.get("runtimes", {}).get(ours, {}))
    o = results.get("runtimes", {}).get(theirs, {})
    source = "EC ticks"
    if "timing" not in r and "output_timing" in r:   # no cost case: the output stamps
        r["timing"], source = r["output_timing"], "JointGripVel stamps"
    bare = results.get("bare_loop", {})
    period_ms = 1e3 / results["settings"]["rate_hz"]

    def check(name, value, limit, ok):
        met = bool(ok(value, limit)) if math.isfinite(value) and math.isfinite(limit) else None
        return {"target": name, "value": value, "limit": limit, "met": met}

    below = lambda v, lim: v < lim  # noqa: E731
    at_most = lambda v, lim: v <= lim  # noqa: E731
    out = [
        check("mean period error (abs) <= 0.1 % (no drift) [" + source + "]",
              abs(get(r, "timing.mean_period_error_pct")), 0.1, at_most),
        check("overruns (> 1.5 periods) < 0.1 % [" + source + "]", get(r, "timing.overrun_pct"), 0.1, below),
        check("period p99 <= 1.2 x bare loop [ms, " + source + "]", get(r, "timing.period_ms.p99"),
              1.2 * get(bare, "timing.period_ms.p99"), at_most),
        check("period p99.9 <= 1.5 x bare loop [ms, " + source + "]", get(r, "timing.period_ms.p99_9"),
              1.5 * get(bare, "timing.period_ms.p99_9"), at_most),
        check("onExecute p99 < 10 % of the period [ms]", get(r, "cost.on_execute_ms.p99"),
              0.1 * period_ms, below),
        check("ThPos->Th latency p50 < 30 % of the period [ms]", get(r, "latency.thpos_th.p50"),
              0.3 * period_ms, below),
        check("CPU < 15 % of one core", get(r, "resources.cpu_pct"), 15.0, below),
        check("no memory growth beyond noise [KiB over the window]",
              get(r, "resources.rss_growth_kib"), MEMORY_NOISE_KIB, at_most),
        check("CPU at least 3 x lower than OpenRTM [x]",
              ratio(get(o, "resources.cpu_pct"), get(r, "resources.cpu_pct")), 3.0,
              lambda v, lim: v >= lim),
    ]
    compared = comparisons(results, ours, theirs)
    verdicts = {p: c["as_good"] for p, c in compared.items() if c["as_good"] is not None}
    worse = sorted(p for p, ok in verdicts.items() if not ok)
    out.append({"target": "every figure at least as good as OpenRTM",
                "value": "%d of %d" % (len(verdicts) - len(worse), len(verdicts)),
                "limit": "all", "met": (not worse) if verdicts else None, "worse": worse})
    return out


def _floor_cpu(one):
    """A one-process floor's CPU, by thread and per cycle."""
    return "%s %% of a core (the loop's thread %s, the ORB's %s), %s us per cycle" % (
        _fmt(one["cpu_pct"]), _fmt(one.get("loop_thread_cpu_pct")),
        _fmt(one.get("other_threads_cpu_pct")), _fmt(one["cpu_us_per_cycle"]))


def _fmt(value):
    if isinstance(value, str):
        return value
    if value is None or not math.isfinite(value):
        return "-"
    if abs(value) < 5e-4:
        return "0"
    if abs(value) >= 100:
        return "%.0f" % value
    return "%.3g" % value


def table(results, ours="embedded", theirs="openrtm"):
    """The printed table: one row per figure, then the targets."""
    compared = comparisons(results, ours, theirs)
    names = {path: (label, unit) for path, label, unit, _ in FIGURES}
    header = ("figure", "unit", "bare loop", ours, theirs, "ours/theirs", "ours/bare", "")
    rows = []
    for path, c in compared.items():
        label, unit = names[path]
        mark = {True: "", False: "worse", None: ""}[c["as_good"]]
        rows.append((label, unit, _fmt(c["bare"]), _fmt(c["ours"]), _fmt(c["theirs"]),
                     _fmt(c["ours/theirs"]), _fmt(c["ours/bare"]), mark))
    widths = [max(len(str(row[i])) for row in rows + [header]) for i in range(len(header))]
    lines = ["  ".join(str(cell).ljust(w) if i < 2 else str(cell).rjust(w)
                       for i, (cell, w) in enumerate(zip(row, widths, strict=True))).rstrip()
             for row in [header] + rows]
    lines.insert(1, "-" * len(lines[0]))
    lines.append("")
    lines += details(results)
    lines.append("targets (%s):" % ours)
    for t in results.get("targets", []):
        verdict = {True: "met", False: "MISSED", None: "not measured"}[t["met"]]
        lines.append("  %-68s %10s (limit %s)  %s" % (t["target"], _fmt(t["value"]),
                                                       _fmt(t["limit"]), verdict))
        if t.get("worse"):
            lines.append("      worse than OpenRTM: " + ", ".join(names[p][0] for p in t["worse"]))
    return "\n".join(lines)


def details(results):
    """Lines on the load's drift (bare loop at start and end), CPU by thread, profiles."""
    lines = []
    start, end = results.get("bare_loop", {}), results.get("bare_loop_end", {})
    if "timing" in start and "timing" in end:
        lines.append("bare loop at the start / end: period p99 %s / %s ms, p99.9 %s / %s ms" % (
            _fmt(get(start, "timing.period_ms.p99")), _fmt(get(end, "timing.period_ms.p99")),
            _fmt(get(start, "timing.period_ms.p99_9")), _fmt(get(end, "timing.period_ms.p99_9"))))
    steps = {}
    for name, tree in [("bare loop", start)] + list(results.get("runtimes", {}).items()):
        for step in tree.get("throughput", {}).get("steps", []):
            steps.setdefault(step["rate_hz"], {})[name] = step
    if steps:
        lines.append("throughput steps, p99 of abs(period error) % (achieved Hz): " + "; ".join(
            "%g Hz: " % rate + ", ".join("%s %s (%s)" % (name, _fmt(s["error_p99_pct"]),
                                                        _fmt(s["achieved_rate_hz"]))
                                         for name, s in by_name.items())
            for rate, by_name in sorted(steps.items())))
    fl = results.get("orb_floor", {})
    for f in (fl, fl.get("tcp", {}), fl.get("cxx", {})):
        if "four_ports_cpu_pct" in f:
            lines.append("omniORBpy floor (%s%s): %s us CPU per put made, %s us per put served; "
                         "four ports at the nominal rate: %s %% of a core before any runtime "
                         "work" % (f.get("transport", "tcp"),
                                   ", against C++" if f.get("peer") == "cxx" else "",
                                   _fmt(f["client_cpu_us_per_call"]),
                                   _fmt(f["server_cpu_us_per_call"]),
                                   _fmt(f["four_ports_cpu_pct"])))
    for one in (fl.get("one_process_cxx", {}), fl.get("one_process_cxx_deadline", {})):
        if "cpu_pct" in one:
            timeout = one.get("call_timeout_ms", 0)
            lines.append("omniORBpy floor in one process (C++ peer's pattern: %d puts made "
                         "and %d served per cycle, unix, the puts made %s): %s" % (
                             one["calls_per_cycle"], one["calls_per_cycle"],
                             "with a %d ms deadline" % timeout if timeout else "with no deadline",
                             _floor_cpu(one)))
    for against in (fl.get("against_peer", {}), fl.get("against_peer_batched", {})):
        if against.get("peer_cpu_pct"):
            lines.append("omniORBpy floor in one process against the peer itself (its four "
                         "ports, the puts made with a %d ms deadline%s): %s; the peer process "
                         "%s %% (floor / peer: %s); host steal time %s %%" % (
                             against["call_timeout_ms"],
                             ", both sent before either reply is awaited"
                             if against.get("batched") else "", _floor_cpu(against),
                             _fmt(against["peer_cpu_pct"]),
                             _fmt(against["cpu_pct"] / against["peer_cpu_pct"]),
                             _fmt(against.get("host_steal_pct"))))
    counted = results.get("instructions") or {}
    if all(subject in counted for subject in ("comp", "floor", "peer")):
        per_cycle = {subject: counted[subject]["per_cycle"] for subject in ("comp", "floor", "peer")}
        lines.append("instructions per cycle (callgrind, user space, at %s Hz): the component "
                     "%s, the floor against the peer %s, the peer %s (component / floor %s, "
                     "component / peer %s)" % (
                         " and ".join("%g" % rate for rate, _ in counted["comp"]["points"]),
                         _fmt(per_cycle["comp"]), _fmt(per_cycle["floor"]),
                         _fmt(per_cycle["peer"]), _fmt(per_cycle["comp"] / per_cycle["floor"]),
                         _fmt(per_cycle["comp"] / per_cycle["peer"])))
        if "baseline" in counted:
            base = counted["baseline"]["per_cycle"]
            lines.append("instructions per cycle of the baseline's component: %s (this "
                         "checkout / baseline: %s)" % (_fmt(base), _fmt(per_cycle["comp"] / base)))
    for runtime, r in results.get("runtimes", {}).items():
        threads = r.get("resources", {}).get("threads", [])
        if threads:
            busy = ["%s %s%%%s" % (t["name"], _fmt(t["cpu_pct"]),
                                   " (%s)" % t["scheduling"] if t.get("scheduling", "other")
                                   not in ("other", "?") else "")
                    for t in threads if t["cpu_pct"] >= 0.05]
            peer = ("; the peer process: %s%%" % _fmt(r["peer_cpu_pct"])
                    if "peer_cpu_pct" in r else "")
            switches = r["resources"].get("context_switches_per_s")
            if switches is not None:
                rate = results["settings"]["rate_hz"]
                peer += "; context switches per cycle: %s (%s involuntary)" % (
                    _fmt(switches / rate), _fmt(r["resources"]["involuntary_switches_per_s"] / rate))
            lines.append("CPU by thread (%s): %s%s" % (runtime, ", ".join(busy), peer))
        prof = r.get("profile")
        if prof:
            lines.append("py-spy --gil (%s): GIL held %s%% of a core; top self: %s" % (
                runtime, _fmt(prof["gil_held_pct_of_core"]), ", ".join(
                    "%s %s%%" % (f["function"], _fmt(f["pct_of_core"])) for f in prof["self"][:8])))
    stolen = {runtime: r["resources"]["host_steal_pct"]
              for runtime, r in results.get("runtimes", {}).items()
              if r.get("resources", {}).get("host_steal_pct", 0.0) > STEAL_NOTICE_PCT}
    if stolen:
        lines.append("host steal time above %g %% (%s): the hypervisor held this guest's CPUs "
                     "back, and every process here paid for it in CPU and timing; compare such "
                     "windows by the ratio to the peer's CPU, not by their absolute figures" % (
                         STEAL_NOTICE_PCT, ", ".join("%s %s %%" % (runtime, _fmt(pct))
                                                     for runtime, pct in stolen.items())))
    if lines:
        lines.append("")
    return lines


def markdown(results, ours="embedded", theirs="openrtm"):
    """The same table in Markdown, for docs/benchmarks.md (``python -m bench.report``)."""
    compared = comparisons(results, ours, theirs)
    names = {path: (label, unit) for path, label, unit, _ in FIGURES}
    lines = ["| figure | unit | bare loop | %s | %s | ours/theirs | ours/bare |" % (ours, theirs),
             "|---|---|---:|---:|---:|---:|---:|"]
    for path, c in compared.items():
        label, unit = names[path]
        worse = " (worse)" if c["as_good"] is False else ""
        lines.append("| %s | %s | %s | %s | %s | %s%s | %s |" % (
            label, unit, _fmt(c["bare"]), _fmt(c["ours"]), _fmt(c["theirs"]),
            _fmt(c["ours/theirs"]), worse, _fmt(c["ours/bare"])))
    lines += ["", "| target | value | limit | verdict |", "|---|---:|---:|---|"]
    for t in results.get("targets", []):
        verdict = {True: "met", False: "**missed**", None: "not measured"}[t["met"]]
        lines.append("| %s | %s | %s | %s |" % (t["target"], _fmt(t["value"]), _fmt(t["limit"]),
                                               verdict))
    return "\n".join(lines) + "\n"


def header(results):
    """[machine line, settings line] of a results file, as the tables are introduced."""
    m, s = results["machine"], results["settings"]
    machine = "Machine: %d cores (%s), kernel %s, load average at start %s; %s." % (
        m["cores"], m["cpu_model"], m["kernel"],
        "/".join("%.2f" % x for x in m["loadavg_at_start"]), "; ".join(
            "%s: Python %s, omniORB %s%s" % (role, i.get("python"), i.get("omniorb"),
                                             ", OpenRTM-aist-Python %s" % i["openrtm_aist"]
                                             if i.get("openrtm_aist") else "")
            for role, i in m["interpreters"].items()))
    steps = (", throughput steps %s Hz x %g s" % (
        ",".join("%g" % r for r in s["throughput_rates_hz"]), s["step_duration_s"])
        if "throughput" in s["cases"] else "")
    extra = (", component EC thread at SCHED_FIFO %d" % s["ec_priority"]
             if s.get("ec_priority") else "")
    if s.get("chrt"):
        extra += ", component and peer processes%s under chrt -f %d" % (
            " and the bare loop" if s.get("chrt_bare") else "", s["chrt"])
    if s.get("cpu_affinity"):
        extra += ", every process on CPU %s (manager.cpu_affinity, taskset)" % s["cpu_affinity"]
    if s.get("background_load"):
        extra += ", %d background load processes" % s["background_load"]
    if s.get("netns"):
        extra += ", component and peer on two network namespaces (veth, TCP)"
    if s.get("baseline"):
        extra += ", runtime 'baseline' = the component, rtmlite and rtc.conf of %s" % s["baseline"]
    settings = "Settings: %g Hz, %g s windows after %g s warm-up, subscription %s%s, cases %s%s." % (
        s["rate_hz"], s["duration_s"], s["warmup_s"], s.get("subscription", "flush"), extra,
        ",".join(s["cases"]), steps)
    return [machine, settings, peer_line(results)]


def peer_line(results):
    """Which peer ran on the four ports."""
    if not results["settings"].get("peer", True):
        return "Peer: none (--no-peer: no port connected)."
    if results["settings"].get("peer_kind") == "cxx":
        info = results["machine"].get("cxx_peer", {})
        peer = "C++, OpenRTM-aist %s (%s) at %s, bench/cxx/bench_peer.cpp" % (
            info.get("openrtm_version", "?"), info.get("orb", "?"),
            info.get("openrtm_prefix", "?"))
    else:
        peer = "Python, bench/peer.py on rtmlite"
    if results["settings"].get("peer_tcp_only"):
        peer += "; it publishes loopback TCP only"
    return "Peer: %s." % peer


# the figures of an A/B run (--baseline), this checkout against the baseline checkout
AB_FIGURES = ("resources.cpu_pct", "resources.cpu_us_per_cycle", "cost.ec_thread_cpu_us_per_cycle",
              "cost.ec_outside_on_execute_cpu_us", "cost.on_execute_cpu_ms.p50",
              "timing.achieved_rate_hz", "timing.period_ms.p99",
              "timing.overrun_pct", "output_timing.period_ms.p99", "cost.on_execute_ms.p50",
              "cost.on_execute_ms.p99", "cost.in_port_writes_ms.p50", "latency.thpos_th.p50",
              "latency.jointvel_jointgripvel.p50")


def ab_lines(results, ours="embedded", base="baseline"):
    """'A/B' lines: each of AB_FIGURES for this checkout, the baseline and their ratio;
    [] when the run had no baseline."""
    runtimes = results.get("runtimes", {})
    if base not in runtimes or ours not in runtimes:
        return []
    names = {path: (label, unit) for path, label, unit, _ in FIGURES}
    lines = ["A/B: %s (this checkout) vs %s (%s)" % (ours, base,
                                                    results["settings"].get("baseline"))]
    for path in AB_FIGURES:
        a, b = get(runtimes[ours], path), get(runtimes[base], path)
        label, unit = names[path]
        lines.append("  %-44s %10s %10s  x%s" % ("%s [%s]" % (label, unit), _fmt(a), _fmt(b),
                                                _fmt(ratio(a, b))))
    return lines


def main(argv=None):
    """``python -m bench.report [results.json]``: the Markdown tables of a results file
    (what docs/benchmarks.md shows), with its command, machine and settings."""
    import json
    import sys
    argv = sys.argv[1:] if argv is None else argv
    path = argv[0] if argv else "out/bench/results.json"
    with open(path, encoding="utf-8") as f:
        results = json.load(f)
    print("Command: `%s` (started %s, finished %s)\n" % (
        results["command"], results["started"], results.get("finished", "?")))
    print("\n\n".join(header(results)) + "\n")
    print(markdown(results))
    extra = details(results)
    if extra:
        print("\n".join("- " + line for line in extra if line))
    ab = ab_lines(results)
    if ab:
        print("\n```\n%s\n```" % "\n".join(ab))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

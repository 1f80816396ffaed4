"""Pure statistics over recorded time series: periods, overruns, drift, latency, ratios.

Every function takes integer nanosecond arrays (any one clock per series) and returns
plain dicts of floats in milliseconds or percent, so results go straight into JSON.
No clock reads, no I/O.
"""
import math

import numpy as np

PERCENTILES = (("p50", 50.0), ("p99", 99.0), ("p99_9", 99.9))


def _pct(values, q):
    return float(np.percentile(values, q)) if len(values) else math.nan


def summary_ms(values_ns):
    """p50/p99/p99.9/max/mean of a nanosecond array, in milliseconds (NaN when empty)."""
    values = np.asarray(values_ns, dtype=np.float64) / 1e6
    out = {name: _pct(values, q) for name, q in PERCENTILES}
    out["max"] = float(values.max()) if len(values) else math.nan
    out["mean"] = float(values.mean()) if len(values) else math.nan
    out["count"] = int(len(values))
    return out


def period_stats(ticks_ns, rate_hz):
    """The distribution of actual periods of a periodic loop from its tick times.

    - ``period_ms``: p50/p99/p99.9/max/mean of the intervals between ticks;
    - ``error_p99_pct``: p99 of |interval - nominal| as a share of the nominal period
      (the throughput criterion);
    - ``overrun_pct``: share of intervals longer than 1.5 periods (a target of the benchmark);
    - ``mean_period_error_pct`` and ``drift_ms`` / ``drift_ppm``: how far the run's end is
      from where ``n`` nominal periods would put it.
    """
    ticks = np.asarray(ticks_ns, dtype=np.int64)
    nominal_ns = 1e9 / rate_hz
    if len(ticks) < 3:
        return {"error": "too few ticks (%d)" % len(ticks), "ticks": int(len(ticks))}
    intervals = np.diff(ticks)
    span = float(ticks[-1] - ticks[0])
    expected_span = (len(ticks) - 1) * nominal_ns
    return {
        "rate_hz": float(rate_hz),
        "ticks": int(len(ticks)),
        "duration_s": span / 1e9,
        "achieved_rate_hz": (len(ticks) - 1) / span * 1e9 if span > 0 else math.nan,
        "period_ms": summary_ms(intervals),
        "error_p99_pct": _pct(np.abs(intervals - nominal_ns), 99.0) / nominal_ns * 100.0,
        "overrun_pct": float(np.count_nonzero(intervals > 1.5 * nominal_ns) / len(intervals)) * 100,
        "mean_period_error_pct": (span / (len(ticks) - 1) - nominal_ns) / nominal_ns * 100.0,
        "drift_ms": (span - expected_span) / 1e6,
        "drift_ppm": (span - expected_span) / expected_span * 1e6,
    }


def latency_stats(sent_ns, received_ns):
    """p50/p99/max of received - sent, in ms; pairs with a negative latency are clock errors
    and counted, not used."""
    sent = np.asarray(sent_ns, dtype=np.int64)
    received = np.asarray(received_ns, dtype=np.int64)
    delta = received - sent
    bad = int(np.count_nonzero(delta < 0))
    out = summary_ms(delta[delta >= 0])
    out["negative"] = bad
    return out


def first_arrivals(seq, arrival_ns):
    """For each sequence number, the earliest arrival: (unique seqs, their first arrival).

    A sample read in several component cycles is forwarded several times; the latency of
    a sample is that of its first forwarding."""
    seq = np.asarray(seq, dtype=np.int64)
    arrival = np.asarray(arrival_ns, dtype=np.int64)
    if not len(seq):
        return seq, arrival
    order = np.lexsort((arrival, seq))
    seq, arrival = seq[order], arrival[order]
    first = np.ones(len(seq), dtype=bool)
    first[1:] = seq[1:] != seq[:-1]
    return seq[first], arrival[first]


def match_latency(sent_seq, sent_ns, recv_seq, recv_ns):
    """Latency of every sent sample that arrived, by sequence number (first arrival)."""
    rseq, rns = first_arrivals(recv_seq, recv_ns)
    sent_seq = np.asarray(sent_seq, dtype=np.int64)
    sent_ns = np.asarray(sent_ns, dtype=np.int64)
    idx = np.searchsorted(rseq, sent_seq)
    ok = idx < len(rseq)
    ok[ok] = rseq[idx[ok]] == sent_seq[ok]
    out = latency_stats(sent_ns[ok], rns[idx[ok]])
    out["delivered_pct"] = (float(np.count_nonzero(ok) / len(sent_seq)) * 100 if len(sent_seq)
                            else math.nan)
    return out


def rss_growth(times_s, rss_kib, skip_s=0.0):
    """Least-squares slope of resident memory, in KiB per hour, after a warm-up of skip_s."""
    t = np.asarray(times_s, dtype=np.float64)
    m = np.asarray(rss_kib, dtype=np.float64)
    keep = t >= (t[0] + skip_s if len(t) else 0.0)
    t, m = t[keep], m[keep]
    if len(t) < 3 or t[-1] - t[0] <= 0:
        return math.nan
    slope = np.polyfit(t - t[0], m, 1)[0]
    return float(slope * 3600.0)


def ratio(ours, theirs):
    """ours/theirs, NaN when either is missing or theirs is zero."""
    if not _number(ours) or not _number(theirs) or theirs == 0:
        return math.nan
    return float(ours) / float(theirs)


def _number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def flatten(tree, prefix=""):
    """{"a": {"b": 1.0}} -> {"a.b": 1.0}, numbers only (what ratios are taken of)."""
    out = {}
    for key, value in tree.items():
        name = prefix + "." + key if prefix else key
        if isinstance(value, dict):
            out.update(flatten(value, name))
        elif _number(value):
            out[name] = float(value)
    return out

"""PNG plots of recorded port data: rh-demo's run and rh-port's CSV logs.

Both are stacked time series sharing the time axis, drawn by the same helpers.
matplotlib is imported on first use (Agg, no display needed).
"""
from __future__ import annotations

from rh_client import codes


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib import pyplot
    return pyplot


def _stacked(count, height_each=2.75):
    """A figure of ``count`` axes one above the other, sharing the time axis."""
    pyplot = _pyplot()
    fig, axes = pyplot.subplots(count, 1, sharex=True, squeeze=False,
                                figsize=(8, max(3.0, height_each * count)))
    return pyplot, fig, [row[0] for row in axes]


def _series(axis, times, values, label=None, ylabel=None):
    axis.plot(times, values, linewidth=1.2, label=label)
    if ylabel:
        axis.set_ylabel(ylabel)
    axis.grid(True, alpha=0.3)


def _save(pyplot, fig, axes, path, title):
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    pyplot.close(fig)


def demo_png(path, streams):
    """rh-demo: width [mm] and gripper velocity [mm/s] against time, mode changes marked.
    ``streams``: {"width"|"velocity"|"status": [(t, value)]}."""
    pyplot, fig, (top, bottom) = _stacked(2)
    for axis, name, label in ((top, "width", "width [mm]"),
                              (bottom, "velocity", "gripper velocity [mm/s]")):
        rows = [(t, v) for t, v in streams[name] if v is not None]
        _series(axis, [t for t, _ in rows], [v * 1000.0 for _, v in rows], ylabel=label)
    last = None
    for t, values in streams["status"]:
        if values[:1] != last:
            last = values[:1]
            for axis in (top, bottom):
                axis.axvline(t, color="grey", linewidth=0.6, linestyle=":")
            top.annotate(codes.mode_name(values[0]), (t, 1.0), xycoords=("data", "axes fraction"),
                         fontsize=7, rotation=90, va="top", ha="right")
    _save(pyplot, fig, [top, bottom], path,
          "RH_HandCtrlWrapper demo: close on a 30 mm object, then open")


MAX_LINES = 12   # values per port drawn; a long sequence would be an unreadable tangle


def log_png(path, rows, title=None):
    """rh-port's CSV rows (rh_client.portlog.Row): one panel per port, a line per
    numeric value (the first MAX_LINES), against arrival time. The number of panels."""
    ports = list(dict.fromkeys(row.port for row in rows))
    if not ports:
        raise ValueError("no samples to plot")
    pyplot, fig, axes = _stacked(len(ports))
    for axis, port in zip(axes, ports, strict=True):
        mine = [row for row in rows if row.port == port]
        width = min(MAX_LINES, max(len(row.values) for row in mine))
        for column in range(width):
            points = [(row.arrival, _number(row.values[column])) for row in mine
                      if column < len(row.values)]
            points = [(t, v) for t, v in points if v is not None]
            if points:
                _series(axis, [t for t, _ in points], [v for _, v in points],
                        label="[%d]" % column)
        axis.set_ylabel(port, fontsize=8)
        if width > 1:
            axis.legend(fontsize=6, ncol=min(width, 6), loc="upper right")
    _save(pyplot, fig, axes, path, title or "rh-port log")
    return len(ports)


def _number(text):
    """A value cell as a number (booleans as 0/1), None when it is not one."""
    lowered = text.strip().lower()
    if lowered in ("true", "false"):
        return 1.0 if lowered == "true" else 0.0
    try:
        return float(text)
    except ValueError:
        return None

"""The CSV of rh-port: one row per sample, several ports in one file.

    arrival_s,port,tm,values
    0.000412,RH_HandCtrlWrapper0.Th,1766061720.123456789,0.0,0.1,...

``arrival_s``: seconds since the recording started (this process's clock, the same for
every port); ``port``: the port's profile name; ``tm``: the sample's own timestamp,
exact (``sec.nnnnnnnnn``); then the sample's values, one per column, as
rh_client.datatypes flattens them (so rows of different ports differ in length).
``rh-port inject --from-csv`` reads the values back, ``rh-port plot`` draws them.
"""
from __future__ import annotations

import collections
import csv

from rh_client import datatypes

HEADER = ["arrival_s", "port", "tm", "values"]

Row = collections.namedtuple("Row", "arrival port tm values")
"""A row read back: arrival (float s), port, tm (text), values (list of texts)."""


class LogFormatError(ValueError):
    """A file that is not an rh-port CSV."""


class Writer:
    """Rows of samples to an open text file (the header first)."""

    def __init__(self, stream, t0):
        self._csv = csv.writer(stream, lineterminator="\n")
        self._t0 = t0
        self._csv.writerow(HEADER)

    def write(self, sample, data_type):
        self._csv.writerow(["%.6f" % (sample.arrival - self._t0), sample.label,
                            datatypes.stamp_text(sample.value.tm)] +
                           [datatypes.format_leaf(v) for v in data_type.flatten(sample.value)])


def read(path):
    """The rows of an rh-port CSV; LogFormatError naming the line that is wrong."""
    rows = []
    with open(path, newline="", encoding="utf-8") as f:
        lines = csv.reader(f)
        header = next(lines, None)
        if header is None or header[:3] != HEADER[:3]:
            raise LogFormatError("%s: not an rh-port CSV (its first line should be %s)" % (
                path, ",".join(HEADER)))
        for number, cells in enumerate(lines, start=2):
            if not cells:
                continue
            try:
                rows.append(Row(float(cells[0]), cells[1], cells[2], cells[3:]))
            except (ValueError, IndexError):
                raise LogFormatError("%s:%d: not arrival_s,port,tm,values...: %s" % (
                    path, number, ",".join(cells))) from None
    return rows

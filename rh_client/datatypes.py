"""Data port types by the name a port publishes, and their values as flat lists of text.

A port's ``dataport.data_type`` names its type: the repository id (OpenRTM 1.1+, 2.x,
rtmlite: ``IDL:RTC/TimedDoubleSeq:1.0``) or the bare IDL name (C++ OpenRTM 1.0:
``TimedDoubleSeq``). Any struct type whose stubs are loaded can be looked up; importing
rtctree-aist's RTC stubs here loads the basic, extended and interface data types.

Values are shown and given as a flat list of leaves (every member but ``tm``, nested
structs and sequences expanded in member order): ``TimedPose3D`` is six numbers,
``TimedDoubleSeq`` as many as it holds. Building a value from such a list needs the
length of each sequence, so it works for types with at most one sequence (all basic and
extended types); the leaves are checked against their IDL types before anything is
marshalled, so a wrong count or a value out of range is a clear error.
"""
from __future__ import annotations

import time

import omniORB
from omniORB import CORBA, tcInternal as tc
from rtctree.rtc import RTC  # noqa: F401  (registers the RTC data types with omniORB)

from rtmlite import cdr

_INT_RANGES = {
    tc.tv_short: (-2 ** 15, 2 ** 15 - 1), tc.tv_ushort: (0, 2 ** 16 - 1),
    tc.tv_long: (-2 ** 31, 2 ** 31 - 1), tc.tv_ulong: (0, 2 ** 32 - 1),
    tc.tv_longlong: (-2 ** 63, 2 ** 63 - 1), tc.tv_ulonglong: (0, 2 ** 64 - 1),
    tc.tv_octet: (0, 255),
}
_KIND_NAMES = {
    tc.tv_short: "short", tc.tv_ushort: "unsigned short", tc.tv_long: "long",
    tc.tv_ulong: "unsigned long", tc.tv_longlong: "long long",
    tc.tv_ulonglong: "unsigned long long", tc.tv_octet: "octet", tc.tv_float: "float",
    tc.tv_double: "double", tc.tv_boolean: "boolean", tc.tv_char: "char",
    tc.tv_wchar: "wchar", tc.tv_string: "string", tc.tv_wstring: "wstring",
    tc.tv_enum: "enum",
}
_TRUE, _FALSE = ("true", "1", "yes", "on"), ("false", "0", "no", "off")


class UnknownTypeError(LookupError):
    """A data type whose stubs are not loaded (or that is not a data port type)."""


class ValueMismatch(ValueError):
    """Values that do not fit the type: wrong count, wrong kind, out of range."""


def repository_id_of(name):
    """The repository id a published type name stands for (``TimedLong``,
    ``RTC::TimedLong``, ``RTC/TimedLong`` -> ``IDL:RTC/TimedLong:1.0``)."""
    name = name.strip()
    if name.startswith("IDL:"):
        return name
    path = name.replace("::", "/")
    if "/" not in path:
        path = "RTC/" + path
    return "IDL:%s:1.0" % path


def lookup(name):
    """The DataType a port's ``dataport.data_type`` names; UnknownTypeError naming it."""
    if not name or not name.strip():
        raise UnknownTypeError("the port publishes no dataport.data_type (give --type)")
    repo_id = repository_id_of(name)
    desc = omniORB.findType(repo_id)
    if desc is None:
        raise UnknownTypeError("unknown data type %s (no stubs loaded for %s)" % (name, repo_id))
    if not (isinstance(desc, tuple) and desc[0] == tc.tv_struct
            and any(member == "tm" for member, _ in _members(desc))):
        raise UnknownTypeError("%s is not a data port type (a struct with a tm member)" % name)
    return DataType(desc)


def _members(desc):
    """[(name, descriptor)] of a struct descriptor."""
    return [(desc[i], desc[i + 1]) for i in range(4, len(desc), 2)]


def _strip(desc):
    """The descriptor under aliases (typedefs)."""
    while isinstance(desc, tuple) and desc[0] == tc.tv_alias:
        desc = desc[3]
    return desc


def _kind(desc):
    return desc if isinstance(desc, int) else desc[0]


def _is_bytes_seq(desc):
    """sequence<octet> is ``bytes`` in omniORBpy, sequence<char> a ``str``."""
    return _kind(_strip(desc[1])) in (tc.tv_octet, tc.tv_char)


class DataType:
    """One IDL data type: marshalling and the flat-list form of its values."""

    def __init__(self, desc):
        self.cls = desc[1]
        self.repository_id = desc[2]
        self.name = desc[3]
        self._desc = desc
        self.typecode = omniORB.findTypeCode(self.repository_id)
        self._fields = [(n, d) for n, d in _members(desc) if n != "tm"]
        self.leaf_names = []
        self._variable = []       # (path, leaves per element) of each sequence
        for name, member in self._fields:
            self._layout(member, name)
        self.fixed_count = sum(not n.endswith("[...]") for n in self.leaf_names)

    def __repr__(self):
        return "DataType(%s)" % self.repository_id

    # ---- the wire ----------------------------------------------------------------
    def encode(self, value, little=True):
        """Value -> CDR octets; ValueMismatch when omniORB refuses the value."""
        try:
            return cdr.marshal(self.typecode, value, little)
        except CORBA.BAD_PARAM as err:
            raise ValueMismatch("not a %s: %s" % (self.name, "; ".join(
                str(a) for a in err.args[2:] if a) or omniORB.minorCodeToString(err))) from None
        except CORBA.MARSHAL as err:
            raise ValueMismatch("%s cannot be marshalled (%s)" % (
                self.name, omniORB.minorCodeToString(err))) from None

    def decode(self, octets, little=True):
        return cdr.unmarshal(self.typecode, octets, little)

    # ---- flat lists ----------------------------------------------------------------
    def _layout(self, desc, path):
        desc = _strip(desc)
        kind = _kind(desc)
        if kind == tc.tv_struct:
            for name, member in _members(desc):
                self._layout(member, "%s.%s" % (path, name))
        elif kind == tc.tv_array:
            for i in range(desc[2]):
                self._layout(desc[1], "%s[%d]" % (path, i))
        elif kind == tc.tv_sequence:
            names, variable = self.leaf_names, self._variable
            self.leaf_names, self._variable = [], []
            try:
                self._layout(desc[1], path + "[i]")
                per_element, nested = len(self.leaf_names), self._variable
            finally:
                self.leaf_names, self._variable = names, variable
            self._variable.extend(nested + [(path, per_element)])
            self.leaf_names.append(path + "[...]")
        elif kind in _KIND_NAMES:
            self.leaf_names.append(path)
        else:
            raise UnknownTypeError("%s has a member %s of a kind not supported here (%d)" % (
                self.name, path, kind))

    def describe(self):
        """What a flat list of this type holds, for messages."""
        if not self._variable:
            return "%d value%s (%s)" % (self.fixed_count, "" if self.fixed_count == 1 else "s",
                                        " ".join(self.leaf_names))
        return " ".join(self.leaf_names)

    def flatten(self, value):
        """The leaves of a value (tm left out), as Python values."""
        out = []
        for name, member in self._fields:
            _flatten(member, getattr(value, name), out)
        return out

    def build(self, texts, tm=None):
        """A value from a flat list of texts (tm = ``RTC.Time`` or now); ValueMismatch
        when the count or a leaf does not fit."""
        texts = list(texts)
        lengths = self._sequence_lengths(len(texts))
        feed = _Feed(texts, lengths)
        members = [_build(member, feed, name) for name, member in self._fields]
        values = dict(zip((n for n, _ in self._fields), members, strict=True))
        values["tm"] = tm if tm is not None else now()
        args = [values[n] for n, _ in _members(self._desc)]
        return self.cls(*args)

    def _sequence_lengths(self, count):
        if not self._variable:
            if count != self.fixed_count:
                raise ValueMismatch("%s takes %s, got %d" % (self.name, self.describe(), count))
            return []
        if len(self._variable) > 1:
            raise ValueMismatch("%s has several sequences (%s): it cannot be given as one "
                                "list of values" % (self.name, ", ".join(
                                    p for p, _ in self._variable)))
        (path, per_element), = self._variable
        rest = count - self.fixed_count
        if rest < 0 or (per_element and rest % per_element):
            raise ValueMismatch("%s takes %s%s, got %d values" % (
                self.name, self.describe(), "" if per_element == 1 else
                " (%s: %d values per element)" % (path, per_element), count))
        return [rest // per_element if per_element else 0]

    def plain(self, value):
        """The members but tm as JSON-ready Python values (structs as dicts)."""
        return {name: _plain(member, getattr(value, name)) for name, member in self._fields}


def now():
    """The current time as an RTC.Time (OpenRTM's setTimestamp)."""
    return RTC.Time(*divmod(time.time_ns(), 1_000_000_000))


def stamp_text(tm):
    """An RTC.Time as exact seconds text, ``sec.nnnnnnnnn``."""
    return "%d.%09d" % (tm.sec, tm.nsec)


def format_leaf(value):
    """A leaf as text that build() reads back (floats at full precision)."""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _flatten(desc, value, out):
    desc = _strip(desc)
    kind = _kind(desc)
    if kind == tc.tv_struct:
        for name, member in _members(desc):
            _flatten(member, getattr(value, name), out)
    elif kind in (tc.tv_sequence, tc.tv_array):
        if isinstance(value, (bytes, str)) and _is_bytes_seq(desc):
            out.extend(value)           # octets as ints, chars as one-char strings
        else:
            for item in value:
                _flatten(desc[1], item, out)
    elif kind == tc.tv_enum:
        out.append(value._n)
    else:
        out.append(value)


def _plain(desc, value):
    desc = _strip(desc)
    kind = _kind(desc)
    if kind == tc.tv_struct:
        return {name: _plain(member, getattr(value, name)) for name, member in _members(desc)}
    if kind in (tc.tv_sequence, tc.tv_array):
        if isinstance(value, bytes):
            return list(value)
        if isinstance(value, str):
            return value
        return [_plain(desc[1], item) for item in value]
    if kind == tc.tv_enum:
        return value._n
    return value


class _Feed:
    """The texts being consumed by _build, with the lengths of the sequences in order."""

    def __init__(self, texts, lengths):
        self.texts = texts
        self.index = 0
        self.lengths = list(lengths)

    def take(self):
        text = self.texts[self.index]
        self.index += 1
        return self.index, text


def _build(desc, feed, path):
    desc = _strip(desc)
    kind = _kind(desc)
    if kind == tc.tv_struct:
        return desc[1](*[_build(m, feed, "%s.%s" % (path, n)) for n, m in _members(desc)])
    if kind in (tc.tv_sequence, tc.tv_array):
        count = feed.lengths.pop(0) if kind == tc.tv_sequence else desc[2]
        if kind == tc.tv_sequence and desc[2] and count > desc[2]:
            raise ValueMismatch("%s holds at most %d elements, got %d" % (path, desc[2], count))
        items = [_build(desc[1], feed, "%s[%d]" % (path, i)) for i in range(count)]
        element = _kind(_strip(desc[1]))
        if element == tc.tv_octet:
            return bytes(items)
        if element == tc.tv_char:
            return "".join(items)
        return items
    position, text = feed.take()
    try:
        return _leaf(desc, kind, text.strip() if kind not in (tc.tv_string, tc.tv_wstring)
                     else text)
    except ValueError as err:
        raise ValueMismatch("value %d (%s): %s" % (position, path, err)) from None


def _leaf(desc, kind, text):
    name = _KIND_NAMES[kind]
    if kind in _INT_RANGES:
        try:
            number = int(text, 0)
        except ValueError:
            raise ValueError("%r is not an integer (%s)" % (text, name)) from None
        low, high = _INT_RANGES[kind]
        if not low <= number <= high:
            raise ValueError("%d is out of range for %s (%d..%d)" % (number, name, low, high))
        return number
    if kind in (tc.tv_float, tc.tv_double):
        try:
            return float(text)
        except ValueError:
            raise ValueError("%r is not a number (%s)" % (text, name)) from None
    if kind == tc.tv_boolean:
        if text.lower() in _TRUE:
            return True
        if text.lower() in _FALSE:
            return False
        raise ValueError("%r is not a boolean (true/false, 1/0)" % text)
    if kind in (tc.tv_char, tc.tv_wchar):
        if len(text) != 1 or (kind == tc.tv_char and ord(text) > 255):
            raise ValueError("%r is not one %s" % (text, name))
        return text
    if kind in (tc.tv_string, tc.tv_wstring):
        if desc[1] and len(text) > desc[1]:
            raise ValueError("longer than the bound %d of this string" % desc[1])
        return text
    items = desc[3]   # enum: a name or a number
    for item in items:
        if text in (item._n, str(item._v)):
            return item
    raise ValueError("%r is none of %s" % (text, ", ".join(i._n for i in items)))

"""SDO NameValue lists (NVList) as OpenRTM uses them in profiles.

Every value OpenRTM writes is a string Any, except the ``*_ref`` object references
of data ports. Lists received from a peer are edited in place (replace or append),
never rebuilt, so keys we do not know travel back untouched (§4.4: rtcryo saves the
whole list and rtresurrect replays it).
"""
from omniORB import CORBA
from rtctree.rtc import RTC, SDOPackage


def to_any(value):
    """A CORBA.Any for value: strings become string Anys (wstring Anys when not ASCII, see
    text_any), an Any is passed through."""
    if isinstance(value, CORBA.Any):
        return value
    return text_any(str(value))


def text_any(text):
    """A string Any, or a wstring Any for text that is not ASCII: a CORBA string cannot carry
    it (omniORB breaks the connection while answering), and RTSystemEditor sends such
    configuration values as wstrings itself."""
    return CORBA.Any(CORBA.TC_string if text.isascii() else CORBA.TC_wstring, text)


def new_nv(name, value):
    """One NameValue; value is a str (string Any) or a ready CORBA.Any."""
    return SDOPackage.NameValue(name, to_any(value))


def any_to_str(value):
    """The text of an Any: the string itself, else str() of its Python value (as OpenRTM)."""
    try:
        inner = value.value()
    except Exception:  # an Any whose TypeCode omniORB cannot turn into a value
        return ""
    return inner if isinstance(inner, str) else str(inner)


def find_index(nvlist, name):
    """Index of the first entry called name, or -1."""
    for index, nv in enumerate(nvlist):
        if nv.name == name:
            return index
    return -1


def find_value(nvlist, name, default=None):
    """The Python value held by the Any of entry name (a str, an objref, ...), or default."""
    index = find_index(nvlist, name)
    if index < 0:
        return default
    try:
        return nvlist[index].value.value()
    except Exception:
        return default


def set_value(nvlist, name, value):
    """Replace the value of entry name in place, or append the entry."""
    index = find_index(nvlist, name)
    if index < 0:
        nvlist.append(new_nv(name, value))
    else:
        nvlist[index].value = to_any(value)


def set_default(nvlist, name, value):
    """Append entry name only when the list has none; True if it was added."""
    if find_index(nvlist, name) >= 0:
        return False
    nvlist.append(new_nv(name, value))
    return True


def to_dict(nvlist):
    """NVList -> {name: text}; the first entry wins for a name given twice (OpenRTM's find)."""
    result = {}
    for nv in nvlist:
        if nv.name not in result:
            result[nv.name] = any_to_str(nv.value)
    return result


def from_dict(mapping):
    """{name: value} -> NVList of string Anys (values passed through to_any)."""
    return [new_nv(name, value) for name, value in mapping.items()]


def empty_connector_profile():
    """What OpenRTM answers get_connector_profile() with for an unknown id."""
    return RTC.ConnectorProfile("", "", [], [])

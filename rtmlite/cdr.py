"""The ``corba_cdr`` payload: bare CDR of the data struct in the negotiated byte order.

docs/openrtm-wire.md §5: the octets are what ``omniORB.cdrMarshal(tc, value, little)`` returns
*with* the endian argument (no encapsulation octet, alignment from offset 0, padding
content unspecified); OpenRTM C++ and Python produce the same bytes. §4.6: the byte
order is the first item of ``dataport.serializer.cdr.endian``.
"""
import functools

import omniORB
from omniORB import tcInternal

try:        # omniORBpy's C module: its cdrMarshal/cdrUnmarshal without the Python checks
    from omniORB import _omnipy
except ImportError:     # pragma: no cover - every omniORBpy 4.x has it
    _omnipy = None

ENDIAN_KEY = "dataport.serializer.cdr.endian"
DEFAULT_ENDIAN = "little,big"


def typecode_of(value):
    """The TypeCode of an IDL data value (e.g. an RTC.TimedDoubleSeq); TypeError otherwise."""
    repo_id = getattr(value, "_NP_RepositoryId", None)
    if not repo_id:
        raise TypeError("%r is not an IDL-generated data type" % (value,))
    return tcInternal.typeCodeFromClassOrRepoId(type(value))


def repository_id(value):
    """The repository id OpenRTM 1.1+ publishes as dataport.data_type."""
    typecode_of(value)
    return value._NP_RepositoryId


def type_name(value):
    """The bare IDL name C++ OpenRTM 1.0 published instead (``TimedDoubleSeq``)."""
    return typecode_of(value).name()


def marshal(typecode, value, little):
    """Value -> payload bytes; CORBA.BAD_PARAM when value does not match typecode."""
    return omniORB.cdrMarshal(typecode, value, little)


def unmarshal(typecode, data, little):
    """Payload bytes -> value; CORBA.MARSHAL on short, long or malformed data."""
    return omniORB.cdrUnmarshal(typecode, data, little)


def marshaller(typecode):
    """``marshal`` bound to typecode: a callable (value, little) -> payload that is the C
    function itself, no Python frame per call (for the per-cycle path). Make it once the
    ORB is initialised (a connector going live): omniORB.cdrMarshal checks that on every
    call, this does not."""
    if _omnipy is not None and hasattr(typecode, "_d"):
        return functools.partial(_omnipy.cdrMarshal, typecode._d)
    return functools.partial(marshal, typecode)


def unmarshaller(typecode):
    """``unmarshal`` bound to typecode, likewise: (payload, little) -> value."""
    if _omnipy is not None and hasattr(typecode, "_d"):
        return functools.partial(_omnipy.cdrUnmarshal, typecode._d)
    return functools.partial(unmarshal, typecode)


def parse_endian(text):
    """True for little-endian, False for big, from a comma list such as "little,big".

    The first item decides (trimmed, case-insensitive); anything but little/big is a
    ValueError, as OpenRTM refuses the connection then.
    """
    first = str(text).split(",")[0].strip().lower()
    if first == "little":
        return True
    if first == "big":
        return False
    raise ValueError("unsupported CDR endian %r (want little or big)" % (text,))


def negotiate_endian(view):
    """Byte order for a connector from its merged property view (keys without "dataport.").

    No ``serializer.*`` key at all means an old peer: little-endian. A serializer node
    with an empty endian is an error (OpenRTM's setConnectorInfo does the same).
    """
    endian = view.get("serializer.cdr.endian")
    if endian is None:
        if any(key.startswith("serializer.") for key in view):
            raise ValueError("serializer properties present but no serializer.cdr.endian")
        return True
    return parse_endian(endian)

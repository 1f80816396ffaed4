"""The TCP addresses an object reference carries: the IIOP profiles of a stringified IOR.

OpenRTM replaces the configured ``corba.endpoints`` (``127.0.0.1:``, ``all``) by the
addresses the ORB really listens on, read back from an object reference it made, and
components inherit them (docs/openrtm-wire.md §1.3). omniORBpy has no IOR decoder, so
this reads the few fields needed from the CDR encapsulation (CORBA 3, §7.6 and §9.7):
``IOP::IOR`` {type id, profiles}, an IIOP ``ProfileBody`` {version, host, port, object
key, components} and its ``TAG_ALTERNATE_IIOP_ADDRESS`` components {host, port}.
"""
import struct

TAG_INTERNET_IOP = 0
TAG_ALTERNATE_IIOP_ADDRESS = 3


class _Encapsulation:
    """A CDR encapsulation: the byte-order octet, then aligned primitives."""

    def __init__(self, data):
        if not data:
            raise ValueError("an empty encapsulation")
        self._data = bytes(data)
        self._order = "<" if self._data[0] & 1 else ">"
        self._pos = 1

    def _take(self, size, align):
        self._pos += -self._pos % align
        end = self._pos + size
        if end > len(self._data):
            raise ValueError("the encapsulation ends %d octets early" % (end - len(self._data)))
        chunk = self._data[self._pos:end]
        self._pos = end
        return chunk

    def octet(self):
        return self._take(1, 1)[0]

    def ushort(self):
        return struct.unpack(self._order + "H", self._take(2, 2))[0]

    def ulong(self):
        return struct.unpack(self._order + "I", self._take(4, 4))[0]

    def octets(self):
        return self._take(self.ulong(), 1)

    def string(self):
        return self.octets().rstrip(b"\0").decode("latin-1")


def tcp_addresses(ior):
    """[(host, port)] of a stringified IOR ("IOR:" and hex): each IIOP profile's address,
    then its alternate addresses, in the order of the reference. ValueError when the
    string is not an IOR (or is cut short)."""
    if ior[:4].upper() != "IOR:":
        raise ValueError("not a stringified IOR: %.20r" % ior)
    try:
        reference = _Encapsulation(bytes.fromhex(ior[4:]))
    except ValueError as err:
        raise ValueError("not a stringified IOR: %s" % err) from None
    reference.string()                                  # the type id
    addresses = []
    for _ in range(reference.ulong()):
        tag, body = reference.ulong(), reference.octets()
        if tag != TAG_INTERNET_IOP:
            continue
        profile = _Encapsulation(body)
        version = (profile.octet(), profile.octet())
        addresses.append((profile.string(), profile.ushort()))
        profile.octets()                                # the object key
        if version < (1, 1):
            continue                                    # IIOP 1.0 has no components
        for _ in range(profile.ulong()):
            component_tag, data = profile.ulong(), profile.octets()
            if component_tag == TAG_ALTERNATE_IIOP_ADDRESS:
                alternate = _Encapsulation(data)
                addresses.append((alternate.string(), alternate.ushort()))
    return addresses

"""corba_cdr payload bytes (docs/openrtm-wire.md §5) and endian negotiation (§4.6)."""
import struct

import pytest
from hypothesis import given, strategies as st
from omniORB import CORBA
from rtctree.rtc import RTC

from cdr_vectors import CXX_BIG, CXX_LITTLE, TDS_BIG, TDS_LITTLE, masked, tds
from rtmlite import cdr, orb


@pytest.fixture(scope="module", autouse=True)
def orb_ready():
    orb.init(["-ORBendPoint", "giop:tcp:127.0.0.1:"])


def encode(value, little):
    return cdr.marshal(cdr.typecode_of(value), value, little)


@pytest.mark.parametrize("little, wire, cxx", [(True, TDS_LITTLE, CXX_LITTLE),
                                               (False, TDS_BIG, CXX_BIG)])
def test_timed_double_seq_matches_openrtm_bytes(little, wire, cxx):
    payload = encode(tds(), little)
    assert len(payload) == 32
    assert masked(payload) == masked(wire) == masked(cxx)


@pytest.mark.parametrize("little, wire", [(True, TDS_LITTLE), (False, TDS_BIG), (True, CXX_LITTLE),
                                          (False, CXX_BIG)])
def test_openrtm_bytes_decode_whatever_the_padding(little, wire):
    value = cdr.unmarshal(cdr.typecode_of(tds()), wire, little)
    assert (value.tm.sec, value.tm.nsec, value.data) == (0x11223344, 0x55667788, [1.0, -2.5])


@pytest.mark.parametrize("value, hexbytes, pads", [
    (RTC.TimedLong(RTC.Time(1, 2), 3), "01 00 00 00 02 00 00 00 03 00 00 00", ()),
    # No padding (§5.1, alignment from offset 0): the double at offset 8 is already aligned.
    (RTC.TimedDouble(RTC.Time(1, 2), 1.0), "01 00 00 00 02 00 00 00 00 00 00 00 00 00 f0 3f", ()),
    (RTC.TimedString(RTC.Time(1, 2), "ab"), "01 00 00 00 02 00 00 00 03 00 00 00 61 62 00", ()),
    (RTC.TimedLongSeq(RTC.Time(1, 2), [7, 8]),
     "01 00 00 00 02 00 00 00 02 00 00 00 07 00 00 00 08 00 00 00", ()),
    (RTC.TimedDoubleSeq(RTC.Time(1, 2), [1.0]),
     "01 00 00 00 02 00 00 00 01 00 00 00 00 00 00 00 00 00 00 00 00 00 f0 3f", ((12, 16),)),
])
def test_other_types_match_openrtm_little_endian_vectors(value, hexbytes, pads):
    assert masked(encode(value, True), pads) == masked(bytes.fromhex(hexbytes), pads)


@given(st.lists(st.floats(allow_nan=False), max_size=40),
       st.integers(0, 2**32 - 1), st.integers(0, 999_999_999), st.booleans())
def test_timed_double_seq_layout_and_round_trip(data, sec, nsec, little):
    value = tds(sec, nsec, data)
    payload = encode(value, little)
    order = "<" if little else ">"
    assert len(payload) == (12 if not data else 16 + 8 * len(data))
    assert struct.unpack_from(order + "III", payload) == (sec, nsec, len(data))
    if data:
        assert list(struct.unpack_from(order + "%dd" % len(data), payload, 16)) == data
    back = cdr.unmarshal(cdr.typecode_of(value), payload, little)
    assert (back.tm.sec, back.tm.nsec) == (sec, nsec)
    assert back.data == data


@pytest.mark.parametrize("payload", [TDS_LITTLE[:-1], TDS_LITTLE + b"\0\0\0\0", b"garbage",
                                     b"\xff" * 40, b""])
def test_malformed_payload_raises_marshal(payload):
    with pytest.raises(CORBA.MARSHAL):
        cdr.unmarshal(cdr.typecode_of(tds()), payload, True)


def test_marshal_of_wrong_value_raises_bad_param():
    with pytest.raises(CORBA.BAD_PARAM):
        cdr.marshal(cdr.typecode_of(tds()), RTC.TimedLong(RTC.Time(1, 2), 3), True)


def test_type_identity():
    assert cdr.repository_id(tds()) == "IDL:RTC/TimedDoubleSeq:1.0"
    assert cdr.type_name(tds()) == "TimedDoubleSeq"
    with pytest.raises(TypeError):
        cdr.typecode_of(1.5)


@pytest.mark.parametrize("text, little", [("little,big", True), ("big,little", False), ("big", False),
                                          (" Little ", True), ("BIG , little", False)])
def test_parse_endian_takes_the_first_item(text, little):
    assert cdr.parse_endian(text) is little


@pytest.mark.parametrize("text", ["", "middle", ",little", "l"])
def test_parse_endian_rejects_unknown_orders(text):
    with pytest.raises(ValueError):
        cdr.parse_endian(text)


def test_negotiate_endian_from_a_connector_view():
    assert cdr.negotiate_endian({}) is True                     # old peer: no serializer key
    assert cdr.negotiate_endian({"serializer.cdr.endian": "big,little"}) is False
    assert cdr.negotiate_endian({"serializer.cdr.endian": "little"}) is True
    with pytest.raises(ValueError):
        cdr.negotiate_endian({"serializer.cdr.other": "x"})     # node present, endian missing
    with pytest.raises(ValueError):
        cdr.negotiate_endian({"serializer.cdr.endian": ""})

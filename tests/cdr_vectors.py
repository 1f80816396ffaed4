"""OpenRTM's corba_cdr bytes of one TimedDoubleSeq (docs/openrtm-wire.md §5), the vectors
the runtime's CDR and data ports are checked against."""
from rtctree.rtc import RTC

# §5.2, observed on the wire from OpenRTM-aist-Python 2.1.0; bytes 12-15 are padding.
TDS_LITTLE = bytes.fromhex("44 33 22 11 88 77 66 55 02 00 00 00 5b 7f 00 00"
                           "00 00 00 00 00 00 f0 3f 00 00 00 00 00 00 04 c0")
TDS_BIG = bytes.fromhex("11 22 33 44 55 66 77 88 00 00 00 02 00 00 00 00"
                        "3f f0 00 00 00 00 00 00 c0 04 00 00 00 00 00 00")
# §5.3: what OpenRTM C++ (omniORB cdrMemoryStream) produced for the same value.
CXX_LITTLE = bytes.fromhex("44 33 22 11 88 77 66 55 02 00 00 00 01 00 00 00"
                           "00 00 00 00 00 00 f0 3f 00 00 00 00 00 00 04 c0")
CXX_BIG = bytes.fromhex("11 22 33 44 55 66 77 88 00 00 00 02 01 00 00 00"
                        "3f f0 00 00 00 00 00 00 c0 04 00 00 00 00 00 00")


def tds(sec=0x11223344, nsec=0x55667788, data=(1.0, -2.5)):
    return RTC.TimedDoubleSeq(RTC.Time(sec, nsec), list(data))


def masked(payload, pads=((12, 16),)):
    """payload with the padding ranges zeroed (their content is unspecified, §5.2)."""
    out = bytearray(payload)
    for start, end in pads:
        out[start:end] = bytes(end - start)
    return bytes(out)

"""Round trips and bit layout of the 4-byte ranging payloads (11.2.3, 24.1, 26.1-26.2)."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from plume_common import payload as pl


def test_crc4_catalogue_check_value():
    # CRC-4/G-704 check value from the CRC catalogue (Greg Cook's reveng list)
    assert pl.crc4(b'123456789') == 0x7
    assert pl.crc4(b'') == 0


def test_request_layout_by_hand():
    block = pl.encode_request(2, max_filtered_odour=1.0, depth=0.5)
    assert len(block) == pl.BLOCK_BYTES
    # header: address 2 -> 0b10, both flags set -> 0b1011_xxxx
    assert block[0] >> 4 == 0b1011
    # half float 1.0 is 0x3C00 big-endian
    assert block[1:3] == b'\x3c\x00'
    assert block[3] == 5           # 0.5 m / 0.1 m
    expected_crc = pl.crc4(bytes([0xB0, 0x3C, 0x00, 0x05]))
    assert block[0] & 0x0F == expected_crc


def test_reply_layout_by_hand():
    block = pl.encode_reply(1, math.pi / 2, crosswind_scale=1.0)
    assert block[0] >> 4 == 0b0110   # address 1, HAS_CROSSWIND_SCALE, no s_v
    assert block[1] == 64            # pi/2 is a quarter turn of 256 codes
    assert block[2] == round(1.0 / (4.0 / 255.0))   # 64 (63.75 rounds up)
    assert block[3] == 0


@given(address=st.integers(0, 3),
       odour=st.one_of(st.none(), st.floats(0.0, 60000.0)),
       depth=st.one_of(st.none(), st.floats(0.0, 25.5)))
def test_request_round_trip(address, odour, depth):
    decoded = pl.decode_request(pl.encode_request(address, odour, depth))
    assert decoded.leader_address == address
    if odour is None:
        assert decoded.max_filtered_odour is None
    else:
        # half float: 11-bit significand -> relative error <= 2^-11 above the normal range
        assert decoded.max_filtered_odour == pytest.approx(odour, rel=2 ** -11, abs=3e-8)
    if depth is None:
        assert decoded.depth is None
    else:
        assert abs(decoded.depth - depth) <= pl.DEPTH_STEP / 2 + 1e-9


@given(address=st.integers(0, 3),
       heading=st.floats(-20.0, 20.0),
       s_cw=st.one_of(st.none(), st.floats(0.0, 4.0)),
       s_v=st.one_of(st.none(), st.floats(0.0, 4.0)))
def test_reply_round_trip(address, heading, s_cw, s_v):
    decoded = pl.decode_reply(pl.encode_reply(address, heading, s_cw, s_v))
    assert decoded.responder_address == address
    error = pl.wrap_angle(decoded.heading - heading)
    assert abs(error) <= pl.HEADING_STEP / 2 + 1e-9
    assert -math.pi < decoded.heading <= math.pi
    for sent, got in ((s_cw, decoded.crosswind_scale), (s_v, decoded.vertical_scale)):
        if sent is None:
            assert got is None
        else:
            assert abs(got - sent) <= pl.SCALE_STEP / 2 + 1e-9


def test_heading_wrap_codes():
    assert pl.encode_heading(math.pi) == 128
    assert pl.encode_heading(-math.pi) == 128
    assert pl.encode_heading(-pl.HEADING_STEP) == 255
    assert pl.decode_heading(128) == pytest.approx(math.pi)
    assert pl.decode_heading(255) == pytest.approx(-pl.HEADING_STEP)


def test_negative_odour_clips_to_zero():
    assert pl.decode_request(pl.encode_request(0, -3.0)).max_filtered_odour == 0.0


def test_every_single_bit_flip_is_detected():
    block = pl.encode_reply(1, 0.7, 1.2, 0.8)
    for byte in range(4):
        for bit in range(8):
            corrupted = bytearray(block)
            corrupted[byte] ^= 1 << bit
            with pytest.raises(pl.PayloadError, match='crc'):
                pl.decode_reply(bytes(corrupted))


@pytest.mark.parametrize('call, field', [
    (lambda: pl.encode_request(4), 'leader_address'),
    (lambda: pl.encode_request(0, float('nan')), 'max_filtered_odour'),
    (lambda: pl.encode_request(0, 1.0, depth=30.0), 'depth'),
    (lambda: pl.encode_reply(0, float('inf')), 'heading'),
    (lambda: pl.encode_reply(0, 0.0, crosswind_scale=5.0), 'crosswind_scale'),
    (lambda: pl.encode_reply(0, 0.0, vertical_scale=-0.1), 'vertical_scale'),
    (lambda: pl.decode_reply(b'\x00\x00\x00'), 'reply.payload'),
    (lambda: pl.decode_request(b'\x00' * 5), 'request.payload'),
])
def test_bad_input_names_the_field(call, field):
    with pytest.raises(pl.PayloadError, match=field):
        call()

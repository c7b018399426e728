"""Framing and record codecs: golden vectors, round trips, and fuzzing with exact bad counts."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sensor_drivers.core.framing import (MAX_ENCODED, FrameDecoder, FramingError, LineDecoder,
                                         cobs_decode, cobs_encode, crc16, decode_frame,
                                         encode_frame, encode_sentence, parse_sentence)
from sensor_drivers.core.parsers import DeviceParser, GpsCompassParser, GpsFix, Heading
from sensor_drivers.core.records import (ODOR_VOC, WIND_RAW, OdourVoc, RabRaw, SalinitySample,
                                         Status, WindDir, WindRaw, decode_record, record_frame,
                                         pump_state_byte)

# worked vector of PROTOCOLS.md section 2 (a WIND_DIR payload without t_ms)
GOLDEN_BODY = bytes.fromhex('01 12 05 08 0c 00 55 21 00 c0 fc ff')
GOLDEN_WIRE = bytes.fromhex('06 01 12 05 08 0c 03 55 21 06 c0 fc ff e1 77 00')


def test_crc_check_value():
    assert crc16(b'123456789') == 0x29B1
    assert crc16(GOLDEN_BODY) == 0x77E1


def test_golden_frame_encode_and_decode():
    payload = GOLDEN_BODY[4:]
    assert encode_frame(0x12, 5, payload) == GOLDEN_WIRE
    frame = decode_frame(GOLDEN_WIRE[:-1])
    assert (frame.type, frame.seq, frame.payload) == (0x12, 5, payload)
    # sample=12, angle=8533 (187.5 deg), loglik=-212992 (-3.25 in Q16.16)
    assert int.from_bytes(frame.payload[0:2], 'little') == 12
    assert int.from_bytes(frame.payload[2:4], 'little') == 8533
    assert int.from_bytes(frame.payload[4:8], 'little', signed=True) == -212992


def test_cobs_known_vectors():
    assert cobs_encode(b'') == b'\x01'
    assert cobs_encode(b'\x00') == b'\x01\x01'
    assert cobs_encode(b'\x11\x22\x00\x33') == b'\x03\x11\x22\x02\x33'
    long = bytes(range(1, 255))  # 254 non-zero bytes: one full block
    assert cobs_encode(long) == b'\xff' + long + b'\x01'
    assert cobs_decode(cobs_encode(long)) == long
    with pytest.raises(FramingError, match='cobs'):
        cobs_decode(b'\x05\x11')


@given(st.binary(max_size=600))
@settings(max_examples=300, deadline=None)
def test_cobs_round_trip(data):
    encoded = cobs_encode(data)
    assert 0 not in encoded
    assert cobs_decode(encoded) == data


@pytest.mark.parametrize('wire, kind', [
    (encode_frame(0x10, 1, b'abc')[:-1][:-1] + b'\x01', 'crc'),
    (cobs_encode(b'\x02\x10\x01\x00' + crc16(b'\x02\x10\x01\x00').to_bytes(2, 'little')),
     'version'),
    (cobs_encode(b'\x01\x10\x01\x05ab' + crc16(b'\x01\x10\x01\x05ab').to_bytes(2, 'little')),
     'length'),
    (cobs_encode(b'\x01\x10'), 'short'),
])
def test_decode_frame_error_kinds(wire, kind):
    with pytest.raises(FramingError) as info:
        decode_frame(wire)
    assert info.value.kind == kind


def test_stream_decoder_split_chunks_and_seq_gaps():
    wire = encode_frame(0x10, 1, b'one') + encode_frame(0x10, 2, b'two') + \
        encode_frame(0x10, 5, b'five')
    decoder = FrameDecoder()
    frames = []
    for k in range(len(wire)):  # one byte at a time
        frames += decoder.feed(wire[k:k + 1])
    assert [f.payload for f in frames] == [b'one', b'two', b'five']
    assert decoder.counters['seq_gaps'] == 2 and decoder.bad_frames == 0


def _reference_chunk_count(data: bytes) -> int:
    """Number of frames a decoder must account for (good or bad) in ``data``."""
    count = 0
    for chunk in data.split(b'\x00')[:-1]:
        if chunk:
            count += 1
    tail = data.split(b'\x00')[-1]
    if len(tail) > MAX_ENCODED:
        count += 1
    return count


@given(st.lists(st.binary(max_size=400), max_size=8))
@settings(max_examples=400, deadline=None)
def test_frame_decoder_accounts_for_every_chunk(chunks):
    data = b''.join(chunks)
    decoder = FrameDecoder()
    for chunk in chunks:
        decoder.feed(chunk)
    assert decoder.counters['frames_ok'] + decoder.bad_frames == _reference_chunk_count(data)


def _corrupt_encoded(rng, wire: bytes) -> bytes:
    """Flip one bit of one non-delimiter byte, keeping the byte non-zero."""
    body = bytearray(wire[:-1])
    while True:
        index = int(rng.integers(len(body)))
        flipped = body[index] ^ (1 << int(rng.integers(8)))
        if flipped != 0:
            body[index] = flipped
            return bytes(body) + b'\x00'


def _random_record(rng, kind: int):
    if kind == 0:
        return WindRaw(int(rng.integers(2**32)), int(rng.integers(2**16)),
                       tuple(int(v) for v in rng.integers(0, 2**16, 6)))
    if kind == 1:
        return OdourVoc(int(rng.integers(2**32)), int(rng.integers(2**16)),
                        tuple(int(v) for v in rng.integers(0, 2**16, 3)),
                        tuple(int(v) for v in rng.integers(0, 4097, 3)))
    return RabRaw(int(rng.integers(2**32)), int(rng.integers(2**16)), int(rng.integers(32)),
                  tuple(int(v) for v in rng.integers(-2**15, 2**15, 8)))


@pytest.mark.parametrize('device, kind', [('wind', 0), ('odour', 1), ('ir', 2)])
def test_fuzz_10000_binary_frames_every_bad_one_counted(device, kind):
    """10 000 frames per parser: valid, bit-flipped, truncated, garbage; exact accounting."""
    rng = np.random.default_rng(2016 + kind)
    parser = DeviceParser(device, 'binary')
    expected_good = expected_bad = 0
    records_out = []
    stream = bytearray()
    for seq in range(10000):
        record = _random_record(rng, kind)
        wire = record_frame(record, seq)
        action = rng.random()
        if action < 0.6:
            expected_good += 1
        elif action < 0.8:
            wire = _corrupt_encoded(rng, wire)
            expected_bad += 1
        elif action < 0.9:  # truncated: the cut frame reaches the next delimiter
            wire = wire[:int(rng.integers(1, len(wire) - 1))] + b'\x00'
            expected_bad += 1
        else:  # a valid frame of another device
            other = _random_record(rng, (kind + 1) % 3)
            wire = record_frame(other, seq)
            expected_bad += 1
        stream += wire
        if len(stream) > 4096 or seq == 9999:
            cut = int(rng.integers(len(stream)))
            records_out += parser.feed(bytes(stream[:cut]))
            records_out += parser.feed(bytes(stream[cut:]))
            stream.clear()
    assert parser.counters['records_ok'] == expected_good == len(records_out)
    assert parser.bad_frames == expected_bad


@given(st.binary(max_size=2000))
@settings(max_examples=300, deadline=None)
def test_device_parsers_never_raise_on_garbage(data):
    for device in ('wind', 'odour', 'ir', 'salinity'):
        for protocol in ('binary', 'nmea'):
            parser = DeviceParser(device, protocol)
            records = parser.feed(data)
            # every byte is either in an accepted record, a counted bad frame or still
            # waiting for its frame's end: nothing is accepted twice, nothing raises
            assert len(records) == parser.counters['records_ok']
            assert len(records) + parser.bad_frames <= len(data)
    GpsCompassParser().feed(data)


def test_record_round_trips_and_validation():
    for record in [WindRaw(1, 2, (3, 4, 5, 6, 7, 8)),
                   WindDir(9, 12, 187.5 / 360 * 2 * math.pi, -3.25),
                   OdourVoc(1, 57, (18234, 0, 0), (0, 4096, 2048)),
                   RabRaw(4, 57, 3, (812, 4410, 9120, 3980, 601, 120, 40, -77)),
                   SalinitySample(5, 6, 34.5, 12.25, 4.5),
                   Status(7, 3, 123456, 0, 2)]:
        frame = decode_frame(record_frame(record, 0)[:-1])
        decoded = decode_record(frame)
        if isinstance(record, WindDir):
            assert decoded.angle == pytest.approx(record.angle, abs=2 * math.pi / 0x4000)
            assert decoded.log_likelihood == -3.25
        else:
            assert decoded == pytest.approx(record) if isinstance(record, SalinitySample) \
                else decoded == record
    bad_pump = encode_frame(ODOR_VOC, 0, (1).to_bytes(4, 'little') + bytes(2) + bytes(6) +
                            (5000).to_bytes(2, 'little') + bytes(4))
    with pytest.raises(FramingError, match='pump'):
        decode_record(decode_frame(bad_pump[:-1]))
    with pytest.raises(FramingError, match='expected'):
        decode_record(decode_frame(encode_frame(WIND_RAW, 0, b'short')[:-1]))
    assert pump_state_byte(0) == 255 and pump_state_byte(4096) == 0
    assert pump_state_byte(2048) == 128


# computed vectors of PROTOCOLS.md section 3
@pytest.mark.parametrize('line, name, fields', [
    ('$WIND,12,187.50,-3.2500*19', 'WIND', ['12', '187.50', '-3.2500']),
    ('$NTC,12,31012,30877,30550,30901,31200,31044*76', 'NTC',
     ['12', '31012', '30877', '30550', '30901', '31200', '31044']),
    ('$VOC,57,18234,0,0*64', 'VOC', ['57', '18234', '0', '0']),
    ('$RAB,57,3,812,4410,9120,3980,601,120,40,77*52', 'RAB',
     ['57', '3', '812', '4410', '9120', '3980', '601', '120', '40', '77']),
])
def test_golden_sentences(line, name, fields):
    assert parse_sentence(line.encode() + b'\r\n') == (name, fields)
    assert encode_sentence(name, fields) == line.encode() + b'\r\n'


@pytest.mark.parametrize('line, kind', [
    (b'$VOC,57,18234,0,0*65', 'checksum'),
    (b'$VOC,57,18234,0,0', 'no_checksum'),
    (b'$VOC,57,18234,0,0*6', 'checksum'),
    (b'VOC,57*00', 'malformed'),
    (b'$' + b'1' * 130 + b'*00', 'too_long'),
])
def test_sentence_errors(line, kind):
    with pytest.raises(FramingError) as info:
        parse_sentence(line)
    assert info.value.kind == kind


def test_line_records_decode_exactly():
    wind = DeviceParser('wind', 'nmea').feed(b'$WIND,12,187.50,-3.2500*19\r\n')
    assert wind == [WindDir(0, 12, math.radians(187.5), -3.25)]
    parser = DeviceParser('ir', 'nmea')
    records = parser.feed(b'noise$RAB,57,3,812,4410,9120,3980,601,120,40,77*52\r\n')
    assert records == [RabRaw(0, 57, 3, (812, 4410, 9120, 3980, 601, 120, 40, 77))]
    parser = DeviceParser('odour', 'nmea')
    expected = OdourVoc(0, 57, (18234, 0, 0), (4096, 4096, 4096))
    assert parser.feed(b'$VOC,57,18234,0,0*64\r\n') == [expected]


_SUBSTITUTES = b'GHIJKLMNOPQRSTUVWXYZ'


@pytest.mark.parametrize('device, sentence', [
    ('wind', ('NTC', [12, 31012, 30877, 30550, 30901, 31200, 31044])),
    ('odour', ('VOC', [57, 18234, 0, 0])),
    ('ir', ('RAB', [57, 3, 812, 4410, 9120, 3980, 601, 120, 40, 77])),
    ('salinity', ('SAL', [3, '34.500', '15.20', '4.2100'])),
])
def test_fuzz_10000_lines_every_bad_one_counted(device, sentence):
    rng = np.random.default_rng(7)
    parser = DeviceParser(device, 'nmea')
    good = bad = 0
    stream = bytearray()
    line = encode_sentence(*sentence)
    for k in range(10000):
        action = rng.random()
        text = bytearray(line)
        if action < 0.6:
            good += 1
        elif action < 0.85:  # one character substituted (never $, *, CR, LF or a hex digit)
            index = int(rng.integers(1, len(text) - 2))
            choices = _SUBSTITUTES.replace(bytes([text[index]]), b'')
            text[index] = choices[int(rng.integers(len(choices)))]
            bad += 1
        elif action < 0.95:  # cut short and restarted by the next '$'
            text = text[:int(rng.integers(1, len(text) - 2))]
            bad += 1
        else:  # overlong
            text = b'$' + bytes(rng.integers(0x30, 0x3A, 200).astype(np.uint8)) + b'\r\n'
            bad += 1
        stream += text
        if len(stream) > 2000 or k == 9999:
            parser.feed(bytes(stream))
            stream.clear()
    parser.feed(b'$')  # terminates a trailing cut-short line
    assert parser.counters['records_ok'] == good
    assert parser.bad_frames == bad


@given(st.lists(st.sampled_from([b'$', b'*', b',', b'\r', b'\n', b'A', b'1', b'\xff', b'NTC']),
                max_size=300))
@settings(max_examples=300, deadline=None)
def test_line_decoder_never_raises(tokens):
    decoder = LineDecoder()
    decoder.feed(b''.join(tokens))
    assert decoder.counters['lines_ok'] + decoder.bad_frames <= b''.join(tokens).count(b'$')


def test_gps_and_compass_sentences():
    parser = GpsCompassParser()
    out = parser.feed(b'$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n')
    assert out == [GpsFix(48 + 7.038 / 60, 11 + 31.0 / 60, 545.4, 1, 8, 0.9)]
    hdt = encode_sentence('HEHDT', ['274.07', 'T'])
    hdg = encode_sentence('HCHDG', ['101.1', '', '', '7.1', 'W'])
    bad = b'$HEHDT,274.07,T*00\r\n'
    out = parser.feed(hdt + hdg + bad + encode_sentence('GPGSV', ['1', '1']))
    assert out[0] == Heading(274.07)
    assert out[1].heading_deg == pytest.approx(94.0)
    assert parser.counters['checksum'] == 1 and parser.counters['ignored'] == 1
    nofix = parser.feed(encode_sentence('GPGGA', ['1', '', '', '', '', '0', '0', '', '']))
    assert nofix[0].quality == 0 and math.isnan(nofix[0].latitude)

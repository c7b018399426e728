"""Base driver cores, and 10 000-frame fuzzing of the remaining parsers (salinity, GPS, bases)."""

import math
import struct

import numpy as np
import pytest

from sensor_drivers.core.base import (BASE_ENCODERS, BASE_SPEED, DifferentialDriveBase,
                                      MedusaBase)
from sensor_drivers.core.framing import decode_frame, encode_frame, encode_sentence
from sensor_drivers.core.parsers import DeviceParser, GpsCompassParser, format_nmea_coordinate
from sensor_drivers.core.records import SalinitySample, record_frame


def _encoder_frame(seq, t_ms, left, right):
    return encode_frame(BASE_ENCODERS, seq % 256, struct.pack('<Iii', t_ms, left, right))


def test_differential_drive_speeds_and_saturation():
    base = DifferentialDriveBase(axle_length=0.1, max_wheel_speed=0.3)
    assert base.wheel_speeds(0.1, 1.0) == pytest.approx((0.05, 0.15))
    # saturation keeps the curvature: ratio left/right unchanged
    left, right = base.wheel_speeds(0.5, 2.0)
    assert max(abs(left), abs(right)) == pytest.approx(0.3)
    assert left / right == pytest.approx((0.5 - 0.1) / (0.5 + 0.1))
    frame = decode_frame(base.speed_frame(7, 0.1, 1.0)[:-1])
    assert frame.type == BASE_SPEED and struct.unpack('<hh', frame.payload) == (50, 150)


def test_encoder_increments_and_17_1_rotation():
    base = DifferentialDriveBase(axle_length=0.0841, ticks_per_metre=1000.0)
    assert base.feed(_encoder_frame(0, 1000, 500, 500)) == []       # origin
    out = base.feed(_encoder_frame(1, 1100, 510, 530) + _encoder_frame(2, 2 ** 32 - 50, 0, 0))
    assert out[0].left == pytest.approx(0.010) and out[0].right == pytest.approx(0.030)
    assert out[0].interval == pytest.approx(0.1)
    # (17.1): delta theta = (delta_r - delta_l) / l
    assert base.heading_change(out[0]) == pytest.approx(0.020 / 0.0841)
    wrapped = base.feed(_encoder_frame(3, 50, 0, 0))[0]
    assert wrapped.interval == pytest.approx(0.1)  # 32-bit board time wraps
    base.feed(encode_frame(BASE_ENCODERS, 4, b'short'))
    assert base.bad_frames == 1


def test_medusa_reference_and_navigation_lines():
    assert MedusaBase.reference_line(0.5, math.pi / 2, 0.0) == encode_sentence(
        'REF', ['0.500', '90.00', '0.00'])
    with pytest.raises(ValueError, match='heading'):
        MedusaBase.reference_line(0.5, math.nan, 0.0)
    base = MedusaBase()
    states = base.feed(encode_sentence('NAV', [1, 10.0, -5.0, 0.5, 90.0, 1.2, 0.0, 5.0]) +
                       b'$NAV,1,2*00\r\n' + encode_sentence('NAV', [1, 'x', 0, 0, 0, 0, 0, 0]))
    assert len(states) == 1
    assert states[0].yaw == pytest.approx(math.pi / 2) and states[0].r == pytest.approx(
        math.radians(5.0))
    assert base.bad_frames == 2


def _i32(value):
    return ((value + 2 ** 31) % 2 ** 32) - 2 ** 31


def test_fuzz_10000_base_encoder_frames():
    rng = np.random.default_rng(11)
    base = DifferentialDriveBase()
    good = bad = 0
    stream = bytearray()
    # plausible records (jumps are the plausibility fuzz's business): board time from a
    # random start, 10-200 ms apart, wrapping; counts a random walk below the wheel-speed
    # bound, wrapping as i32
    t_ms, left, right = int(rng.integers(2 ** 32)), 0, 0
    for seq in range(10000):
        interval = int(rng.integers(10, 200))
        t_ms = (t_ms + interval) % 2 ** 32
        step = 0.9 * base.max_increment_ticks(interval / 1000.0)
        left, right = (_i32(v + int(rng.uniform(-step, step))) for v in (left, right))
        wire = _encoder_frame(seq, t_ms, left, right)
        if rng.random() < 0.3:
            body = bytearray(wire[:-1])
            while True:  # one bit flipped, never into the 0x00 delimiter
                index = int(rng.integers(len(body)))
                flipped = body[index] ^ (1 << int(rng.integers(8)))
                if flipped:
                    break
            body[index] = flipped
            wire = bytes(body) + b'\x00'
            bad += 1
        else:
            good += 1
        stream += wire
    increments = base.feed(bytes(stream))
    assert len(increments) == good - 1  # the first good record only sets the origin
    assert base.bad_frames == bad


def test_fuzz_10000_salinity_frames():
    rng = np.random.default_rng(12)
    parser = DeviceParser('salinity', 'binary')
    good = bad = 0
    stream = bytearray()
    for seq in range(10000):
        salinity = float(rng.uniform(0.0, 40.0))
        if rng.random() < 0.2:  # CRC-valid but out of range: a payload error
            salinity = float(rng.choice([-1.0, 100.0, math.nan]))
            bad += 1
        else:
            good += 1
        stream += record_frame(SalinitySample(0, seq % 65536, salinity, 15.0, 4.2), seq)
    assert len(parser.feed(bytes(stream))) == good
    assert parser.bad_frames == bad and parser.counters['payload'] == bad


def test_fuzz_10000_gps_sentences():
    rng = np.random.default_rng(13)
    parser = GpsCompassParser()
    good = bad = 0
    stream = bytearray()
    for k in range(10000):
        lat, lon = float(rng.uniform(-89, 89)), float(rng.uniform(-179, 179))
        lat_text, ns = format_nmea_coordinate(lat, True)
        lon_text, ew = format_nmea_coordinate(lon, False)
        if rng.random() < 0.5:
            line = encode_sentence('GPGGA', ['120000.00', lat_text, ns, lon_text, ew, '4',
                                             '12', '0.8', '3.2', 'M', '0.0', 'M', '', ''])
        else:
            line = encode_sentence('HEHDT', [f'{rng.uniform(0, 360):.2f}', 'T'])
        action = rng.random()
        if action < 0.7:
            good += 1
        elif action < 0.85:  # checksum digit replaced by a non-hex letter
            line = line[:-3] + b'Z' + line[-2:]
            bad += 1
        else:  # a field made non-numeric, checksum recomputed: a payload error
            name, *fields = line[1:line.index(b'*')].decode().split(',')
            fields[1 if name == 'GPGGA' else 0] = 'nan?'
            line = encode_sentence(name, fields)
            bad += 1
        stream += line
    out = parser.feed(bytes(stream))
    assert len(out) == good and parser.bad_frames == bad


def test_nmea_coordinate_round_trip():
    for value in (48.1173, -9.3, 0.0, 179.99999, -89.5):
        is_lat = abs(value) <= 90
        text, hemisphere = format_nmea_coordinate(value, is_lat)
        parser = GpsCompassParser()
        if is_lat:
            fix = parser.feed(encode_sentence('GPGGA', ['0', text, hemisphere, '00000.0', 'E',
                                                        '1', '5', '1.0', '0', 'M', '', '',
                                                        '', '']))[0]
            assert fix.latitude == pytest.approx(value, abs=1e-8)

"""Plausibility limits, stream resynchronisation, bounded hand-over, sim sample instants."""

import math
import socket
import struct
import threading

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from plume_common.payload import encode_reply, encode_request

from sensor_drivers.core.base import (BASE_ENCODERS, DifferentialDriveBase, MedusaBase,
                                      reference_problem, twist_problem)
from sensor_drivers.core.framing import encode_frame, encode_sentence
from sensor_drivers.core.modem import MicronModemCore, MicronStreamParser, block_crc_ok
from sensor_drivers.core.parsers import DeviceParser, GpsCompassParser
from sensor_drivers.core.records import SalinitySample, record_frame
from sensor_drivers.core.sampling import (SampleSchedule, TruthHistory, pose_problem,
                                          sample_horizon)
from sensor_drivers.core.transport import ReceiveQueue, SerialTransport


def _encoders(seq, t_ms, left, right):
    return encode_frame(BASE_ENCODERS, seq % 256, struct.pack('<Iii', t_ms % 2 ** 32,
                                                              left, right))


def _i32(value):
    return ((value + 2 ** 31) % 2 ** 32) - 2 ** 31


# ---- encoders ------------------------------------------------------------------------------

def test_encoder_jump_rejected_and_origin_retaken():
    base = DifferentialDriveBase()   # 147816 ticks/m, 0.3 m/s
    assert base.feed(_encoders(0, 1000, 0, 0)) == []
    # a 2^31-tick jump in 100 ms (14.5 km) is no wheel increment
    assert base.feed(_encoders(1, 1100, 2 ** 31 - 1, 0)) == []
    assert base.counters['encoder_jump'] == 1 and base.bad_frames == 1
    # the origin moved to the jump: the next plausible record gives a normal increment
    out = base.feed(_encoders(2, 1200, 2 ** 31 - 1 + 0 * 1, 1000))
    assert len(out) == 1 and out[0].right == pytest.approx(1000 / 147816.0)
    assert out[0].left == 0.0


def test_encoder_i32_wrap_is_a_small_increment():
    base = DifferentialDriveBase()
    base.feed(_encoders(0, 0, 2 ** 31 - 500, -2 ** 31 + 500))
    out = base.feed(_encoders(1, 100, _i32(2 ** 31 - 500 + 1500), _i32(-2 ** 31 + 500 - 1500)))
    assert len(out) == 1
    assert out[0].left == pytest.approx(1500 / 147816.0)
    assert out[0].right == pytest.approx(-1500 / 147816.0)
    assert base.counters['encoder_jump'] == 0


def test_encoder_interval_zero_and_board_time_going_back():
    base = DifferentialDriveBase()
    base.feed(_encoders(0, 5000, 0, 0))
    assert base.feed(_encoders(1, 5000, 10, 10)) == []          # same board time
    assert base.feed(_encoders(2, 4999, 10, 10)) == []          # back: 49.7 days "later"
    assert base.counters['encoder_interval'] == 2
    out = base.feed(_encoders(3, 5099, 100, 100))
    assert len(out) == 1 and out[0].interval == pytest.approx(0.1)


@given(st.lists(st.tuples(st.integers(0, 2 ** 32 - 1), st.integers(-2 ** 31, 2 ** 31 - 1),
                          st.integers(-2 ** 31, 2 ** 31 - 1)), max_size=40))
@settings(max_examples=300, deadline=None)
def test_encoder_fuzz_every_increment_within_the_wheel_speed_bound(records):
    base = DifferentialDriveBase()
    stream = b''.join(_encoders(k, *r) for k, r in enumerate(records))
    for inc in base.feed(stream):
        bound = base.max_increment_ticks(inc.interval) / base.ticks_per_metre
        assert math.isfinite(inc.left) and math.isfinite(inc.right)
        assert 0.0 < inc.interval <= 10.0
        assert abs(inc.left) <= bound and abs(inc.right) <= bound


def test_non_finite_commands_never_reach_the_wire():
    base = DifferentialDriveBase()
    for v, omega in ((math.nan, 0.0), (0.0, math.inf), (-math.inf, math.nan)):
        frame = base.speed_frame(1, v, omega)
        assert frame == base.speed_frame(1, 0.0, 0.0)       # a stop
    assert base.counters['command_not_finite'] == 3
    assert twist_problem(math.nan, 0.0) == 'cmd_not_finite'
    assert twist_problem(1e300, 0.0) == 'cmd_out_of_range'
    assert twist_problem(0.2, -1.0) is None
    assert reference_problem(1.0, math.inf, 0.0) == 'reference_not_finite'
    assert reference_problem(1.0, 0.5, 1e9) == 'reference_out_of_range'
    assert reference_problem(1.0, 0.5, 2.0) is None


def test_medusa_nav_bounds():
    base = MedusaBase()
    good = encode_sentence('NAV', ['10', '1.0', '2.0', '0.5', '90.0', '1.0', '0.0', '2.0'])
    far = encode_sentence('NAV', ['10', '1e300', '2.0', '0.5', '90.0', '1.0', '0.0', '2.0'])
    fast = encode_sentence('NAV', ['10', '1.0', '2.0', '0.5', '90.0', '1e4', '0.0', '2.0'])
    out = base.feed(good + far + fast + good)
    assert len(out) == 2 and base.counters['nav_range'] == 2


# ---- GPS and salinity ----------------------------------------------------------------------

def _gga(lat='4807.038', alt='545.4', hdop='0.9', sats='08', quality='1'):
    return encode_sentence('GPGGA', ['123519', lat, 'N', '01131.000', 'E', quality, sats, hdop,
                                     alt, 'M', '46.9', 'M', '', ''])


@pytest.mark.parametrize('field, value, reason', [
    ('alt', 'inf', 'gps_altitude'), ('alt', 'nan', 'gps_altitude'),
    ('alt', '1e7', 'gps_altitude'), ('hdop', 'inf', 'gps_hdop'), ('hdop', 'nan', 'gps_hdop'),
    ('hdop', '1e200', 'gps_hdop'), ('hdop', '-1', 'gps_hdop'),
    ('sats', '1000', 'gps_satellites'), ('quality', '42', 'gps_quality'),
    ('lat', '9107.000', 'gps_coordinate'), ('lat', '48nan', 'gps_coordinate')])
def test_gps_implausible_fields_rejected_by_reason(field, value, reason):
    parser = GpsCompassParser()
    out = parser.feed(_gga(**{field: value}) + _gga())
    assert len(out) == 1 and out[0].altitude == pytest.approx(545.4)
    assert parser.counters['implausible'] == 1
    assert parser.counters[f'implausible_{reason}'] == 1
    assert parser.bad_frames == 1


def test_gps_absent_optional_fields_are_unknown_not_rejected():
    out = GpsCompassParser().feed(_gga(alt='', hdop=''))
    assert len(out) == 1 and math.isnan(out[0].altitude) and math.isnan(out[0].hdop)


@given(st.lists(st.sampled_from(['nan', 'inf', '-inf', '1e308', '1e200', '-0', '12.5', '',
                                 '99.99', '100', '-1000', '50001']), min_size=2, max_size=2))
@settings(max_examples=200, deadline=None)
def test_gps_fuzz_outputs_always_finite_and_bounded(values):
    alt, hdop = values
    for fix in GpsCompassParser().feed(_gga(alt=alt, hdop=hdop)):
        assert math.isnan(fix.altitude) or -1000.0 <= fix.altitude <= 50000.0
        assert math.isnan(fix.hdop) or 0.0 <= fix.hdop <= 99.99
        assert math.isfinite(fix.latitude) and math.isfinite(fix.longitude)


def test_salinity_non_finite_temperature_or_conductivity_rejected():
    parser = DeviceParser('salinity', 'binary')
    stream = (record_frame(SalinitySample(0, 1, 34.5, math.nan, 4.2), 1) +
              record_frame(SalinitySample(0, 2, 34.5, 15.0, math.inf), 2) +
              record_frame(SalinitySample(0, 3, 34.5, 15.0, 4.2), 3))
    out = parser.feed(stream)
    assert [r.sample for r in out] == [3]
    assert parser.counters['implausible_salinity_temperature'] == 1
    assert parser.counters['implausible_salinity_conductivity'] == 1
    lines = DeviceParser('salinity', 'nmea')
    assert lines.feed(encode_sentence('SAL', ['1', '34.5', 'nan', '4.2'])) == []
    assert lines.counters['implausible'] == 1


# ---- modem block stream --------------------------------------------------------------------

def _blocks(n, rng):
    out = []
    for k in range(n):
        if k % 2:
            out.append(encode_reply(int(rng.integers(4)), float(rng.uniform(-3, 3))))
        else:
            out.append(encode_request(int(rng.integers(4)), float(rng.uniform(0, 100)),
                                      float(rng.uniform(0, 25))))
    return out


def test_modem_stream_resynchronises_after_one_stray_byte_back_to_back():
    blocks = _blocks(1000, np.random.default_rng(4))
    parser = MicronStreamParser(block_valid=block_crc_ok)
    items = parser.feed(b'\x5a' + b''.join(blocks))
    decoded = [v for kind, v in items if kind == 'block' and block_crc_ok(v)]
    assert len(decoded) >= 990          # the blocks of the resync run are lost, no more
    assert decoded[-1] == blocks[-1]
    assert parser.counters['resyncs'] == 1 and parser.counters['stray_bytes'] == 1


def test_modem_stream_drops_a_stale_fragment_when_blocks_arrive_apart():
    blocks = _blocks(1000, np.random.default_rng(5))
    parser = MicronStreamParser()       # no CRC check: the idle gap alone
    got = parser.feed(b'\x5a', t=0.0)
    for k, block in enumerate(blocks):
        got += parser.feed(block, t=0.8 * (k + 1))   # 0.8 s of air time per block
    assert [v for _, v in got] == blocks
    assert parser.counters['stray_bytes'] == 1


def test_modem_stray_bytes_before_a_range_line():
    core = MicronModemCore(role='master')
    core.request_range(encode_request(1), 'leader_a', 0.0)
    events, _ = core.on_bytes(b'\x01\x02Range=12.5m\r\n', 1.0)
    events += core.poll(3.0)
    assert [e.kind for e in events] == ['range'] and events[0].range == 12.5
    assert core.parser.counters['stray_bytes'] == 2


def test_modem_crc_resync_leaves_unchecked_data_alone():
    # plain data blocks (no CRC) at the right boundary: never realigned by the check
    parser = MicronStreamParser(block_valid=block_crc_ok)
    data = b'\x01\x02\x03\x04' * 500
    items = parser.feed(data)
    assert len(items) == 500 and all(v == b'\x01\x02\x03\x04' for _, v in items)
    assert parser.counters['resyncs'] == 0


# ---- receive queue and transports ----------------------------------------------------------

def test_receive_queue_bounded_drops_oldest_and_slices():
    q = ReceiveQueue(max_bytes=1000)
    for k in range(30):
        q.put(float(k), bytes([k]) * 100)
    assert len(q) == 1000
    assert q.dropped_bytes == 2000 and q.dropped_chunks == 20
    first = q.take(250)
    assert [t for t, _ in first] == [20.0, 21.0, 22.0]        # oldest kept first
    assert [len(d) for _, d in first] == [100, 100, 50]       # a chunk split at the budget
    rest = q.take(10 ** 6)
    assert rest[0] == (22.0, bytes([22]) * 50) and len(q) == 0
    q.put(0.0, b'x' * 5000)                                     # larger than the bound
    assert len(q) == 1000


def test_socket_transport_reads_everything_available():
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(('127.0.0.1', 0))
    server.listen(1)
    port = server.getsockname()[1]
    payload = bytes(np.random.default_rng(1).integers(0, 256, 4 << 20).astype(np.uint8))

    def serve():
        connection, _ = server.accept()
        with connection:
            connection.settimeout(30.0)
            connection.recv(1)           # pyserial flushes input while it opens: wait for it
            connection.sendall(payload)
            connection.recv(1)           # keep open until the reader is done

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    transport = SerialTransport(f'socket://127.0.0.1:{port}', timeout=0.5)
    try:
        transport.open()
        transport.write(b'?')
        got, reads = bytearray(), 0
        while len(got) < len(payload) and reads < 20000:
            got += transport.read(1 << 20)
            reads += 1
        assert bytes(got) == payload
        # bulk reads: far fewer calls than the old one byte per call
        assert reads < len(payload) // 64
        assert transport.read(1 << 20) == b''          # nothing left: waits, then empty
        transport.write(b'!')
    finally:
        transport.close()
        thread.join(timeout=5.0)
        server.close()


# ---- simulated drivers' sample instants ----------------------------------------------------

@pytest.mark.parametrize('jump_steps', [1, 2, 3, 7])
def test_sample_schedule_keeps_the_rate_when_the_clock_jumps(jump_steps):
    schedule = SampleSchedule(20.0)
    instants, t = [], 0.0
    while t < 60.0:
        t = round(t + 0.032 * jump_steps, 9)    # world steps of 32 ms, clock updates skipped
        instants += schedule.due(t)
    # every instant from the first clock update on, 50 ms apart
    assert len(instants) == int((t - instants[0]) / 0.05 + 1e-6) + 1
    assert np.allclose(np.diff(instants), 0.05)
    assert t - instants[-1] < 0.05
    assert schedule.skipped == 0


def test_sample_schedule_skips_beyond_catch_up_and_restarts_on_clock_reset():
    schedule = SampleSchedule(10.0, max_catch_up=1.0)
    assert schedule.due(0.0) == [0.0]
    late = schedule.due(100.0)
    assert late[-1] == pytest.approx(100.0) and late[0] >= 99.0 - 1e-9
    assert schedule.skipped + len(late) == 1000    # every instant published or counted
    assert schedule.due(5.0) == [5.0]         # clock went back: start again


def test_truth_history_and_pose_checks():
    history = TruthHistory()
    for k in range(10):
        history.add(0.1 * k, k)
    assert history.at(0.45) == 4 and history.at(0.4) == 4 and history.at(-1.0) == 0
    assert history.latest() == 9
    assert pose_problem(math.nan, 0, 0, (0, 0, 0, 1)) == 'pose_not_finite'
    assert pose_problem(1e9, 0, 0, (0, 0, 0, 1)) == 'pose_out_of_range'
    assert pose_problem(0, 0, 0, (0, 0, 0, 0)) == 'pose_quaternion'
    assert pose_problem(1, 2, 0, (0, 0, 0, 1)) is None


def test_sample_horizon_waits_for_live_truths_only():
    live, silent, unstamped = TruthHistory(), TruthHistory(), TruthHistory()
    live.add(9.9, 'a')
    silent.add(5.0, 'b')          # silent for 5 s: its last value is held
    unstamped.add(0.0, 'c')
    assert sample_horizon(10.0, [live, silent]) == 9.9
    assert sample_horizon(10.0, [silent, TruthHistory()]) == 10.0
    assert sample_horizon(10.0, [live, unstamped]) == 10.0   # cannot be placed in time
    live.add(10.5, 'd')           # ahead of the clock (within tolerance): no hold
    assert sample_horizon(10.0, [live]) == 10.0

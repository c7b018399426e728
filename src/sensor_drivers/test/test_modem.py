"""Micron modem cores: stream parsing, ranging exchange, buffer budget, simulated ranges."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from plume_common.payload import encode_reply

from sensor_drivers.core.modem import (KIND_RANGE_REPLY, KIND_RANGE_REQUEST, MicronModemCore,
                                       MicronStreamParser, SimModemCore, air_time,
                                       decode_reply_fields, pad_blocks)


def test_blocks_and_air_time():
    assert pad_blocks(b'ab') == b'ab\x00\x00'
    assert pad_blocks(b'') == b'\x00' * 4
    assert len(pad_blocks(b'12345')) == 8
    assert air_time(4) == pytest.approx(0.8)     # 32 bits at 40 bit/s
    assert air_time(256) == pytest.approx(51.2)  # a full buffer drains in 51 s


def test_buffer_budget_256_bytes():
    core = MicronModemCore(role='slave')
    for k in range(64):
        assert core.send_data(b'abcd', 0.0) is not None
    assert core.send_data(b'abcd', 0.0) is None
    assert core.counters['buffer_overflows'] == 1
    assert core.send_data(b'abcd', 0.79) is None    # 3.95 bytes drained: not yet room
    assert core.send_data(b'abcd', 0.81) is not None


def test_master_ranging_exchange():
    core = MicronModemCore(role='master')
    wire = core.request_range(b'\x21\x3c\x00\x05', 'leader_a', 10.0)
    assert wire == b'\x21\x3c\x00\x05rng\n'
    assert core.request_range(b'abcd', 'leader_b', 10.1) is None  # one exchange at a time
    events, _ = core.on_bytes(b'Range=12.3', 11.0)
    assert events == []
    events, _ = core.on_bytes(b'4m\r\n', 11.5)
    assert events == []  # waits for the piggybacked reply block
    events, _ = core.on_bytes(b'\x61\x80\x40\x00', 11.7)
    assert len(events) == 1 and events[0].kind == 'range'
    assert events[0].range == pytest.approx(12.34)
    assert events[0].round_trip_time == pytest.approx(1.5)
    assert events[0].payload == b'\x61\x80\x40\x00' and events[0].text == 'leader_a'
    # a reply that never comes: range reported alone after reply_wait
    core.request_range(b'abcd', 'leader_b', 20.0)
    core.on_bytes(b'Range=7.5m\n', 21.0)
    events = core.poll(22.0)
    assert events[0].range == 7.5 and events[0].payload == b''
    # modem timeout and host timeout
    core.request_range(b'abcd', 'leader_a', 30.0)
    events, _ = core.on_bytes(b'RangeTMO\r\n', 31.0)
    assert events[0].kind == 'timeout'
    core.request_range(b'abcd', 'leader_a', 40.0)
    assert core.poll(45.9) == [] and core.poll(46.0)[0].kind == 'timeout'
    assert core.counters['range_timeouts'] == 2 and core.counters['ranges'] == 2


def test_slave_auto_reply():
    core = MicronModemCore(role='slave')
    core.arm_reply(b'\x61\x80\x40\x00')
    events, to_write = core.on_bytes(b'\x21\x3c\x00\x05', 3.0)
    assert [e.kind for e in events] == ['rx'] and events[0].payload == b'\x21\x3c\x00\x05'
    assert to_write == b'\x61\x80\x40\x00'
    with pytest.raises(ValueError, match='master'):
        core.request_range(b'abcd', 'x', 0.0)
    with pytest.raises(ValueError, match='role'):
        MicronModemCore(role='boss')


def test_mode_reply_only_when_expected():
    core = MicronModemCore(role='slave', auto_reply=False)
    assert core.mode_command() == b'%SL\n'
    events, _ = core.on_bytes(b'%VR09TR\r\n', 0.0)
    assert events[0].kind == 'reply' and events[0].text == '%VR09TR'
    events, _ = core.on_bytes(b'%abc', 1.0)  # not expected now: a data block
    assert events[0].kind == 'rx' and events[0].payload == b'%abc'


def test_parser_counts_every_bad_reply():
    rng = np.random.default_rng(3)
    parser = MicronStreamParser()
    good = bad = 0
    for _ in range(10000):
        if rng.random() < 0.5:
            value = rng.uniform(0, 500)
            parser.feed(f'Range={value:.2f}m\r\n'.encode())
            good += 1
        else:
            junk = bytes(rng.integers(0x21, 0x7F, int(rng.integers(1, 10))).astype(np.uint8))
            junk = junk.replace(b'\n', b'x')
            parser.feed(b'Range=' + junk.replace(b'm', b'q') + b'\n')
            bad += 1
    assert parser.counters['ranges'] == good
    assert parser.counters['bad_replies'] == bad


@given(st.lists(st.binary(max_size=64), max_size=20))
@settings(max_examples=300, deadline=None)
def test_modem_core_never_raises(chunks):
    core = MicronModemCore(role='master')
    core.request_range(b'abcd', 'a', 0.0)
    for k, chunk in enumerate(chunks):
        core.on_bytes(chunk, 0.1 * k)
    slave = MicronModemCore(role='slave')
    for chunk in chunks:
        slave.on_bytes(chunk, 0.0)


def test_sim_modem_range_from_timestamps():
    c, r, latency, frame = 1500.0, 30.0, 0.5, 0.05
    core = SimModemCore('auv', sound_speed=c, reply_latency=latency, frame_duration=frame)
    out = core.transmit('leader_a', KIND_RANGE_REQUEST, b'abcd', 100.0)
    assert out['source_id'] == 'auv' and out['send_stamp'] == 100.0
    t_rx = 100.0 + 2 * r / c + 2 * frame + latency
    reply = {'source_id': 'leader_a', 'destination_id': 'auv', 'kind': KIND_RANGE_REPLY,
             'payload': b'\x61\x80\x40\x00', 'send_stamp': t_rx - r / c - frame,
             'receive_stamp': t_rx, 'receiver_id': 'auv'}
    events = core.receive(reply)
    assert [e.kind for e in events] == ['rx', 'range']
    assert events[1].range == pytest.approx(r)
    assert events[1].round_trip_time == pytest.approx(t_rx - 100.0)
    assert core.receive({**reply, 'receiver_id': 'leader_b'}) == []
    core.transmit('leader_b', KIND_RANGE_REQUEST, b'abcd', 200.0)
    assert core.poll(205.9) == [] and core.poll(206.0)[0].text == 'leader_b'


def test_decode_reply_fields_with_follower_codec():
    fields = decode_reply_fields(encode_reply(1, 1.0, crosswind_scale=1.5))
    assert fields['heading'] == pytest.approx(1.0, abs=2 * math.pi / 256)
    assert fields['crosswind_scale'] == pytest.approx(1.5, abs=4.0 / 255)
    corrupt = bytearray(encode_reply(1, 1.0))
    corrupt[1] ^= 0x01  # one bit flipped: CRC-4 rejects it
    assert decode_reply_fields(bytes(corrupt))['heading'] is None


def test_sim_modem_round_trip_fallback_and_lagging_clock():
    c, r = 1500.0, 45.0
    core = SimModemCore('auv', sound_speed=c, reply_latency=0.5, frame_duration=0.05)
    # without a reply send stamp: two-way formula from this node's own request time
    core.transmit('leader_a', KIND_RANGE_REQUEST, b'abcd', 10.0)
    t_rx = 10.0 + 2 * r / c + 0.1 + 0.5
    reply = {'source_id': 'leader_a', 'destination_id': 'auv', 'kind': KIND_RANGE_REPLY,
             'payload': b'wxyz', 'receive_stamp': t_rx}
    assert core.receive(reply)[1].range == pytest.approx(r)
    # the world saw the request 0.064 s (two steps) after this node: the reply-leg range is
    # unaffected, the round trip would have been 48 m too long
    core.transmit('leader_a', KIND_RANGE_REQUEST, b'abcd', 20.0)
    t_reply = 20.064 + r / c + 0.05 + 0.5
    events = core.receive({**reply, 'send_stamp': t_reply,
                           'receive_stamp': t_reply + r / c + 0.05})
    assert events[1].range == pytest.approx(r)

"""Acoustic medium (time of flight, latency, half duplex, collisions, noise, outliers, loss),
IR line of sight and radio links."""

import math

import numpy as np
import pytest

from plume_sim.core.channels import (AcousticMedium, AcousticParams, KIND_DATA,
                                     KIND_RANGE_REPLY, KIND_RANGE_REQUEST, RadioLinks,
                                     segment_blocked)

POSITIONS = {'auv': np.array([0.0, 0.0, -0.5]), 'a': np.array([30.0, 40.0, 0.0]),
             'b': np.array([-30.0, 40.0, 0.0]), 'far': np.array([900.0, 0.0, 0.0])}


def medium(rng, **kw):
    """A medium with the four modems of POSITIONS and the given parameters."""
    params = dict(range_noise_std=0.0, outlier_probability=0.0, loss_probability=0.0)
    params.update(kw)
    m = AcousticMedium(AcousticParams.from_dict(params), rng, POSITIONS.__getitem__)
    for name in POSITIONS:
        m.add_modem(name)
    return m


def run(m, t0, t1, dt=0.001):
    """Deliver everything between t0 and t1 in small steps."""
    out = []
    t = t0
    while t < t1:
        t += dt
        out += m.deliver(t)
    return out


def test_round_trip_takes_two_ranges_over_c_plus_latency(rng):
    """Request at t0 -> reply received at t0 + 2 r / c + latency + 2 durations, exactly."""
    m = medium(rng, frame_duration=0.05, reply_latency=0.5)
    m.send({'source_id': 'a', 'kind': KIND_RANGE_REPLY, 'payload': b'\x01\x02'}, 0.0)  # arm
    m.send({'source_id': 'auv', 'destination_id': 'a', 'kind': KIND_RANGE_REQUEST,
            'payload': b'\x07'}, 1.0)
    frames = run(m, 1.0, 2.0, dt=0.0005)
    r = math.dist(POSITIONS['auv'], POSITIONS['a'])
    reply = [f for f in frames if f['receiver_id'] == 'auv' and f['kind'] == KIND_RANGE_REPLY]
    assert len(reply) == 1
    rtt = reply[0]['receive_stamp'] - 1.0
    assert rtt == pytest.approx(2 * r / 1500.0 + 0.5 + 2 * 0.05, abs=1e-12)
    assert reply[0]['payload'] == b'\x01\x02' and reply[0]['source_id'] == 'a'
    estimated = 1500.0 * (rtt - 0.5 - 2 * 0.05) / 2
    assert estimated == pytest.approx(r, abs=1e-9)
    # the request was heard (not answered) by b too; nothing reached the far modem
    assert {f['receiver_id'] for f in frames if f['kind'] == KIND_RANGE_REQUEST} == {'a', 'b'}
    assert m.stats['out_of_range'] >= 1


def test_range_noise_and_outliers_statistics():
    """Two-way ranges have sd = range_noise_std; multipath outliers only overestimate."""
    rng = np.random.default_rng(1)
    m = medium(rng, range_noise_std=0.2, outlier_probability=0.1, frame_duration=0.05)
    r = math.dist(POSITIONS['auv'], POSITIONS['a'])
    errors = []
    t = 0.0
    for _ in range(1500):
        m.send({'source_id': 'auv', 'destination_id': 'a', 'kind': KIND_RANGE_REQUEST}, t)
        frames = run(m, t, t + 1.0, dt=0.01)
        for f in frames:
            if f['receiver_id'] == 'auv':
                rtt = f['receive_stamp'] - t
                errors.append(1500.0 * (rtt - 0.5 - 0.1) / 2 - r)
        t += 1.0
    errors = np.array(errors)
    assert len(errors) == 1500
    outliers = errors > 1.0                       # outliers add 2-20 m on one or both legs
    # P(at least one leg takes a multipath path) = 1 - 0.9^2 = 0.19
    assert outliers.mean() == pytest.approx(0.19, abs=0.035)
    assert errors.min() > -1.0
    assert np.std(errors[~outliers]) == pytest.approx(0.2, rel=0.08)
    assert abs(np.mean(errors[~outliers])) < 0.03


def test_loss_happens_at_the_configured_rate():
    """Independent loss: about 20 % of receptions vanish."""
    rng = np.random.default_rng(2)
    m = medium(rng, loss_probability=0.2)
    delivered = 0
    for k in range(2000):
        m.send({'source_id': 'a', 'destination_id': 'auv', 'kind': KIND_DATA}, k * 1.0)
        delivered += sum(f['receiver_id'] == 'auv' for f in run(m, k, k + 1.0, dt=0.05))
    # binomial(2000, 0.8): mean 1600, sd 17.9
    assert abs(delivered - 1600) < 4 * 17.9


def test_collisions_lose_both_frames_and_half_duplex_blocks_reception(rng):
    """Two frames overlapping at a receiver are both lost; a transmitter hears nothing."""
    m = medium(rng, frame_duration=0.2, auto_reply=False)
    # a and b are equidistant from auv: simultaneous frames collide there
    m.send({'source_id': 'a', 'destination_id': 'auv', 'kind': KIND_DATA}, 0.0)
    m.send({'source_id': 'b', 'destination_id': 'auv', 'kind': KIND_DATA}, 0.05)
    frames = run(m, 0.0, 1.0, dt=0.01)
    assert not [f for f in frames if f['receiver_id'] == 'auv']
    assert m.stats['collisions'] == 2
    # separated by more than the frame duration: both arrive
    m.send({'source_id': 'a', 'destination_id': 'auv', 'kind': KIND_DATA}, 2.0)
    m.send({'source_id': 'b', 'destination_id': 'auv', 'kind': KIND_DATA}, 2.3)
    frames = run(m, 2.0, 3.0, dt=0.01)
    assert sorted(f['source_id'] for f in frames if f['receiver_id'] == 'auv') == ['a', 'b']
    # half duplex: auv transmits while a's frame arrives -> auv does not hear it
    m.send({'source_id': 'a', 'destination_id': 'auv', 'kind': KIND_DATA}, 5.0)
    m.send({'source_id': 'auv', 'destination_id': 'b', 'kind': KIND_DATA}, 5.02)
    frames = run(m, 5.0, 6.0, dt=0.01)
    assert not [f for f in frames if f['receiver_id'] == 'auv']
    assert m.stats['half_duplex'] >= 1


def test_auto_reply_off_transmits_replies_as_given(rng):
    """Without transponder replies a RANGE_REPLY frame is sent like any other frame."""
    m = medium(rng, auto_reply=False)
    m.send({'source_id': 'auv', 'destination_id': 'a', 'kind': KIND_RANGE_REQUEST}, 0.0)
    m.send({'source_id': 'a', 'destination_id': 'auv', 'kind': KIND_RANGE_REPLY,
            'payload': b'\x05'}, 1.0)
    frames = run(m, 0.0, 2.0, dt=0.01)
    replies = [f for f in frames if f['kind'] == KIND_RANGE_REPLY and f['receiver_id'] == 'auv']
    assert len(replies) == 1 and m.stats['replies'] == 0


def test_acoustic_parameter_errors_name_the_field(rng):
    """Malformed acoustic parameters and unknown sources are named."""
    with pytest.raises(ValueError, match='loss_probability'):
        AcousticParams.from_dict({'loss_probability': 1.5})
    with pytest.raises(ValueError, match='sound_speed'):
        AcousticParams.from_dict({'sound_speed': 'fast'})
    with pytest.raises(ValueError, match='sound_sped'):
        AcousticParams.from_dict({'sound_sped': 1500})
    m = medium(rng)
    with pytest.raises(ValueError, match='ghost'):
        m.send({'source_id': 'ghost', 'kind': KIND_DATA}, 0.0)


def test_segment_blocked_by_a_cylinder():
    """A body on the segment blocks it; beside it, above it or behind an end it does not."""
    a, b = np.array([0.0, 0.0, 0.1]), np.array([1.0, 0.0, 0.1])
    assert segment_blocked(a, b, np.array([0.5, 0.03, 0.0]), 0.07, 0.12)
    assert not segment_blocked(a, b, np.array([0.5, 0.2, 0.0]), 0.07, 0.12)
    assert not segment_blocked(a, b, np.array([0.5, 0.0, 0.2]), 0.07, 0.12)
    assert not segment_blocked(a, b, np.array([1.2, 0.0, 0.0]), 0.07, 0.12)


def test_radio_loss_rate_and_range():
    """Radio loss matches its probability; beyond max_range nothing arrives."""
    rng = np.random.default_rng(4)
    radio = RadioLinks(rng, POSITIONS.__getitem__, loss_probability=0.3, max_range=200.0)
    ok = sum(radio.transmit('a', 'b', k) for k in range(3000))
    assert abs(ok - 2100) < 4 * math.sqrt(3000 * 0.3 * 0.7)
    assert not any(radio.transmit('a', 'far', k) for k in range(10))
    lossless = RadioLinks(rng, POSITIONS.__getitem__, max_range=200.0)
    assert lossless.broadcast('a', list(POSITIONS), 0.0) == ['auv', 'b']
    with pytest.raises(ValueError, match='loss_probability'):
        RadioLinks(rng, POSITIONS.__getitem__, loss_probability=-0.1)


def test_backdated_send_keeps_timing_relative_to_the_send_stamp(rng):
    """A frame handed over late but stamped earlier is timed from its stamp."""
    m = medium(rng, frame_duration=0.05)
    run(m, 0.0, 3.0, dt=0.5)                      # the medium has already reached t = 3 s
    m.send({'source_id': 'auv', 'destination_id': 'a', 'kind': KIND_DATA}, 2.98)
    frames = m.deliver(3.1)
    r = math.dist(POSITIONS['auv'], POSITIONS['a'])
    heard = [f for f in frames if f['receiver_id'] == 'a']
    assert heard[0]['send_stamp'] == 2.98
    assert heard[0]['receive_stamp'] == pytest.approx(2.98 + r / 1500.0 + 0.05, abs=1e-12)

"""Bursty (Gilbert-Elliott) acoustic loss: statistics, validation, determinism, events."""

import math

import numpy as np
import pytest

from plume_sim.core.channels import (AcousticMedium, AcousticParams, BurstLoss, KIND_DATA)
from plume_sim.core.events import EventError, WORLD_ACTIONS, parse_event

POSITIONS = {'auv': np.array([0.0, 0.0, -0.5]), 'a': np.array([30.0, 40.0, 0.0]),
             'b': np.array([-30.0, 40.0, 0.0])}


def medium(seed, **kw):
    """A medium with the three modems of POSITIONS."""
    params = dict(range_noise_std=0.2, outlier_probability=0.05, loss_probability=0.0)
    params.update(kw)
    m = AcousticMedium(AcousticParams.from_dict(params), np.random.default_rng(seed),
                       POSITIONS.__getitem__)
    for name in POSITIONS:
        m.add_modem(name)
    return m


def broadcast_every(m, period, duration, src='auv'):
    """Send a data frame from ``src`` every ``period`` s; return the delivered frames."""
    out = []
    t = 0.0
    while t < duration:
        m.send({'source_id': src, 'kind': KIND_DATA, 'payload': b''}, t)
        t += period
        out += m.deliver(t - 1e-3)
    return out + m.deliver(t + 1.0)


def bad_runs(states, dt):
    """Return the lengths (s) of the runs of True in a sampled state sequence."""
    runs, n = [], 0
    for bad in states:
        if bad:
            n += 1
        elif n:
            runs.append(n * dt)
            n = 0
    return runs


@pytest.mark.parametrize('b, mean', [(0.2, 10.0), (0.3, 4.0)])
def test_long_run_bad_fraction_and_burst_length_match_the_parameters(b, mean):
    """Sampled finely over a long time, a path is bad b of the time in bursts of mean length."""
    chains = BurstLoss(b, mean, [3])
    dt = 0.1
    states = [chains.bad('auv', 'a', k * dt) for k in range(400_000)]    # 40 000 s
    assert np.mean(states) == pytest.approx(b, abs=0.03)
    runs = bad_runs(states, dt)
    assert np.mean(runs) == pytest.approx(mean, rel=0.12)
    assert chains.mean_good == pytest.approx(mean * (1 - b) / b)


def test_paths_are_symmetric_and_independent():
    """Both directions of a path share one chain; two paths are uncorrelated."""
    chains = BurstLoss(0.3, 5.0, [4])
    ts = np.arange(0.0, 20_000.0, 0.5)
    ab, ba, other = (np.array(x) for x in zip(*[
        (chains.bad('a', 'auv', t), chains.bad('auv', 'a', t), chains.bad('auv', 'b', t))
        for t in ts]))
    assert 0.2 < ab.mean() < 0.4
    assert np.array_equal(ab, ba)
    assert abs(np.corrcoef(ab, other)[0, 1]) < 0.05


def test_a_paths_bursts_do_not_depend_on_the_other_paths_or_the_query_order():
    """Each path has its own seeded chain: querying other paths, or in another order, leaves
    a path's good and bad periods unchanged (the graph and headless order frames apart)."""
    ts = np.arange(0.0, 2_000.0, 0.5)
    alone = BurstLoss(0.3, 5.0, [7])
    busy = BurstLoss(0.3, 5.0, [7])
    first = [alone.bad('auv', 'a', t) for t in ts]
    second = []
    for t in ts:
        busy.bad('b', 'auv', t)                      # another path queried first, every time
        second.append(busy.bad('a', 'auv', t))
    assert first == second
    assert [BurstLoss(0.3, 5.0, [8]).bad('auv', 'a', t) for t in ts] != first   # seeded


def test_medium_mean_reception_loss_combines_bursts_and_independent_loss():
    """Mean reception loss is b + (1 - b) p; losses come in runs as long as the bursts."""
    m = medium(5, loss_probability=0.1, burst_loss_probability=0.2, burst_mean_duration=8.0)
    period, duration = 1.0, 20_000.0
    frames = broadcast_every(m, period, duration)
    sent = 2 * duration / period                       # two receivers per frame
    lost = 1.0 - len(frames) / sent
    assert lost == pytest.approx(0.2 + 0.8 * 0.1, abs=0.02)
    assert m.stats['burst_lost'] / sent == pytest.approx(0.8 * 0.2 * (1 - 0.1) / 0.8, abs=0.02)
    heard = {round(f['send_stamp']) for f in frames if f['receiver_id'] == 'a'}
    gaps = bad_runs([k not in heard for k in range(int(duration))], period)
    long_gaps = [g for g in gaps if g > 2]
    assert np.mean(long_gaps) > 6.0                    # bursts, not isolated losses


def test_bursts_off_draws_nothing_and_bursts_leave_the_other_streams_alone():
    """b = 0 never draws; with bursts on, the frames that get through are sample-identical."""
    off = medium(11)
    state = off.rng.bit_generator.state
    frames_off = broadcast_every(off, 1.0, 500.0)
    assert not off.bursts._paths                      # no chain was ever started
    assert off.stats['burst_lost'] == 0
    assert off.rng.bit_generator.state != state       # (the medium's own stream did draw)
    on = medium(11, burst_loss_probability=0.3, burst_mean_duration=5.0)
    frames_on = broadcast_every(on, 1.0, 500.0)
    key = {(f['receiver_id'], f['send_stamp']): f['receive_stamp'] for f in frames_off}
    assert 0 < len(frames_on) < len(frames_off)
    assert all(key[(f['receiver_id'], f['send_stamp'])] == f['receive_stamp']
               for f in frames_on)
    again = medium(11, burst_loss_probability=0.3, burst_mean_duration=5.0)
    assert broadcast_every(again, 1.0, 500.0) == frames_on       # seeded: repeatable


def test_set_burst_loss_from_now_on():
    """An event switches bursts on mid-run; b = 0 switches them off again."""
    m = medium(2)
    assert broadcast_every(m, 1.0, 100.0) and m.stats['burst_lost'] == 0
    m.set_burst_loss(0.5, 20.0)
    assert m.params.burst_loss_probability == 0.5 and m.bursts.mean_bad == 20.0
    m.set_burst_loss(0.0)
    assert not m.bursts.bad('auv', 'a', 1e6)
    with pytest.raises(ValueError, match='burst_loss_probability'):
        m.set_burst_loss(1.0)
    with pytest.raises(ValueError, match='burst_mean_duration'):
        m.set_burst_loss(0.2, 0.0)


@pytest.mark.parametrize('cfg, words', [
    ({'burst_loss_probability': 1.0}, 'in [0, 1)'),
    ({'burst_loss_probability': -0.1}, 'in [0, 1)'),
    ({'burst_loss_probability': 'many'}, 'number'),
    ({'burst_mean_duration': 0.0}, '> 0'),
    ({'burst_mean_duration': math.inf}, 'finite'),
])
def test_params_are_validated(cfg, words):
    """Malformed bursty-loss parameters name the field."""
    with pytest.raises(ValueError, match='acoustic.burst') as error:
        AcousticParams.from_dict(cfg)
    assert words in str(error.value)


def test_mission_event_parses_and_validates():
    """``acoustic_burst_loss_probability`` with an optional ``burst_mean_duration``."""
    event = parse_event({'t': 5, 'acoustic_burst_loss_probability': 0.2,
                         'burst_mean_duration': 12}, 0, WORLD_ACTIONS)
    assert event.action == 'acoustic_burst_loss_probability'
    assert event.params == {'acoustic_burst_loss_probability': 0.2, 'burst_mean_duration': 12.0}
    for bad, field in (({'acoustic_burst_loss_probability': 1.0}, 'probability'),
                       ({'acoustic_burst_loss_probability': 0.1, 'burst_mean_duration': -1},
                        'burst_mean_duration')):
        with pytest.raises(EventError, match=f'mission.events\\[0\\].*{field}'):
            parse_event({'t': 1.0, **bad}, 0, WORLD_ACTIONS)

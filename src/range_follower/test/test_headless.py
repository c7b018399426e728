"""Headless missions on the world simulation: the thesis's claims for Figs 12.1, 12.2, 13.1.

A 620 s mission takes ~5-10 s on this machine (more under load); the default suite runs one
of each kind, the loss/outlier/sideways ones shortened to 420 s (two legs and a turn).
Loss/outlier sweeps over many seeds are in ``python -m range_follower.experiments``.
"""

import math

import pytest

pytest.importorskip('plume_sim.core.world')

from range_follower.headless import run_mission  # noqa: E402


def test_simplified_simulation_holds_13_m_after_100_s():
    """12.1: unicycle, continuous noiseless ranges, heading from range rates."""
    result = run_mission({'scenario': 'simplified', 'record': True,
                          'follower_start': {'back': 4.0, 'left': 1.0}}, seed=1)
    late = [s for s in result['samples'] if s['t'] >= 100.0]
    assert max(abs(s['z_a'] - 13.0) for s in late) < 0.5
    assert max(abs(s['z_b'] - 13.0) for s in late) < 0.5
    straight = result['delta_straight_p95_m']
    assert straight < 0.05                          # "only minute deviations"
    assert result['following_throughout']


def test_full_simulation_matches_fig_12_2():
    """12.2: MEDUSA, 2 s alternating acoustic ranges, sigma 0.2 m, piggybacked headings."""
    result = run_mission({'scenario': 'full'}, seed=3)
    assert result['delta_straight_p95_m'] <= 1.0
    assert result['delta_turn_max_m'] <= 4.5
    assert abs(result['eps_mean_m']) < 0.2
    assert result['eps_sd_m'] < 0.5
    assert result['in_formation_fraction'] > 0.99
    assert result['replies_missing'] == 0
    # every slot used: 620 s / 2 s
    assert result['requests'] == pytest.approx(310, abs=1)


def test_twenty_percent_loss_stays_in_formation_with_compensation():
    result = run_mission({'scenario': 'full', 'loss_rate': 0.2, 'duration': 420.0,
                          'follower': {'own_motion_compensation': True}}, seed=3)
    assert 0.25 < result['exchange_loss_fraction'] < 0.5   # 1 - 0.8^2 = 0.36 expected
    assert result['in_formation_fraction'] > 0.95
    assert result['following_throughout']


def test_gate_recovers_after_an_outlier_burst():
    result = run_mission({'scenario': 'full', 'outlier_burst': {'start': 300.0, 'end': 320.0},
                          'outlier_min': 10.0, 'outlier_max': 40.0, 'record': True,
                          'duration': 420.0,
                          'follower': {'own_motion_compensation': True}}, seed=3)
    assert result['outliers_rejected'] >= 5
    events = [e for e in result['events'] if e['event'] == 'range' and e['t'] > 330.0]
    assert all(e['decision'] == 'accepted' for e in events[2:])
    after = [s for s in result['samples'] if s['t'] > 380.0]
    assert max(abs(s['eps']) for s in after) < 2.0
    assert result['following_throughout']


def test_sideways_formation_keeps_station():
    """13.1: in-line leaders, follower 10 m to their right."""
    result = run_mission({'scenario': 'sideways', 'duration': 420.0}, seed=3)
    assert result['in_formation_fraction'] > 0.95
    assert abs(result['eps_mean_m']) < 0.5
    assert result['following_throughout']              # stays on the right-hand side


def test_bad_mission_key_names_it():
    with pytest.raises(ValueError, match='durration'):
        run_mission({'durration': 10.0})
    with pytest.raises(ValueError, match='scenario'):
        run_mission({'scenario': 'ocean'})
    with pytest.raises(ValueError, match='loss_rate'):
        run_mission({'loss_rate': 1.5})
    assert math.isfinite(run_mission({'duration': 5.0}, seed=0)['eps_mean_m']) is False

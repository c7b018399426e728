"""Follower behaviour through the headless runner on the committed mission files: the thesis's
claims for Figs 12.2, 12.4, 13.1 and 25.3, judged on the sweep's per-run row (true errors from
the ground-truth tracks, :func:`plume_bringup.sweep.run_row`).

Missions are shortened (``duration``, an earlier outlier burst); the full-length rows are the
sweeps of ``python -m plume_bringup.experiments follower part_v``.
"""

import math

import numpy as np
import pytest

from plume_bringup import sweep


def _row(mission, seed, overrides=None, tracks=None):
    row = sweep.execute({'run_id': f'test/s{seed}', 'cell': 'test', 'mission': mission,
                         'overrides': overrides or {}, 'tracks': str(tracks or '')})
    assert row['error'] == '', row['error']
    return row


def test_full_simulation_holds_the_formation_as_fig_12_2():
    """12.2: MEDUSA, 2 s alternating acoustic ranges (sigma 0.2 m), piggybacked headings:
    first leg, the turn and the start of the second leg (the statistics after 150 s)."""
    row = _row('lawnmower_full', 3, {'duration': 330.0})
    assert row['follower_delta_straight_p95_m'] <= 1.0
    assert row['follower_delta_turn_max_m'] <= 4.5
    assert abs(row['follower_eps_mean_m']) < 0.2
    assert row['follower_eps_sd_m'] < 0.5
    assert row['follower_in_formation_fraction'] > 0.99
    assert row['follower_following_throughout']
    assert row['follower_replies_missing'] == 0
    assert row['follower_requests'] == pytest.approx(330 / 2, abs=1)   # every 2 s slot used


def test_twenty_percent_loss_stays_in_formation_with_compensation():
    row = _row('lawnmower_full', 3, {
        'duration': 200.0, 'world.overrides.acoustic_loss_probability': 0.2,
        'robots.auv.params.follower.own_motion_compensation': True})
    assert 0.25 < row['follower_exchange_loss_fraction'] < 0.5   # 1 - 0.8^2 = 0.36 expected
    assert row['follower_in_formation_fraction'] > 0.95
    assert row['follower_following_throughout']


def test_gate_recovers_after_an_outlier_burst(tmp_path):
    """11.42-11.43: every reception between 60 s and 80 s takes a path 10-40 m longer; the
    gate rejects those ranges and the follower is back at the desired range soon after."""
    tracks = tmp_path / 'burst.npz'
    row = _row('lawnmower_full', 3, {
        'duration': 160.0, 'robots.auv.params.follower.own_motion_compensation': True,
        'events': [{'t': 60.0, 'acoustic_outlier_probability': 1.0},
                   {'t': 80.0, 'acoustic_outlier_probability': 0.0}],
        'world.overrides.acoustic.outlier_min': 10.0,
        'world.overrides.acoustic.outlier_max': 40.0}, tracks)
    assert row['follower_outliers_rejected'] >= 5
    assert row['follower_following_throughout']
    run = sweep.load_tracks(tracks)
    received = run['ranges']['auv']
    assert received[:, 0].max() > 150.0
    from plume_bringup.evaluation import metrics as em
    times = run['tracks']['auv'][:, 0]
    pos = [em.resample(times, run['tracks'][n]) for n in ('leader_a', 'leader_b')]
    errors = em.follower_errors(times, pos[0], pos[1], run['tracks']['auv'][:, 1:4], 13.0)
    assert np.max(np.abs(errors['eps'][times > 130.0])) < 2.0


def test_sideways_formation_keeps_station_on_the_right():
    """13.1: in-line leaders, the follower 10 m to their right (along/cross-track laws)."""
    row = _row('sideways', 3, {'duration': 220.0})
    assert row['follower_in_formation_fraction'] > 0.95
    assert abs(row['follower_eps_mean_m']) < 1.0
    assert row['follower_following_throughout']             # stays on the right-hand side


def test_follower_stays_behind_tracer_leaders_up_the_plume(tmp_path):
    """25.3 with the scale adjustment (26.1): the ASV leaders trace the freshwater plume to the
    hose, the AUV follows behind them and relays its freshness up the plume (24.1)."""
    tracks = tmp_path / 'part_v.npz'
    row = _row('marine_triangle_a', 1, {'robots.auv.params.follower.scale_adjustment': True},
               tracks)
    assert row['reason'] == 'centroid reached the source' and row['reached']
    assert row['time_to_source_s'] < 400.0
    assert row['follower_following_fraction'] == 1.0
    assert abs(row['follower_eps_mean_m']) < 1.0              # relative to d_f (26.1)
    odour = sweep.load_tracks(tracks)['follower']['auv'][:, 8]
    assert np.nanmax(odour) > 0.5                            # freshness relayed
    assert math.isfinite(row['follower_est_eps_mean_m'])

"""Tracks as the trials' overhead tracker measured them, low-pass filtered (18.2.2)."""

import numpy as np
import pytest

from plume_bringup.analyze import tracer_metrics
from plume_bringup.evaluation.metrics import measured_tracks, tracking_settings
from plume_sim.core.scenarios import build

TRACKING = {'rate': 10.0, 'jitter_std': 0.01, 'lowpass_cutoff': 0.5, 'lowpass_order': 2}


def _straight(t0=0.0, t1=120.0, rate=10.0, y=1.9):
    t = np.arange(t0, t1 + 1e-9, 1.0 / rate)
    return np.column_stack([t, 0.7 + 0.1 * t, np.full_like(t, y), np.zeros_like(t),
                            np.zeros_like(t)])


def test_no_tracking_section_leaves_the_tracks_alone():
    tracks = {'k1': _straight()}
    assert np.array_equal(measured_tracks(tracks, None)['k1'], tracks['k1'])
    assert tracking_settings({}) is None


def test_jitter_is_seeded_per_frame_and_filtered_out():
    truth = _straight()
    raw = measured_tracks({'k1': truth}, dict(TRACKING, lowpass_cutoff=0.0), seed=4)['k1']
    filtered = measured_tracks({'k1': truth}, TRACKING, seed=4)['k1']
    again = measured_tracks({'k1': truth}, TRACKING, seed=4)['k1']
    other = measured_tracks({'k1': truth}, TRACKING, seed=5)['k1']
    assert np.array_equal(filtered, again) and not np.array_equal(filtered, other)
    assert np.std(raw[:, 2] - truth[:, 2]) == pytest.approx(0.01, rel=0.15)
    assert np.std(filtered[:, 2] - truth[:, 2]) < 0.5 * np.std(raw[:, 2] - truth[:, 2])
    # a track recorded from a later frame gets the same jitter on the frames it shares
    late = measured_tracks({'k1': truth[100:]}, dict(TRACKING, lowpass_cutoff=0.0), seed=4)
    assert np.allclose(late['k1'][:, 1:3], raw[100:, 1:3])


def test_metrics_of_the_measured_tracks_keep_the_truth_beside_them():
    tracks = {'k1': _straight(), 'k2': _straight(y=1.8)}
    end = {'stop_distance': 0.1, 'success_radius': 0.25}
    source = np.array([13.7, 1.85, 0.0])
    plain = tracer_metrics(tracks, ['k1', 'k2'], source, end, 400.0)
    measured = tracer_metrics(tracks, ['k1', 'k2'], source, end, 400.0, TRACKING, 1)
    assert 'alpha_truth_pct' not in plain
    assert measured['alpha_truth_pct'] == pytest.approx(plain['alpha_pct'])
    assert measured['eps_truth_m'] == pytest.approx(plain['eps_m'])
    assert measured['alpha_pct'] > plain['alpha_pct']          # residual jitter adds path
    assert measured['alpha_pct'] < plain['alpha_pct'] + 0.1    # ... but little (%)


def test_bad_tracking_settings_are_named():
    with pytest.raises(ValueError, match='tracking'):
        tracking_settings({'rate': 10.0, 'jitter': 0.01})
    with pytest.raises(ValueError, match='lowpass_cutoff'):
        tracking_settings({'rate': 10.0, 'lowpass_cutoff': 6.0})


def test_only_the_trial_scenario_measures_its_tracks():
    trial, replica = build('wind_tunnel_trial'), build('wind_tunnel')
    assert tracking_settings(trial['tracking'])['jitter_std'] > 0
    assert 'tracking' not in replica
    assert replica['flow'] == {'model': 'uniform', 'velocity': [-1.0, 0.0, 0.0]}
    assert trial['source'] == replica['source'] and trial['arena'] == replica['arena']


def test_a_recorded_run_finds_its_tracking_in_its_world_setup(tmp_path):
    """plume-analyze reads the run's world.yaml (the launcher's), as the headless runner reads
    its world's config: the same tracking section either way."""
    import yaml

    from plume_bringup.analyze import _world_tracking
    assert _world_tracking(tmp_path) is None                    # no world.yaml
    (tmp_path / 'world.yaml').write_text(yaml.safe_dump(
        {'world': {'scenario': 'wind_tunnel_trial', 'time_step': 0.032}}))
    assert _world_tracking(tmp_path) == build('wind_tunnel_trial')['tracking']
    (tmp_path / 'world.yaml').write_text(yaml.safe_dump(
        {'world': {'scenario': 'wind_tunnel', 'overrides': {'wind_speed': 0.5}}}))
    assert _world_tracking(tmp_path) is None

"""A leader falls silent mid-mission (mission event), headless: the follower stays bounded.

Runs ``lawnmower_full`` through the sweep's headless executor (the graph's own parts) for a
shortened mission; the full-length link rows are ``python -m plume_bringup.experiments
follower``.
"""

import numpy as np

from plume_bringup import sweep
from plume_bringup.evaluation import metrics as em


def _run(tmp_path, overrides):
    tracks = tmp_path / 'run.npz'
    row = sweep.execute({'run_id': 'test/s3', 'cell': 'test', 'mission': 'lawnmower_full',
                         'overrides': overrides, 'tracks': str(tracks)})
    assert row['error'] == '', row['error']
    run = sweep.load_tracks(tracks)
    times = run['tracks']['auv'][:, 0]
    auv = run['tracks']['auv'][:, 1:3]
    leaders = {n: em.resample(times, run['tracks'][n])[:, :2] for n in ('leader_a', 'leader_b')}
    return times, auv, leaders


def test_follower_dead_reckons_with_the_formation_through_a_turn(tmp_path):
    """leader_b silenced at 100 s, through the first turn: the range to leader_a stays bounded."""
    times, auv, leaders = _run(tmp_path, {'duration': 340.0,
                                          'events': [{'t': 100.0, 'silence': 'leader_b'}]})
    to_a = np.linalg.norm(auv - leaders['leader_a'], axis=1)
    assert times[-1] > 330.0
    assert np.all(np.isfinite(auv))
    assert np.max(to_a[times > 100.0]) < 30.0        # a speed law on z_a alone: 13 -> 65 m


def test_follower_stops_while_both_leaders_are_silent_and_rejoins(tmp_path):
    """An acoustic outage 100-180 s: the follower stops, then re-acquires both ranges."""
    times, auv, leaders = _run(tmp_path, {'duration': 280.0, 'events': [
        {'t': 100.0, 'outage': 'acoustic', 'until': 180.0}]})
    quiet = (times > 145.0) & (times < 180.0)
    assert np.ptp(auv[quiet, 0]) < 2.0 and np.ptp(auv[quiet, 1]) < 2.0   # stopped
    centre = 0.5 * (leaders['leader_a'] + leaders['leader_b'])
    gap = np.linalg.norm(auv - centre, axis=1)
    assert np.max(gap[times > 100.0]) < 45.0                              # bounded
    end = times > 260.0
    ranges = [np.linalg.norm(auv[end] - leaders[n][end], axis=1) for n in leaders]
    assert np.all(np.abs(ranges[0] - 13.0) < 3.0) and np.all(np.abs(ranges[1] - 13.0) < 3.0)

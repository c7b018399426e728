"""Headless: five flyers with vertical centring trace a source raised to 1 m (beyond the thesis).

With the source at 1 m the thesis's line plus one flyer (table20_1_3d) gets no lateral
adjustment (20.2); the all-flyer formation of ``tracer3d_full_square5`` climbs to the plume's
height, driven only by the vertical centring urge (the formation urge (20.3) is relative and
its robots have no ground layer), and centres on the source crosswind.
"""

import numpy as np

from plume_bringup.runner import run_mission


def test_square5_flyers_reach_a_source_at_one_metre_with_vertical_centring():
    result = run_mission('tracer3d_full_square5', seed=1,
                         overrides={'world.overrides.source_height': 1.0}, keep=True)
    run = result.pop('_run')
    assert result['reason'] == 'centroid reached the source', result
    assert result['success'] and result['eps_m'] < 0.1, result
    tracks = run.tracks()
    flyers = [s.name for s in run.stacks if s.spec.platform == 'flyer']
    assert len(flyers) == 5
    start_z = np.mean([tracks[f][0, 3] for f in flyers])
    end_z = np.mean([tracks[f][-1, 3] for f in flyers])
    assert start_z < 0.35 and abs(end_z - 1.0) < 0.15, (start_z, end_z)
    # the same mission without the vertical centring term does not climb to the plume
    off = run_mission('tracer3d_full_square5', seed=1, keep=True, overrides={
        'world.overrides.source_height': 1.0,
        'robots.*.params.tracer.vertical_centring_gain': 0.0})
    off_run = off.pop('_run')
    off_tracks = off_run.tracks()
    off_z = np.mean([off_tracks[f][-1, 3] for f in flyers])
    assert off_z < start_z + 0.1 < end_z - 0.5, (off_z, start_z, end_z)

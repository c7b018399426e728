"""Tracer and baseline behaviour through the headless runner, on the committed mission files.

Each test runs one shortened mission (a start closer to the source, or a short duration):
the same world, sensor rigs, controllers and end rule as the ROS graph and the sweeps.
"""

import math
import pathlib

import numpy as np
import pytest

from plume_bringup.mission import MissionError
from plume_bringup.runner import run_mission

ROOT = pathlib.Path(__file__).resolve().parents[3]


def test_line_reaches_the_source_centred():
    """18.2: a crosswind line started 0.5 m right of the plume axis (recipe E1) closes on the
    axis and reaches the final coordinate 0.1 m downwind of the source."""
    result = run_mission('table18_1_line3_webots', 3, {'start.x': 3.0}, keep=True)
    assert result['reason'] == 'centroid reached the source'
    assert result['reached'] and result['success']
    assert result['eps_m'] < 0.08
    assert 0.0 <= result['alpha_pct'] < 1.0
    run = result['_run']
    centroid_x = np.mean([track[-1, 1] for track in run.tracks().values()])
    assert centroid_x >= run.world.source_position[0] - 0.1 - 1e-6


def test_formation_converges_to_its_biased_shape():
    """17.3-17.7: with centring and scaling off, the Laplacian feedback brings a scattered
    rectangle of five to its bias shape (upwind = +x, crosswind = +y), whatever the start."""
    from formation_control.config import load_formation
    formation = load_formation('rectangle5_tunnel')
    ids = list(formation.robot_ids)
    bias = np.array([formation.bias(r)[:2] for r in ids])
    for seed in (1, 2):
        result = run_mission('table18_1_rectangle5_webots', seed, {
            'start.recipe': 'scattered', 'start.x': 6.0, 'duration': 60.0,
            'end.reach_source_x': False,
            'robots.*.params.tracer.centring_weight': 0.0,
            'robots.*.params.tracer.crosswind_scaling': 'fixed',
            'robots.*.params.tracer.park_until_odour': False}, keep=True)
        tracks = result['_run'].tracks()
        first = np.array([tracks[r][0, 1:3] for r in ids])
        last = np.array([tracks[r][-1, 1:3] for r in ids])
        shape = last - last.mean(axis=0)
        expected = bias - bias.mean(axis=0)
        assert np.linalg.norm(first - first.mean(axis=0) - expected, axis=1).max() > 0.3
        assert np.linalg.norm(shape - expected, axis=1).max() < 0.1, (seed, shape)


def test_silenced_robot_is_dropped_and_the_rest_reach_the_source():
    """17.2.3: a robot that goes silent ages out of its neighbours' graph; the end rule's
    centroid drops it and the four others still reach the source centred."""
    result = run_mission('table18_1_rectangle5_webots', 4, {
        'start': {'recipe': 'centre', 'x': 9.7}, 'duration': 150.0,
        'events': [{'t': 25.0, 'silence': 'k5'}]}, keep=True)
    assert result['reached'] and result['eps_m'] < 0.15
    assert math.isfinite(result['alpha_pct'])
    stacks = {s.name: s for s in result['_run'].stacks}
    assert stacks['k5'].silent
    for name in ('k1', 'k2', 'k3', 'k4'):
        assert 'k5' not in stacks[name].controller.output.status.active_neighbours, name


def test_windless_tracing_in_flooded_still_air_reaches_the_source():
    """Fig 19.1b: no wind, the tunnel flooded with odour first; the windless controller
    (compass heading, PID on the centring error) still brings the line to the source."""
    result = run_mission('windless_line3_still', 1)
    assert result['reached'] and result['success'], result['eps_m']
    assert result['eps_m'] < 0.15          # started 0.5 m to the side of the source


def test_upwind_baseline_on_the_plume_axis_ends_on_the_source():
    """The pure-upwind baseline (one Khepera, tunnel_surge_cast with method upwind), started
    on the plume axis, waits for the plume and then drives up it at about 0.1 m/s."""
    result = run_mission('tunnel_surge_cast', 4, {
        'robots.k1.params.baseline.method': 'upwind',
        'start': {'recipe': 'centre', 'x': 8.0, 'yaw_jitter': 0.3}})
    assert result['reason'] == 'centroid reached the source'
    assert result['eps_m'] < 0.1
    # the plume needs ~5.7 s to reach x = 8 m at 1 m/s; then 5.6 m at about 0.1 m/s
    assert 5.6 / 0.1 + 3.0 < result['time_to_source_s'] < 5.6 / 0.1 + 20.0


def test_shipped_tunnel_parameters_are_the_baseline_defaults():
    """config/params/baseline_tunnel.yaml gives BaselineParams' defaults (the comparison's)."""
    import yaml

    from formation_control.core.baselines import BaselineParams, params_from_mapping
    document = yaml.safe_load((ROOT / 'config' / 'params' / 'baseline_tunnel.yaml').read_text())
    params, extras = params_from_mapping(document['/**/baseline']['ros__parameters'])
    assert params == BaselineParams()
    assert extras['method'] == 'surge_cast' and extras['control_period'] == 0.1
    assert extras['axle_length'] == 0.0841      # the Khepera III of the world


def test_mission_errors_name_the_field():
    with pytest.raises(MissionError, match='start.recipe'):
        run_mission('table18_1_line3', 0, {'start.recipe': 'diagonal'})
    with pytest.raises(ValueError, match='nonsense'):
        run_mission('table18_1_line3', 0, {'world.overrides.nonsense': 1.0, 'duration': 1.0})

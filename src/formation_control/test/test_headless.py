"""Short headless missions on the plume_sim World (same core as the node)."""

import math

import numpy as np
import pytest

pytest.importorskip('plume_sim.core.world')
pytest.importorskip('sensor_drivers.core')

from formation_control.headless import run_mission, start_poses  # noqa: E402


def test_start_recipes_are_on_the_right_side():
    rng = np.random.default_rng(0)
    cfg = {'x': 0.7, 'offset': 0.5, 'spacing': 0.25, 'yaw_jitter': 0.2,
           'position_jitter': 0.0, 'scatter_x': 0.8, 'scatter_y': 1.0, 'min_separation': 0.22,
           'y': None}
    ids, bias = ['k1', 'k2', 'k3'], [0.5, 0.0, -0.5]
    right = start_poses('right', ids, bias, 1.9, cfg, rng)
    assert [round(right[r][1], 3) for r in ids] == [1.65, 1.4, 1.15]  # right = -y of 1.9
    left = start_poses('left', ids, bias, 1.9, cfg, rng)
    assert all(left[r][1] > 1.9 for r in ids)
    scattered = start_poses('scattered', ids, bias, 1.9, cfg, rng)
    pts = np.array([scattered[r][:2] for r in ids])
    assert min(np.linalg.norm(pts[i] - pts[j]) for i in range(3) for j in range(i)) >= 0.22
    with pytest.raises(ValueError, match='recipe'):
        start_poses('diagonal', ids, bias, 1.9, cfg, rng)


def test_short_tunnel_run_reaches_source_centred():
    # start recipe (a) of 18.2.1: crosswind line 0.5 m right of the plume, 13 m downwind
    mission = {'scenario': 'wind_tunnel', 'params': 'tracer_tunnel', 'formation': 'line3',
               'start': {'recipe': 'right'}, 'duration': 300.0}
    result = run_mission(mission, 3)
    assert result['reached'] and result['success']
    assert result['epsilon'] < 0.08
    assert 0.0 <= result['alpha'] < 0.01
    assert result['centroid'][-1, 0] >= result['source'][0] - 0.1 - 1e-6


def test_mission_errors_name_the_field():
    with pytest.raises(ValueError, match='mission.sensors.wind_noise'):
        run_mission({'scenario': 'wind_tunnel', 'sensors': {'wind_noise': 1.0}}, 0)
    with pytest.raises(ValueError, match='colour'):
        run_mission({'scenario': 'wind_tunnel', 'colour': 'red'}, 0)
    with pytest.raises(ValueError, match='centring_gain'):
        run_mission({'scenario': 'wind_tunnel', 'param_overrides': {'centring_gain': 'x'}}, 0)


def test_silenced_robot_dropped_and_rest_reach_source():
    mission = {'scenario': 'wind_tunnel', 'params': 'tracer_tunnel',
               'formation': 'rectangle5_tunnel', 'start': {'recipe': 'centre', 'x': 9.7},
               'duration': 150.0, 'events': [{'t': 25.0, 'silence': 'k5'}]}
    result = run_mission(mission, 4)
    assert result['reached']
    assert result['epsilon'] < 0.15
    assert not math.isnan(result['alpha'])


def test_windless_tracing_in_flooded_still_air_reaches_source():
    """Fig 19.1b: no wind, the tunnel flooded with odour first; the windless controller
    (compass heading, PID on the centring error) still brings the line to the source."""
    from formation_control.plots import SCENARIOS
    mission = dict(SCENARIOS['windless_still'], record_status=False)
    result = run_mission(mission, 1)
    assert result['reached'] and result['success'], result['epsilon']
    assert result['epsilon'] < 0.15          # started 0.5 m to the side of the source

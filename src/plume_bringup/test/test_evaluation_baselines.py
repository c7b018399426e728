"""The headless harness's baseline agent closes the loop on the simulated wind tunnel."""

import numpy as np

from formation_control.core.baselines import make_controller
from plume_bringup.evaluation.baselines import BaselineAgent


def test_upwind_agent_closes_the_loop_on_the_plume_axis():
    """In the tunnel, started on the plume axis, pure upwind ends on the source line."""
    from plume_sim.core.headless import HeadlessRunner
    from plume_sim.core.scenarios import build
    from plume_sim.core.world import World
    from sensor_drivers.core import BaselineSubtractor, OdourSensorModel, WindSensorModel

    cfg = build('wind_tunnel')
    source = np.asarray(cfg['source']['position'])
    world = World.from_config(cfg, [{'name': 'k1', 'platform': 'khepera3',
                                     'start': {'x': 8.0, 'y': source[1], 'yaw': 0.3}}], 4)
    rng = np.random.default_rng(4)
    agent = BaselineAgent('k1', make_controller('upwind', seed=4), WindSensorModel(rng),
                          OdourSensorModel(rng, 0.1), BaselineSubtractor(0.0))
    runner = HeadlessRunner(world)
    runner.add(agent)
    t_end = runner.run(200.0, stop=lambda w: w.pose('k1')[0] >= source[0] - 0.1)
    pose = world.pose('k1')
    assert agent.controller.mode == 'upwind'
    assert pose[0] >= source[0] - 0.1
    assert abs(pose[1] - source[1]) < 0.1
    # it waited for the plume (~5.7 m at 1 m/s) and then drove at about 0.1 m/s
    assert 5.6 / 0.1 + 3.0 < t_end < 5.6 / 0.1 + 20.0


def test_shipped_tunnel_parameters_are_the_harness_baseline():
    """config/params/baseline_tunnel.yaml gives the harness's tunnel baseline (its defaults)."""
    import pathlib

    import yaml

    from formation_control.core.baselines import BaselineParams, params_from_mapping
    root = pathlib.Path(__file__).resolve().parents[3]
    document = yaml.safe_load((root / 'config' / 'params' / 'baseline_tunnel.yaml').read_text())
    params, extras = params_from_mapping(document['/**/baseline']['ros__parameters'])
    assert params == BaselineParams()           # harness.simulate_baseline(params=None)
    assert extras['method'] == 'surge_cast' and extras['control_period'] == 0.1
    assert extras['axle_length'] == 0.0841      # BaselineAgent's wheel base

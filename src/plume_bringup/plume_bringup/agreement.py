"""Run the same tracer mission and seed headless and in the ROS graph, and compare α and ε.

The headless runner (:func:`formation_control.headless.run_mission`) places the robots with a
start recipe of 18.2.1; here the same poses (same recipe, seed and random stream) are written
into a launcher mission, which then runs with the world node, the simulated drivers, one
robot host per robot and the recorder. The plume realisation is the same (same world seed);
sensor-noise draws and message timing are not, so the two agree statistically, within the
stated tolerance, not bit for bit.

``python -m plume_bringup.agreement [--formation line3] [--recipe right] [--seed 3]``
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import tempfile
from typing import Dict

import yaml

#: Stated tolerance of the graph/headless agreement (absolute differences).
ALPHA_TOLERANCE_PCT = 1.0    # percentage points of distance overhead
EPS_TOLERANCE_M = 0.05       # m of final crosswind error


def graph_mission(formation: str, recipe: str, seed: int, params: str, scenario: str,
                  duration: float) -> Dict:
    """Return a launcher mission document whose start poses are the headless recipe's."""
    import numpy as np
    from formation_control.config import load_formation, load_params
    from formation_control.headless import START_DEFAULTS, _rng, start_poses
    from plume_sim.core.scenarios import build
    world_cfg = build(scenario)
    load_params(params)
    shape = load_formation(formation)
    source = np.asarray(world_cfg['source']['position'], dtype=float)
    cfg = dict(START_DEFAULTS, recipe=recipe)
    poses = start_poses(recipe, list(shape.robot_ids), list(shape.crosswind_bias),
                        float(source[1]), cfg, _rng(seed, 'start'))
    robots = [{'name': rid, 'platform': 'khepera3', 'role': 'tracer',
               'start': {'x': float(poses[rid][0]), 'y': float(poses[rid][1]), 'z': 0.0,
                         'yaw': float(poses[rid][2])}} for rid in shape.robot_ids]
    return {'mission': {
        'name': f'agreement_{formation}_{recipe}', 'seed': seed, 'duration': duration,
        'world': {'scenario': scenario, 'time_step': 0.032, 'real_time_factor': 0.0},
        'formation': f'formations/{formation}.yaml', 'params': [f'params/{params}.yaml'],
        'end': {'source_declared': True, 'reach_source_x': True},
        'record': {'enabled': True, 'segment_duration': 20.0, 'storage': 'mcap'},
        'robots': robots}}


def compare(formation: str = 'line3', recipe: str = 'right', seed: int = 3,
            params: str = 'tracer_tunnel', scenario: str = 'wind_tunnel',
            duration: float = 400.0, bag_dir=None) -> Dict:
    """Run both and return their metrics and absolute differences."""
    from formation_control.headless import run_mission

    from plume_bringup import analyze, launcher
    headless = run_mission({'scenario': scenario, 'params': params, 'formation': formation,
                            'start': {'recipe': recipe}, 'duration': duration}, seed)
    work = pathlib.Path(bag_dir or tempfile.mkdtemp(prefix='agreement_'))
    work.mkdir(parents=True, exist_ok=True)
    mission_path = work / f'agreement_{formation}_{recipe}.yaml'
    mission_path.write_text(yaml.safe_dump(graph_mission(formation, recipe, seed, params,
                                                         scenario, duration)))
    summary_path = work / 'summary.json'
    code = launcher.main([str(mission_path), '--bag-dir', str(work / 'bags'), '--json',
                          str(summary_path), '--progress-period', '0'])
    summary = json.loads(summary_path.read_text())
    graph = analyze.analyse(pathlib.Path(summary['bag']), plots=False)
    metrics = headless
    result = {
        'formation': formation, 'recipe': recipe, 'seed': seed, 'launcher_exit': code,
        'headless_alpha_pct': 100.0 * metrics['alpha'], 'graph_alpha_pct': graph['alpha_pct'],
        'headless_eps_m': metrics['epsilon'], 'graph_eps_m': graph['eps_m'],
        'headless_success': metrics['success'], 'graph_success': graph['success'],
        'headless_time_s': metrics['time_to_source'], 'graph_time_s': graph['time_to_source_s'],
        'graph_real_time_factor': summary['real_time_factor'],
    }
    result['alpha_difference_pct'] = abs(result['headless_alpha_pct'] - result['graph_alpha_pct'])
    result['eps_difference_m'] = abs(result['headless_eps_m'] - result['graph_eps_m'])
    result['within_tolerance'] = bool(result['alpha_difference_pct'] <= ALPHA_TOLERANCE_PCT
                                      and result['eps_difference_m'] <= EPS_TOLERANCE_M)
    return result


def main(argv=None) -> int:
    """Print the comparison as JSON; exit 1 when outside the tolerance."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--formation', default='line3')
    parser.add_argument('--recipe', default='right',
                        choices=['right', 'left', 'scattered', 'centre'])
    parser.add_argument('--seed', type=int, default=3)
    parser.add_argument('--params', default='tracer_tunnel')
    parser.add_argument('--scenario', default='wind_tunnel')
    parser.add_argument('--bag-dir')
    args = parser.parse_args(argv)
    result = compare(args.formation, args.recipe, args.seed, args.params, args.scenario,
                     bag_dir=args.bag_dir)
    print(json.dumps(result, indent=2))
    return 0 if result['within_tolerance'] else 1


if __name__ == '__main__':
    sys.exit(main())

"""The same mission file and seed in the ROS graph and headless: how close they come.

Both runs read the same file through the same loader and build the same world, rigs, modems,
start poses, controllers and end rule (:mod:`plume_bringup.runner`). The graph runs them as
nodes behind DDS with the world in lockstep with the controllers; the headless runner calls
them in one process. What can still differ is the order in which a robot host's callbacks run
within one sim-time tick (a controller may act on a sample from the previous tick), so the
runs nearly coincide rather than match bit for bit. The tolerances below are measured
(``python -m plume_bringup.agreement --seeds 0-9``, results in ``results/agreement.csv``).

``python -m plume_bringup.agreement [--family tracer|follower|marine|baseline] [--seeds 0-9]``
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import pathlib
import sys
import tempfile
from typing import Any, Dict, List, Mapping, Optional

import numpy as np

from formation_control.metrics import mean_crosswind_offset
from plume_bringup.analyze import STOP_DISTANCE, centroid_track
from plume_bringup.events import TRACER_ROLES

#: family -> (mission file, overrides applied to both runs)
FAMILIES: Dict[str, tuple] = {
    'tracer': ('tunnel_line3', {}),
    'follower': ('lawnmower_full', {'duration': 300.0}),
    'marine': ('marine_triangle_a', {'duration': 120.0}),
    'baseline': ('tunnel_surge_cast', {}),
}

#: s, the start transient left out of the mean crosswind offset (the formation's first turn
#: towards the plume takes about this long from the tunnel missions' 0.5 m offset)
OFFSET_AFTER_S = 30.0

#: family -> metric -> largest accepted |graph - headless| (units of the metric)
TOLERANCES: Dict[str, Dict[str, float]] = {
    'tracer': {'eps_m': 0.015, 'alpha_pct': 0.1, 'mean_offset_m': 0.01},
    'follower': {'delta_p95_m': 0.3, 'follower_eps_m': 0.1},
    'marine': {'eps_m': 1.0, 'delta_p95_m': 2.5, 'follower_eps_m': 0.35},
    'baseline': {'eps_m': 0.1},
}


def graph_run(mission: str, seed: int, overrides: Mapping[str, Any],
              work: pathlib.Path) -> Dict[str, Any]:
    """Run ``mission`` in the ROS graph (launcher, recorder) and analyse its bag."""
    from plume_bringup import analyze, launcher
    work.mkdir(parents=True, exist_ok=True)
    summary_path = work / f'summary_s{seed}.json'
    argv = [mission, '--seed', str(seed), '--bag-dir', str(work / 'bags'), '--json',
            str(summary_path), '--progress-period', '0']
    for key, value in overrides.items():
        argv += ['--set', f'{key}={json.dumps(value)}']
    code = launcher.main(argv)
    summary = json.loads(summary_path.read_text())
    result = analyze.analyse(pathlib.Path(summary['bag']), plots=False)
    result['launcher_exit'] = code
    result['reason'] = summary['reason']
    result['wall_time'] = summary['wall_time']
    result['sim_time'] = summary['sim_time']
    result['tracks'] = {r: v.tolist() for r, v in
                        analyze.read_run(pathlib.Path(summary['bag']))['odom'].items()}
    return result


def headless_run(mission: str, seed: int, overrides: Mapping[str, Any]) -> Dict[str, Any]:
    """Run ``mission`` headless and return its result with the ground-truth tracks."""
    from plume_bringup.runner import run_mission
    result = run_mission(mission, seed, dict(overrides), keep=True)
    run = result.pop('_run')
    result['tracks'] = {r: v.tolist() for r, v in run.tracks().items()}
    # where the formation is judged (the same world in the graph run)
    result['source'] = [float(v) for v in run.world.source_position]
    result['end_x'] = result['source'][0] - float(run.mission.end.get('stop_distance',
                                                                      STOP_DISTANCE))
    result['tracers'] = [s.name for s in run.stacks if s.spec.role in (*TRACER_ROLES,
                                                                       'baseline')]
    return result


def metrics_of(result: Mapping[str, Any], frame: Mapping[str, Any]) -> Dict[str, float]:
    """Return the compared metrics of one run (NaN where a metric does not apply).

    ``frame`` is the headless run's result: the source, the end line and the tracers, the
    same world's in both runs. ``mean_offset_m`` is the tracers' centroid's signed mean
    crosswind offset after the start transient (:data:`OFFSET_AFTER_S`): the end-line ε is
    one sample of the centring's oscillation, which the two runs' callback orders shift, while
    a biased rig moves the mean (``formation_control.metrics.mean_crosswind_offset``).
    """
    out = {'eps_m': float(result.get('eps_m', math.nan) if result.get('eps_m') is not None
                          else math.nan),
           'alpha_pct': float(result.get('alpha_pct', math.nan)
                              if result.get('alpha_pct') is not None else math.nan)}
    tracers = [r for r in frame.get('tracers') or () if r in result['tracks']]
    out['mean_offset_m'] = math.nan
    if tracers:
        tracks = {r: np.asarray(result['tracks'][r], dtype=float) for r in tracers}
        centroid = centroid_track({'odom': tracks}, tracers)
        out['mean_offset_m'] = mean_crosswind_offset(centroid[:, 0], centroid[:, 1:4],
                                                     frame['source'], frame['end_x'],
                                                     after=OFFSET_AFTER_S)
    followers = result.get('followers') or {}
    out['delta_p95_m'] = float(np.mean([f['delta_abs_p95_m'] for f in followers.values()])) \
        if followers else math.nan
    out['follower_eps_m'] = float(np.mean([f['eps_mean_m'] for f in followers.values()])) \
        if followers else math.nan
    return out


def track_difference(a: Mapping[str, list], b: Mapping[str, list]) -> float:
    """Return the largest distance (m) between the two runs' robots at common times."""
    worst = 0.0
    for robot in sorted(set(a) & set(b)):
        ta, tb = np.asarray(a[robot], float), np.asarray(b[robot], float)
        if len(ta) < 2 or len(tb) < 2:
            continue
        end = min(ta[-1, 0], tb[-1, 0])
        times = ta[ta[:, 0] <= end, 0]
        xb = np.interp(times, tb[:, 0], tb[:, 1])
        yb = np.interp(times, tb[:, 0], tb[:, 2])
        xa = np.interp(times, ta[:, 0], ta[:, 1])
        ya = np.interp(times, ta[:, 0], ta[:, 2])
        if times.size:
            worst = max(worst, float(np.max(np.hypot(xa - xb, ya - yb))))
    return worst


def compare_results(family: str, seed: int, graph: Mapping[str, Any],
                    headless: Mapping[str, Any]) -> Dict[str, Any]:
    """Return the comparison row of one graph run and one headless run of a family."""
    mission, _ = FAMILIES[family]
    mg, mh = metrics_of(graph, headless), metrics_of(headless, headless)
    row: Dict[str, Any] = {'family': family, 'mission': mission, 'seed': seed,
                           'launcher_exit': graph['launcher_exit'],
                           'graph_reason': graph['reason'], 'headless_reason': headless['reason'],
                           'graph_wall_s': graph['wall_time'], 'graph_sim_s': graph['sim_time'],
                           'headless_sim_s': headless['sim_time'],
                           'track_max_difference_m': track_difference(graph['tracks'],
                                                                      headless['tracks'])}
    within = True
    for key, tolerance in TOLERANCES[family].items():
        row[f'graph_{key}'], row[f'headless_{key}'] = mg[key], mh[key]
        difference = abs(mg[key] - mh[key])
        row[f'difference_{key}'] = difference
        within = within and bool(difference <= tolerance)
    row['within_tolerance'] = within
    return row


def compare(family: str, seed: int, work: Optional[pathlib.Path] = None,
            headless_overrides: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """Run a family's mission both ways and return metrics, differences and the verdict.

    ``headless_overrides`` change the headless run only (e.g. a deliberately broken rig).
    """
    mission, overrides = FAMILIES[family]
    work = pathlib.Path(work or tempfile.mkdtemp(prefix='agreement_'))
    graph = graph_run(mission, seed, overrides, work)
    headless = headless_run(mission, seed, {**overrides, **(headless_overrides or {})})
    return compare_results(family, seed, graph, headless)


def main(argv: Optional[List[str]] = None) -> int:
    """Print (and optionally write) the comparison for some families and seeds."""
    from plume_bringup.runner import parse_seeds
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--family', action='append', choices=sorted(FAMILIES))
    parser.add_argument('--seeds', default='1')
    parser.add_argument('--csv', help='write one row per family and seed')
    parser.add_argument('--work', help='folder for the graph runs (default: a temp folder)')
    args = parser.parse_args(argv)
    rows = []
    for family in args.family or sorted(FAMILIES):
        for seed in parse_seeds(args.seeds):
            work = pathlib.Path(args.work) / family if args.work else None
            row = compare(family, seed, work)
            rows.append(row)
            print(json.dumps(row), flush=True)
    if args.csv:
        columns = sorted({k for r in rows for k in r})
        with open(args.csv, 'w', newline='') as handle:
            writer = csv.DictWriter(handle, fieldnames=columns)
            writer.writeheader()
            writer.writerows(rows)
    return 0 if all(r['within_tolerance'] for r in rows) else 1


if __name__ == '__main__':
    sys.exit(main())

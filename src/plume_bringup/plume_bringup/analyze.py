"""``plume-analyze``: numbers and thesis-style plots out of mission bags.

``plume-analyze RUN_OR_BAG [RUN_OR_BAG ...] [--out DIR]`` reads a recording (a run directory
written by ``plume-launch``, its ``bag`` folder of segments, a single rosbag2 bag, or a folder
holding several runs) and writes, per run:

* ``analysis.json`` — distance overhead α (%), final crosswind error ε (m), success, time to
  source (s), path lengths; for followers the δ/ε statistics;
* PNG plots in ``plots/``: trajectories over the plume with the formation drawn every 40 s
  (Figs 18.3, 18.8, 18.10, 25.3), raw and max-filtered odour (18.6, 18.11), wind estimates
  (18.5, 18.12), follower ranges and errors (12.1b, 12.2b, 12.4);

and, for several runs, ``summary.csv`` with one row per run.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import pathlib
import sys
from collections import defaultdict
from types import SimpleNamespace
from typing import Dict, List, Optional

import numpy as np
from formation_control import metrics
from plume_common.angles import yaw_from_quaternion

from plume_bringup.bagfiles import segment_paths
from plume_bringup.mission import load_mission, Mission, MissionError
from plume_bringup.robot_config import make_controller, robot_parameter_sources
from plume_bringup.sweep import follower_truth

STOP_DISTANCE = 0.1       # m, the final coordinate is this far downwind of the source (18.2.2)
SUCCESS_TOLERANCE = 0.25  # m, maximum final crosswind error of a successful run


def find_runs(paths: List[str]) -> List[pathlib.Path]:
    """Return recordings under ``paths``: each a folder whose segments form one bag."""
    runs = []
    for raw in paths:
        path = pathlib.Path(raw)
        if (path / 'bag').is_dir() and segment_paths(path / 'bag'):
            runs.append(path / 'bag')
        elif segment_paths(path):
            runs.append(path)
        else:
            runs.extend(sorted(p.parent for p in path.glob('*/bag') if segment_paths(p)))
    if not runs:
        raise FileNotFoundError(f'no rosbag2 recording found under {", ".join(paths)}')
    return runs


def read_run(bag: pathlib.Path) -> Dict:
    """Read the topics the analysis needs from all segments of one recording."""
    from rosbags.highlevel import AnyReader
    data = {'world_info': None, 'odom': defaultdict(list), 'tracer': defaultdict(list),
            'follower': defaultdict(list), 'odour': defaultdict(list), 'wind': defaultdict(list),
            'filaments': None, 'topics': {}}
    with AnyReader(segment_paths(bag)) as reader:
        data['topics'] = {c.topic: c.msgtype for c in reader.connections}
        wanted = [c for c in reader.connections if _wanted(c.topic)]
        for connection, stamp, raw in reader.messages(connections=wanted):
            topic = connection.topic
            t = stamp * 1e-9
            msg = reader.deserialize(raw, connection.msgtype)
            robot = topic.strip('/').split('/')[0]
            if topic == '/world/info':
                data['world_info'] = msg
            elif topic == '/world/filaments':
                data['filaments'] = (np.asarray(msg.x), np.asarray(msg.y))
            elif topic.endswith('/ground_truth/odom'):
                p = msg.pose.pose.position
                yaw = yaw_from_quaternion(msg.pose.pose.orientation)
                data['odom'][robot].append((t, p.x, p.y, p.z, yaw))
            elif topic.endswith('/tracer/status'):
                data['tracer'][robot].append((
                    t, msg.mode, msg.max_filtered_odour, msg.wind_direction,
                    msg.wind_direction_map, msg.crosswind_scale, float(msg.source_declared)))
            elif topic.endswith('/follower/status'):
                data['follower'][robot].append((
                    t, msg.common_mode_error, msg.differential_mode_error, msg.range_a,
                    msg.range_b, msg.commanded_speed, msg.commanded_heading,
                    msg.desired_range))
            elif topic.endswith('/odour'):
                data['odour'][robot].append((t, msg.raw, msg.value))
            elif topic.endswith('/wind'):
                data['wind'][robot].append((t, msg.direction, msg.speed))
    for key in ('odom', 'tracer', 'follower', 'odour', 'wind'):
        data[key] = {k: np.array(v) for k, v in data[key].items() if v}
    return data


def _wanted(topic: str) -> bool:
    if topic.endswith(('/ground_truth/odour', '/ground_truth/flow')):
        return False                 # world truth, not the sensor readings
    return topic in ('/world/info', '/world/filaments') or topic.endswith(
        ('/ground_truth/odom', '/tracer/status', '/follower/status', '/odour', '/wind'))


def centroid_track(data: Dict, members: List[str]) -> np.ndarray:
    """Return (t, x, y, z) of the members' centroid on the first member's time base."""
    members = [m for m in members if m in data['odom']]
    if not members:
        return np.empty((0, 4))
    base = data['odom'][members[0]][:, 0]
    columns = [np.stack([np.interp(base, data['odom'][m][:, 0], data['odom'][m][:, k])
                         for m in members]).mean(axis=0) for k in (1, 2, 3)]
    return np.column_stack([base, *columns])


def tracer_metrics(tracks: Dict[str, np.ndarray], tracers: List[str], source: np.ndarray,
                   end: Dict, duration: float, tracking: Optional[Dict] = None,
                   seed: int = 0) -> Dict:
    """Return the 18.2.2 metrics of a tracer mission from ground-truth tracks.

    The one computation of α, ε and success, for a recorded bag and for a headless run.
    With the scenario's ``tracking`` section the tracks are first measured as the trials'
    overhead tracker gave them and low-pass filtered (18.2.2,
    :func:`plume_bringup.evaluation.metrics.measured_tracks`); α, ε and success are then
    those of the measured tracks, ``alpha_truth_pct`` and ``eps_truth_m`` those of the truth.

    Parameters
    ----------
    tracks : dict of str to array
        Per robot (N, 5) rows ``(t, x, y, z, yaw)`` (s, m, rad), as ground_truth/odom.
    tracers : list of str
        The robots whose centroid is the formation's position.
    source : array
        m, source position (3,).
    end : dict
        The mission's ``end`` block (``stop_distance``, ``success_radius``).
    duration : float
        s, the mission's timeout.
    tracking : dict, optional
        The world's ``tracking`` section (None: the metrics of the ground truth).
    seed : int
        The run's seed (the tracker jitter's stream).
    """
    if tracking:
        from plume_bringup.evaluation.metrics import measured_tracks
        truth = tracer_metrics(tracks, tracers, source, end, duration)
        result = tracer_metrics(measured_tracks(tracks, tracking, seed), tracers, source, end,
                                duration)
        result['alpha_truth_pct'] = truth['alpha_pct']
        result['eps_truth_m'] = truth['eps_m']
        return result
    track = centroid_track({'odom': tracks}, tracers)
    metrics_run = metrics.evaluate_run(
        track[:, 0], track[:, 1:4], np.asarray(source, dtype=float),
        end_x=float(source[0]) - float(end.get('stop_distance', STOP_DISTANCE)),
        timeout=float(duration),
        success_tolerance=float(end.get('success_radius', SUCCESS_TOLERANCE)))
    return {
        'success': metrics_run['success'], 'reached': metrics_run['reached'],
        'alpha_pct': 100.0 * metrics_run['alpha'], 'eps_m': metrics_run['epsilon'],
        'time_to_source_s': metrics_run['time_to_source'],
        'final_distance_m': metrics_run['final_distance'],
        'centroid_samples': int(len(track)),
        'team_path_length_m': float(sum(
            np.sum(np.linalg.norm(np.diff(tracks[r][:, 1:3], axis=0), axis=1))
            for r in tracers if r in tracks))}


def analyse(bag: pathlib.Path, out: Optional[pathlib.Path] = None, plots: bool = True) -> Dict:
    """Analyse one recording; write analysis.json and plots; return the numbers."""
    data = read_run(bag)
    run_dir = bag.parent if bag.name == 'bag' else bag
    out = pathlib.Path(out) if out else run_dir / 'analysis'
    out.mkdir(parents=True, exist_ok=True)
    info = data['world_info']
    result: Dict = {'bag': str(bag), 'topics': len(data['topics']),
                    'robots': sorted(data['odom'])}
    if info is not None:
        result['scenario'] = info.scenario
        result['seed'] = int(info.seed)
    # robots silenced by a mission event leave the centroid, as they leave the end rule
    tracers = [r for r in sorted(data['tracer']) if r not in silenced_robots(run_dir)]
    data['edges'] = _formation_edges(run_dir)
    if tracers and info is not None:
        source = np.array([info.source_position.x, info.source_position.y,
                           info.source_position.z])
        end = _mission_end(run_dir)
        result.update(tracer_metrics(data['odom'], tracers, source, end,
                                     float(end.get('duration', math.inf)),
                                     _world_tracking(run_dir), int(result.get('seed', 0))))
        result['source_declared'] = bool(any(data['tracer'][r][:, 6].max() > 0
                                             for r in tracers))
    if data['follower']:
        stacks = recorded_stacks(run_dir, int(result.get('seed', 0)))
        quiet = silence_times(run_dir)
        for robot, status in data['follower'].items():
            entry = follower_entry(stacks, robot, data['odom'], status,
                                   quiet.get(robot, math.inf))
            result.setdefault('followers', {})[robot] = entry
    (out / 'analysis.json').write_text(json.dumps(result, indent=2, default=_jsonable))
    if plots:
        from plume_bringup import plots as plotting
        result['plots'] = str(plotting.write_all(data, out / 'plots', tracers))
    return result


def silenced_robots(run_dir: pathlib.Path) -> List[str]:
    """Return the robots a ``silence`` event switched off, and those whose host died.

    The lost ones are the launcher's ``robots_lost`` in the run's ``summary.json``
    (``on_robot_exit: continue``); like the silenced, they leave the team's metrics.
    """
    return list(silence_times(run_dir))


def mission_silence_times(mission: Mission) -> Dict[str, float]:
    """Return robot -> sim time (s) of the mission's first ``silence`` event for it."""
    out: Dict[str, float] = {}
    for event in getattr(mission, 'events', None) or []:
        if event.action == 'silence':
            out.setdefault(event.params['silence'], float(event.t))
    return out


def silence_times(run_dir: pathlib.Path) -> Dict[str, float]:
    """Return robot -> sim time (s) it went silent: silence events first, then lost hosts."""
    import json
    try:
        out = mission_silence_times(load_mission(run_dir / 'mission.yaml', check_ports=False))
    except MissionError:
        out = {}
    try:
        summary = json.loads((run_dir / 'summary.json').read_text())
    except (OSError, ValueError):
        summary = {}
    for lost in summary.get('robots_lost', []):
        out.setdefault(lost['robot'], float(lost.get('sim_time', 0.0)))
    return out


def follower_entry(stacks: Dict, follower: str, tracks: Dict[str, np.ndarray],
                   status: np.ndarray, silent_at: float = math.inf) -> Dict:
    """Return a follower's result (:func:`follower_result`) up to the time it fell silent.

    A follower silenced by an event or lost with its host is measured only while it ran
    (``statistics_until_s`` says until when); one silent before two status rows has none.
    """
    kept = status[status[:, 0] < silent_at]
    cut = {r: track[track[:, 0] < silent_at] for r, track in tracks.items()}
    if len(kept) < 2 or len(cut.get(follower, ())) < 2:
        entry: Dict = {'est_samples': 0}
    else:
        entry = follower_result(stacks, follower, cut, kept)
    if math.isfinite(silent_at):
        entry['statistics_until_s'] = float(silent_at)
    return entry


def _formation_edges(run_dir: pathlib.Path) -> List[tuple]:
    """Return the formation graph's edges (robot name pairs) of the recorded mission."""
    try:
        return load_mission(run_dir / 'mission.yaml', check_ports=False).formation_edges()
    except MissionError:
        return []


def _world_tracking(run_dir: pathlib.Path) -> Optional[Dict]:
    """Return the ``tracking`` section of the recorded run's world (None: none or unknown)."""
    import yaml
    from plume_sim.core.scenarios import build
    path = run_dir / 'world.yaml'
    if not path.exists():
        return None
    world = (yaml.safe_load(path.read_text()) or {}).get('world', {}) or {}
    if 'arena' in world:                 # a full world config, as World.from_config takes
        return world.get('tracking')
    if 'scenario' not in world:
        return None
    return build(world['scenario'], **dict(world.get('overrides') or {})).get('tracking')


def _mission_end(run_dir: pathlib.Path) -> Dict:
    """Return the mission's ``end`` settings plus its duration, from the run's mission copy."""
    import yaml
    path = run_dir / 'mission.yaml'
    if not path.exists():
        return {}
    mission = (yaml.safe_load(path.read_text()) or {}).get('mission', {})
    end = dict(mission.get('end', {}) or {})
    end['duration'] = mission.get('duration', math.inf)
    return end


def follower_result(stacks: Dict, follower: str, tracks: Dict[str, np.ndarray],
                    status: np.ndarray) -> Dict:
    """Return a follower's statistics: its true errors, plus its own estimates as ``est_*``.

    The true errors (:func:`plume_bringup.sweep.follower_truth`, ground truth of the follower
    and its leaders) are the result; the ``est_*`` values are what the follower believed
    (its status: the common and differential mode errors it computed from its ranges).
    ``status`` rows: (t, epsilon, delta, range_a, range_b, speed, heading, desired range).
    """
    out: Dict = {}
    if follower in stacks and all(r in tracks for r in
                                  stacks[follower].controller.core.params.leader_ids[:2]):
        out.update(follower_truth(stacks, follower, tracks, status[:, [0, 7]]))
    out.update({f'est_{k}': v for k, v in follower_statistics(status).items()})
    return out


def recorded_stacks(run_dir: pathlib.Path, seed: int) -> Dict:
    """Return the recorded mission's robots with their controllers, configured as they ran.

    Built from the run's mission copy and its parameter files (no ROS), so the bag analysis
    knows a follower's leaders, formation and desired range as the node did.
    """
    try:
        mission = load_mission(run_dir / 'mission.yaml', check_ports=False)
    except MissionError:
        return {}
    return {r.name: SimpleNamespace(name=r.name, spec=r, controller=make_controller(
        mission, r, robot_parameter_sources(mission, r, seed))) for r in mission.robots}


def follower_statistics(status: np.ndarray, settle: float = 100.0) -> Dict:
    """Return ε and δ statistics of a follower after ``settle`` s (12.x)."""
    t = status[:, 0]
    after = status[t >= t[0] + settle] if t[-1] - t[0] > settle else status
    eps, delta = after[:, 1], after[:, 2]
    return {'eps_mean_m': float(np.mean(eps)), 'eps_sd_m': float(np.std(eps)),
            'delta_abs_p95_m': float(np.percentile(np.abs(delta), 95)),
            'delta_abs_max_m': float(np.max(np.abs(delta))), 'samples': int(len(after))}


def _jsonable(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def main(argv=None) -> int:
    """Entry point of ``plume-analyze``."""
    parser = argparse.ArgumentParser(prog='plume-analyze', description=__doc__.split('\n\n')[0])
    parser.add_argument('paths', nargs='+', help='run directories, bags or folders of runs')
    parser.add_argument('--out', help='output folder (default: <run>/analysis)')
    parser.add_argument('--no-plots', action='store_true')
    args = parser.parse_args(argv)
    try:
        runs = find_runs(args.paths)
    except FileNotFoundError as error:
        print(f'plume-analyze: error: {error}', file=sys.stderr)
        return 2
    rows = []
    for bag in runs:
        out = pathlib.Path(args.out) / bag.parent.name if args.out and len(runs) > 1 else \
            (pathlib.Path(args.out) if args.out else None)
        result = analyse(bag, out, plots=not args.no_plots)
        rows.append(result)
        print(json.dumps({k: v for k, v in result.items() if not isinstance(v, (dict, list))},
                         default=_jsonable))
    if len(rows) > 1:
        target = pathlib.Path(args.out or runs[0].parent.parent) / 'summary.csv'
        keys = sorted({k for r in rows for k, v in r.items() if not isinstance(v, (dict, list))})
        with open(target, 'w', newline='') as handle:
            writer = csv.DictWriter(handle, fieldnames=keys)
            writer.writeheader()
            for row in rows:
                writer.writerow({k: row.get(k, '') for k in keys})
        print(f'summary: {target}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

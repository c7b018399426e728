"""Monte Carlo harness: one headless run per (sweep, method, condition, start, seed), in parallel.

Every run is described by a :class:`RunSpec` and identified by its ``run_id``. Per-run rows are
appended to a CSV as they finish, so a sweep is resumable: rows already in the file are not run
again. Runs go to a ``multiprocessing`` pool whose workers lower their priority with ``nice``;
a progress bar is drawn on stderr.

Protocol (identical for every method, ``shared/facts/tracing-benchmarks.md`` section 3):

- the same world seed, start recipe and sensor noise streams for every method (paired design):
  the single-robot baselines use the start recipes of :func:`formation_control.headless.
  start_poses` with one robot, and the sensor streams of the formation's robot ``k1``;
- a run ends when the centroid (or the single robot) reaches the final coordinate
  ``x_s - STOP_DISTANCE`` (the "final coordinate" of 18.2.2, as in
  :func:`formation_control.headless.run_mission`) or at the timeout, three times the
  straight-line travel time from the nominal start centroid at the tracer's nominal speed
  (``linear_gain``: 0.1 m/s in the tunnel, the baselines' speed; 0.07 m/s in Webots);
- metrics are :func:`formation_control.metrics.evaluate_run` (alpha, epsilon, success, time to
  source) plus the team alpha and SPL of :mod:`plume_bringup.evaluation.metrics`;
- success: the final coordinate is reached within the timeout with |y_c - y_s| <=
  ``SUCCESS_TOLERANCE`` (0.25 m, i.e. within 0.27 m of the source); a tight variant with
  0.10 m (0.14 m from the source, about one Khepera diameter) is recorded too.

Deviation: the issue also ends a run "within the success radius"; here the final coordinate
is 0.1 m downwind of the source, so reaching it with a small epsilon is that criterion, and
keeping one end rule lets the tracer's own ``run_mission`` run unchanged.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import multiprocessing
import os
import pathlib
import sys
import time
from typing import Callable, Dict, Iterable, List, Mapping, Optional, Sequence, TextIO

import numpy as np
from plume_common import seeding

from formation_control.core.baselines import BaselineParams, make_controller, METHODS
from formation_control.experiments import WEBOTS_3D_MISSION
from plume_bringup.evaluation import metrics as em
from plume_bringup.evaluation.baselines import BaselineAgent

TIMEOUT_FACTOR = 3.0         #: timeout = 3 x straight-line travel time (issue 8)
STOP_DISTANCE = 0.1          #: m, final coordinate x_s - 0.1 (formation_control.headless)
SUCCESS_TOLERANCE = 0.25     #: m, max epsilon of a success (formation_control default)
TIGHT_TOLERANCE = 0.10       #: m, tight success (about one Khepera III diameter, 0.13 m)
RECORD_PERIOD = 0.5          #: s, track sampling for every method (run_mission default)
#: m, start-line x; the Webots 3D start is the tracer's Table 20.1 start
#: (formation_control.experiments.WEBOTS_3D_MISSION: ``left`` 0.5 m here is its ``centre`` at
#: y = 2.5 m), so both tables run the same missions per seed; only the timeout differs (here
#: 3 x 10 m / 0.07 m/s = 429 s, there 500 s; the runs arrive after ~150 s)
START_X = {'tunnel': 0.7, 'meander': 0.7, 'webots3d': float(WEBOTS_3D_MISSION['start']['x'])}

#: formation methods -> formation file
FORMATIONS = {'formation_rectangle5': 'rectangle5_tunnel', 'formation_inverted_v5': 'inverted_v5',
              'formation_line3': 'line3', 'formation_inverted_v3': 'inverted_v3',
              'formation_line3_flyer': 'line3_flyer'}
ALL_METHODS = tuple(FORMATIONS) + METHODS

#: meandering wind of the harder condition (plume_sim MeanderingFlow defaults)
MEANDER_FLOW = {'model': 'meandering', 'velocity': [-1.0, 0.0, 0.0], 'direction_std': 0.15,
                'speed_std': 0.05, 'correlation_time': 5.0}

FIELDS = ('run_id', 'sweep', 'method', 'condition', 'recipe', 'offset_m', 'seed', 'robots',
          'reached', 'success', 'success_tight', 'alpha', 'alpha_team', 'epsilon',
          'time_to_source', 'final_distance', 'min_distance', 'path_m', 'team_path_m',
          'shortest_m', 'spl', 'end_time', 'timeout_s', 'wall_s', 'error')


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One run of the evaluation.

    Attributes
    ----------
    sweep : str
        experiment name (``compare``, ``offset``, ``table20``).
    method : str
        one of :data:`ALL_METHODS`.
    condition : str
        ``tunnel``, ``meander`` or ``webots3d_h<height m>``.
    recipe : str
        start recipe of 18.2.1 (``right``, ``left``, ``scattered``, ``centre``).
    offset : float
        m, crosswind offset of the start line (``right`` is -y, ``left`` +y).
    seed : int
        world and sensor seed, the same for every method.
    """

    sweep: str
    method: str
    condition: str
    recipe: str
    offset: float
    seed: int

    @property
    def run_id(self) -> str:
        """Stable key of the run in the per-run CSV.

        The sweep is not part of it: the same run needed by two sweeps runs once.
        """
        return f'{self.method}/{self.condition}/{self.recipe}/{self.offset:.2f}/{self.seed}'


def world_setup(condition: str) -> tuple:
    """Return (scenario name, world overrides, start-line x m) of a condition."""
    if condition == 'tunnel':
        return 'wind_tunnel', {}, START_X['tunnel']
    if condition == 'meander':
        return 'wind_tunnel', {'flow': dict(MEANDER_FLOW)}, START_X['meander']
    if condition.startswith('webots3d_h'):
        height = float(condition[len('webots3d_h'):])
        return 'webots_3d', {'source_height': height}, \
            START_X['webots3d']
    raise ValueError(f'unknown condition {condition!r}')


def start_config(spec: RunSpec, start_x: float) -> dict:
    """Return the ``mission.start`` block of a run (formation_control.headless keys)."""
    return {'recipe': spec.recipe, 'x': start_x, 'offset': float(spec.offset)}


def tracer_params_name(condition: str) -> str:
    """Return the tracer parameter file of a condition (the tracer's own choice per scenario)."""
    if condition.startswith('webots3d_h'):
        return str(WEBOTS_3D_MISSION['params'])
    return 'tracer_tunnel'


def nominal_speed(condition: str) -> float:
    """Return the nominal speed (m/s): the tracer's ``linear_gain`` for the condition."""
    from formation_control.config import load_params
    params, _extras = load_params(tracer_params_name(condition))
    return float(params.linear_gain)


def timeout_for(spec: RunSpec) -> float:
    """Return the timeout (s): 3 x the nominal start-centroid-to-source distance / speed."""
    from plume_sim.core.scenarios import build
    name, overrides, start_x = world_setup(spec.condition)
    source = build(name, **overrides)['source']['position']
    lateral = 0.0 if spec.recipe in ('centre', 'scattered') else float(spec.offset)
    return TIMEOUT_FACTOR * math.hypot(source[0] - start_x, lateral) / \
        nominal_speed(spec.condition)


class _TrackRecorder:
    """HeadlessRunner component sampling the true poses of the robots."""

    def __init__(self, names: Sequence[str], period: float) -> None:
        self.names = list(names)
        self.period = period
        self.times: List[float] = []
        self.poses: List[np.ndarray] = []

    def step(self, t: float, world) -> None:
        self.times.append(t)
        self.poses.append(np.array([world.pose(n) for n in self.names]))


def simulate_baseline(spec: RunSpec, timeout: float,
                      params: Optional[BaselineParams] = None) -> dict:
    """Run one single-robot baseline in the headless runner; return times, poses, source.

    The world, start pose and sensor streams are those the formation's robot ``k1`` would get
    with the same seed.
    """
    from formation_control.headless import START_DEFAULTS, start_poses
    from plume_sim.core.headless import HeadlessRunner
    from plume_sim.core.scenarios import build
    from plume_sim.core.world import World
    from sensor_drivers.core import BaselineSubtractor, OdourSensorModel, WindSensorModel

    name, overrides, start_x = world_setup(spec.condition)
    world_cfg = build(name, **overrides)
    source = np.asarray(world_cfg['source']['position'], float)
    start_cfg = dict(START_DEFAULTS, **start_config(spec, start_x))
    x, y, yaw = start_poses(spec.recipe, ['k1'], [0.0], float(source[1]), start_cfg,
                            seeding.stream(spec.seed, 'start'))['k1']
    robot = 'k1'
    world = World.from_config(world_cfg, [{'name': robot, 'platform': 'khepera3',
                                           'start': {'x': x, 'y': y, 'z': 0.0, 'yaw': yaw}}],
                              spec.seed)
    period = 0.1
    agent = BaselineAgent(robot, make_controller(spec.method, params, spec.seed),
                          WindSensorModel(seeding.stream(spec.seed, f'wind/{robot}'), 0.1, 0.0),
                          OdourSensorModel(seeding.stream(spec.seed, f'odour/{robot}'), period),
                          BaselineSubtractor(0.0), period=period)
    runner = HeadlessRunner(world)
    runner.add(agent)
    recorder = _TrackRecorder([robot], RECORD_PERIOD)
    runner.add(recorder)
    end_x = float(source[0]) - STOP_DISTANCE
    runner.run(timeout, stop=lambda w: w.pose(robot)[0] >= end_x)
    recorder.step(world.t, world)
    poses = np.asarray(recorder.poses)
    return {'times': np.asarray(recorder.times), 'poses': poses,
            'centroid': poses[:, :, :3].mean(axis=1), 'source': source,
            'end_time': float(world.t)}


def simulate_formation(spec: RunSpec, timeout: float) -> dict:
    """Run one formation mission through :func:`formation_control.headless.run_mission`."""
    from formation_control.headless import run_mission
    name, overrides, start_x = world_setup(spec.condition)
    mission = {'scenario': name, 'world_overrides': overrides,
               'params': tracer_params_name(spec.condition),
               'formation': FORMATIONS[spec.method], 'start': start_config(spec, start_x),
               'duration': timeout, 'stop_distance': STOP_DISTANCE,
               'success_tolerance': SUCCESS_TOLERANCE, 'record_period': RECORD_PERIOD,
               'name': spec.run_id}
    if spec.condition.startswith('webots3d_h'):
        # the tracer's Table 20.1 set-up: odour and wind sampled every 32 ms (N = 50 -> 1.6 s)
        mission['sensor_period'] = float(WEBOTS_3D_MISSION['sensor_period'])
        mission['flyer_z_limits'] = list(WEBOTS_3D_MISSION['flyer_z_limits'])
    return run_mission(mission, spec.seed)


def evaluate(spec: RunSpec, sim: Mapping, timeout: float) -> Dict[str, object]:
    """Turn a simulated run into a per-run row (see :data:`FIELDS`)."""
    from formation_control.metrics import crossing_index, evaluate_run
    source = np.asarray(sim['source'], float)
    end_x = float(source[0]) - STOP_DISTANCE
    times = np.asarray(sim['times'], float)
    centroid = np.asarray(sim['centroid'], float)
    poses = np.asarray(sim['poses'], float)
    m = evaluate_run(times, centroid, source, end_x=end_x, timeout=timeout,
                     success_tolerance=SUCCESS_TOLERANCE)
    k = crossing_index(centroid, end_x)
    last = centroid.shape[0] if k is None else k + 1
    track = centroid[:last, :2]
    robot_tracks = [poses[:last, i, :2] for i in range(poses.shape[1])]
    shortest = float(np.linalg.norm(centroid[0, :2] - source[:2]))
    path = em.path_length(track)
    success = bool(m['success'])
    return {
        'run_id': spec.run_id, 'sweep': spec.sweep, 'method': spec.method,
        'condition': spec.condition, 'recipe': spec.recipe, 'offset_m': spec.offset,
        'seed': spec.seed, 'robots': poses.shape[1], 'reached': bool(m['reached']),
        'success': success,
        'success_tight': bool(m['reached'] and m['epsilon'] <= TIGHT_TOLERANCE),
        'alpha': m['alpha'], 'alpha_team': em.team_distance_overhead(track, robot_tracks),
        'epsilon': m['epsilon'], 'time_to_source': m['time_to_source'],
        'final_distance': m['final_distance'],
        'min_distance': float(np.min(np.linalg.norm(centroid[:, :2] - source[:2], axis=1))),
        'path_m': path, 'team_path_m': sum(em.path_length(tr) for tr in robot_tracks),
        'shortest_m': shortest, 'spl': em.spl(success, shortest, path),
        'end_time': float(sim.get('end_time', times[-1])), 'timeout_s': timeout,
    }


def run_one(spec: RunSpec) -> Dict[str, object]:
    """Simulate and evaluate one run; an exception becomes a row with ``error`` set."""
    started = time.perf_counter()   # wall time for the progress bar only, not in any core
    timeout = timeout_for(spec)
    try:
        if spec.method in FORMATIONS:
            sim = simulate_formation(spec, timeout)
        elif spec.method in METHODS:
            sim = simulate_baseline(spec, timeout)
        else:
            raise ValueError(f'unknown method {spec.method!r}')
        row = evaluate(spec, sim, timeout)
        row['error'] = ''
    except Exception as exc:  # noqa: BLE001 -- one broken run must not stop a sweep
        row = {'run_id': spec.run_id, 'sweep': spec.sweep, 'method': spec.method,
               'condition': spec.condition, 'recipe': spec.recipe, 'offset_m': spec.offset,
               'seed': spec.seed, 'timeout_s': timeout,
               'error': f'{type(exc).__name__}: {exc}'.replace('\n', ' ')[:300]}
    row['wall_s'] = time.perf_counter() - started
    return row


# -- CSV ---------------------------------------------------------------------------------
def _fmt(value) -> str:
    if isinstance(value, bool):
        return '1' if value else '0'
    if isinstance(value, float):
        return 'nan' if math.isnan(value) else f'{value:.6g}'
    return '' if value is None else str(value)


def read_rows(path: pathlib.Path) -> List[Dict[str, str]]:
    """Return the complete rows of a per-run CSV (none if it does not exist)."""
    path = pathlib.Path(path)
    if not path.exists() or path.stat().st_size == 0:
        return []
    with path.open(newline='') as f:
        reader = csv.DictReader(f)
        # a row cut short by an interrupted write has missing fields: drop it, it reruns
        return [r for r in reader if r.get('run_id') and None not in r.values()
                and r.get('error') is not None]


def done_ids(path: pathlib.Path) -> set:
    """Return the ids of the runs already in the per-run CSV without an error."""
    return {r['run_id'] for r in read_rows(path) if not r.get('error')}


class ProgressBar:
    """Minimal text progress bar on a stream (stderr by default), no dependency.

    Parameters
    ----------
    total : int
        number of items.
    stream : text stream, optional
        where to draw (default ``sys.stderr``).
    clock : callable, optional
        returns seconds (wall time; injected in tests).
    """

    def __init__(self, total: int, stream: Optional[TextIO] = None,
                 clock: Callable[[], float] = time.monotonic, width: int = 30) -> None:
        self.total = int(total)
        self.stream = stream if stream is not None else sys.stderr
        self.clock = clock
        self.start = clock()
        self.done = 0
        self.failed = 0
        self.width = width

    def update(self, n: int = 1, failed: int = 0) -> str:
        """Advance by ``n`` items and redraw; return the drawn line."""
        self.done += n
        self.failed += failed
        elapsed = self.clock() - self.start
        frac = self.done / self.total if self.total else 1.0
        eta = elapsed / self.done * (self.total - self.done) if self.done else float('nan')
        filled = int(round(self.width * frac))
        line = (f'\r[{"#" * filled}{"." * (self.width - filled)}] {self.done}/{self.total} '
                f'runs  {elapsed:6.0f} s  ETA {eta:6.0f} s'
                + (f'  {self.failed} errors' if self.failed else ''))
        self.stream.write(line)
        self.stream.flush()
        return line

    def close(self) -> None:
        """End the bar's line."""
        self.stream.write('\n')
        self.stream.flush()


def _nice_worker(increment: int) -> None:
    try:
        os.nice(increment)
    except OSError:
        pass


def run_sweep(specs: Iterable[RunSpec], out_csv: pathlib.Path, workers: int = 2,
              nice: int = 10, progress: bool = True,
              runner: Callable[[RunSpec], Dict[str, object]] = run_one) -> Dict[str, int]:
    """Run every spec not yet in ``out_csv`` and append its row; return counts.

    Parameters
    ----------
    specs : iterable of RunSpec
        the sweep; duplicates (same run id) run once.
    out_csv : pathlib.Path
        per-run CSV, created with a header if missing, appended to otherwise.
    workers : int
        worker processes (1 runs in this process).
    nice : int
        niceness increment of the workers.
    progress : bool
        draw a progress bar on stderr.
    runner : callable
        function of a spec returning its row (tests inject a fake).

    Returns
    -------
    dict
        ``{'total': n, 'skipped': already done, 'ran': run now, 'errors': rows with error}``.
    """
    out_csv = pathlib.Path(out_csv)
    out_csv.parent.mkdir(parents=True, exist_ok=True)
    seen, unique = set(), []
    for spec in specs:
        if spec.run_id not in seen:
            seen.add(spec.run_id)
            unique.append(spec)
    finished = done_ids(out_csv)
    pending = [s for s in unique if s.run_id not in finished]
    counts = {'total': len(unique), 'skipped': len(unique) - len(pending), 'ran': 0,
              'errors': 0}
    if not pending:
        return counts
    new_file = not out_csv.exists() or out_csv.stat().st_size == 0
    bar = ProgressBar(len(pending)) if progress else None
    with out_csv.open('a', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS, extrasaction='ignore')
        if new_file:
            writer.writeheader()

        def write(row):
            writer.writerow({k: _fmt(row.get(k)) for k in FIELDS})
            f.flush()
            counts['ran'] += 1
            failed = 1 if row.get('error') else 0
            counts['errors'] += failed
            if bar is not None:
                bar.update(1, failed)

        if workers <= 1:
            for spec in pending:
                write(runner(spec))
        else:
            ctx = multiprocessing.get_context('fork')
            with ctx.Pool(workers, initializer=_nice_worker, initargs=(nice,)) as pool:
                for row in pool.imap_unordered(runner, pending, chunksize=1):
                    write(row)
    if bar is not None:
        bar.close()
    return counts

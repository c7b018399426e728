"""Sweeps over mission files: cells of (mission, overrides, seeds), one CSV row per run.

Every experiment of the project is a list of :class:`Cell` run by :func:`run_sweep`. A cell is
a committed mission file (``config/missions/*.yaml``), dotted-key overrides of it
(:func:`plume_bringup.mission.apply_overrides`) and the seeds to run; each run is
:func:`plume_bringup.runner.run_mission` -- the same code as ``plume-run --headless`` -- and
gives one row, identified by its run id ``<cell>/s<seed>``::

    cells = [Cell('line3/right', 'table18_1_line3', {'start.recipe': 'right'}, range(5))]
    run_sweep(cells, pathlib.Path('results/tracer_table18_1_runs.csv'), workers=2)

Properties:

- resumable: run ids already in the CSV are not run again (``retry_failed`` reruns the
  failed ones); rows are appended as runs finish, so an interrupted sweep loses nothing;
- a run that raises is recorded as a failed row with its error, never dropped;
- the seed of a run comes from its run id only, so the rows do not depend on the number of
  workers or on the order in which runs finish;
- runs go to :func:`plume_bringup.engine.dask_engine`: Dask tasks on a local cluster of
  niced worker processes, or on any Dask cluster given by ``scheduler`` (``tcp://HOST:PORT``,
  or ``PLUME_DASK_SCHEDULER``); ``workers=1`` runs in this process;
- a progress bar with ETA on stderr (tqdm), and at the end the failed runs with their
  tracebacks; a sidecar ``<csv stem>.meta.json`` records the command, the mission files,
  the cells (overrides, seeds), ``git describe`` and the failures of every invocation.

Per-run metrics (:data:`METRIC_COLUMNS`) are computed in one place, :func:`run_row`: the
runner's result fields (alpha, eps, success, time to source, ...), the method comparison's
team metrics and the followers' true errors from the ground-truth tracks
(:mod:`plume_bringup.evaluation.metrics`).
"""

from __future__ import annotations

import csv
import dataclasses
import datetime
import json
import math
import pathlib
import re
import subprocess
import sys
import time
import traceback
from typing import Any, Callable, Dict, Iterable, Iterator, List, Mapping, Optional, Sequence

import numpy as np

from plume_bringup.evaluation import metrics as em

#: m, |y_c - y_s| of a "tight" success (about one Khepera III diameter, 0.13 m)
TIGHT_TOLERANCE = 0.10
#: s, follower statistics start after this behind lawnmower leaders (the follower converges
#: from its start; 12.2's transient) and behind tracer leaders (Part V, no legs)
FOLLOWER_SETTLE = {'lawnmower': 150.0, 'tracer_leaders': 60.0}
#: m, a sample is "in a turn" until the leaders have left it by d_x + this (the follower
#: trails the leaders by d_x and leaves the turn that much later)
TURN_MARGIN = 10.0
#: m, "in formation": |eps| and |delta| within these, on the following side
FORMATION_EPS_TOLERANCE = 3.0
FORMATION_DELTA_TOLERANCE = 4.0
#: s, the period at which a run's controller status is recorded for its tracks file
STATUS_PERIOD = 0.5

ID_COLUMNS = ('run_id', 'cell', 'mission', 'seed')
#: per-run columns from the runner's result and the track metrics, in order
METRIC_COLUMNS = (
    'scenario', 'reason', 'sim_time', 'success', 'reached', 'alpha_pct', 'eps_m',
    'time_to_source_s', 'final_distance_m', 'team_path_length_m', 'source_declared',
    'robots', 'success_tight', 'alpha_team_pct', 'spl', 'min_distance_m', 'path_m',
    'team_path_m', 'shortest_m', 'flyer_z_m', 'err_v_m', 'drop_cycles_max',
    'dropped_all',
    'follower', 'follower_eps_mean_m', 'follower_eps_sd_m', 'follower_delta_abs_p95_m',
    'follower_delta_straight_p95_m', 'follower_delta_turn_max_m',
    'follower_in_formation_fraction', 'follower_following_fraction',
    'follower_following_throughout', 'follower_requests', 'follower_replies_missing',
    'follower_exchange_loss_fraction', 'follower_ranges_received',
    'follower_outliers_rejected', 'follower_est_eps_mean_m', 'follower_est_eps_sd_m',
    'follower_est_delta_abs_p95_m')
TAIL_COLUMNS = ('wall_s', 'cpu_s', 'error')
#: columns of ``plume-run --csv`` (:func:`write_rows`), kept for the runner's CLI
RUN_COLUMNS = ('mission', 'seed', 'scenario', 'reason', 'sim_time', 'success', 'reached',
               'alpha_pct', 'eps_m', 'time_to_source_s', 'final_distance_m',
               'team_path_length_m', 'source_declared')


# ----------------------------------------------------------------------------- cells
@dataclasses.dataclass
class Cell:
    """One configuration of an experiment.

    Attributes
    ----------
    cell : str
        Identifier, unique in the sweep (``/`` allowed, e.g. ``table18_1/line3/right``).
    mission : str
        Mission file: a name in ``config/missions`` (``tunnel_line3``) or a path.
    overrides : mapping
        Dotted-key overrides (``start.recipe``, ``world.overrides.wind_speed``, ...).
    seeds : sequence of int
        The seeds to run.
    labels : mapping
        Extra columns of the cell's rows (``formation``, ``method`` ...), for the tables.
    keep_tracks : sequence of int
        Seeds whose tracks and controller status are saved for plots (see :func:`run_sweep`).
    """

    cell: str
    mission: str
    overrides: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    seeds: Sequence[int] = (0,)
    labels: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    keep_tracks: Sequence[int] = ()

    def run_ids(self) -> List[str]:
        """Return the run ids of the cell, in seed order."""
        return [run_id(self.cell, s) for s in self.seeds]


def run_id(cell: str, seed: int) -> str:
    """Return the run id ``<cell>/s<seed>``."""
    return f'{cell}/s{int(seed)}'


def seed_of(run: str) -> int:
    """Return the seed of a run id (``.../s<seed>``); ValueError if it has none."""
    match = re.search(r'/s(\d+)$', str(run))
    if not match:
        raise ValueError(f'run id {run!r}: expected <cell>/s<seed>')
    return int(match.group(1))


def tracks_path(out_csv: pathlib.Path, run: str) -> pathlib.Path:
    """Return where the tracks of ``run`` of the sweep ``out_csv`` are saved (``.npz``)."""
    out_csv = pathlib.Path(out_csv)
    name = run.replace('/', '__')
    return out_csv.parent / 'tracks' / out_csv.stem / f'{name}.npz'


# ----------------------------------------------------------------------------- recording
class StatusRecorder:
    """A runner component sampling the controllers' status every ``period`` s (for plots).

    Tracers: mode, crosswind and vertical scale, v, omega, wind direction, max-filtered odour.
    Followers: estimated errors and ranges, commanded speed and heading, desired range, and
    every acoustic range they receive (time, leader index, range).
    """

    def __init__(self, period: float = STATUS_PERIOD) -> None:
        self.period = float(period)
        self.run = None
        self.tracer: Dict[str, List[tuple]] = {}
        self.follower: Dict[str, List[tuple]] = {}
        self.ranges: Dict[str, List[tuple]] = {}

    def attach(self, run) -> None:
        """Add this recorder to a :class:`~plume_bringup.runner.HeadlessMission` (``observe``)."""
        self.run = run
        run.runner.add(self)
        for stack in run.stacks:
            controller = stack.controller
            if controller is not None and stack.spec.role == 'follower':
                self._wrap_ranges(stack.name, controller)

    def _wrap_ranges(self, name: str, controller) -> None:
        log = self.ranges.setdefault(name, [])
        leaders = list(controller.core.params.leader_ids)
        original = controller.on_range

        def on_range(responder, range_m, t, *args, **kwargs):
            if responder in leaders:
                log.append((float(t), float(leaders.index(responder)), float(range_m)))
            return original(responder, range_m, t, *args, **kwargs)

        controller.on_range = on_range

    def step(self, t: float, world) -> None:
        """Sample every controller's status at sim time ``t`` (s)."""
        for stack in self.run.stacks:
            controller = stack.controller
            if controller is None or stack.silent:
                continue
            out = getattr(controller, 'output', None)
            if stack.spec.role in ('tracer', 'marine_leader') and out is not None:
                status = out.status
                self.tracer.setdefault(stack.name, []).append((
                    t, float(out.mode), float(status.crosswind_scale),
                    float(status.vertical_scale),
                    float(out.linear_velocity), float(out.angular_velocity),
                    float(status.wind_direction), float(status.max_filtered_odour)))
            elif stack.spec.role == 'follower':
                status = controller.core.status()
                self.follower.setdefault(stack.name, []).append((
                    t, status['common_mode_error'], status['differential_mode_error'],
                    status['range_a'], status['range_b'], status['commanded_speed'],
                    status['commanded_heading'], status['desired_range'],
                    status['max_filtered_odour']))


#: column names of the recorded status arrays in a tracks file
TRACER_STATUS_COLUMNS = ('t', 'mode', 'crosswind_scale', 'vertical_scale', 'v', 'omega',
                         'wind_direction', 'odour')
FOLLOWER_STATUS_COLUMNS = ('t', 'eps_hat', 'delta_hat', 'range_a_hat', 'range_b_hat',
                           'commanded_speed', 'commanded_heading', 'desired_range', 'odour')
RANGE_COLUMNS = ('t', 'leader', 'range')


def save_tracks(path: pathlib.Path, run, recorder: StatusRecorder) -> pathlib.Path:
    """Write a run's ground-truth tracks and recorded status to ``path`` (``.npz``)."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays: Dict[str, np.ndarray] = {}
    for name, track in run.tracks().items():
        arrays[f'track__{name}'] = np.asarray(track, float)
    for kind, logs in (('tracer', recorder.tracer), ('follower', recorder.follower),
                       ('ranges', recorder.ranges)):
        for name, rows in logs.items():
            arrays[f'{kind}__{name}'] = np.asarray(rows, float)
    world = run.world
    arrays['source'] = np.asarray(world.source_position, float)
    arrays['arena'] = np.asarray(world.arena, float)
    meta = {'mission': run.mission.name, 'seed': run.seed,
            'roles': {s.name: s.spec.role for s in run.stacks},
            'platforms': {s.name: s.spec.platform for s in run.stacks},
            'world': run.mission.world, 'formation': str(run.mission.formation or ''),
            'end': run.mission.end}
    arrays['meta'] = np.array(json.dumps(meta, default=str))
    np.savez_compressed(path, **arrays)
    return path


def load_tracks(path: pathlib.Path) -> Dict[str, Any]:
    """Read a tracks file back.

    Returns ``tracks``, ``tracer``, ``follower``, ``ranges`` (per robot arrays; columns
    :data:`TRACER_STATUS_COLUMNS`, :data:`FOLLOWER_STATUS_COLUMNS`, :data:`RANGE_COLUMNS`),
    ``source``, ``arena`` and ``meta`` (mission, seed, roles, world ...).
    """
    out: Dict[str, Any] = {'tracks': {}, 'tracer': {}, 'follower': {}, 'ranges': {}}
    with np.load(pathlib.Path(path), allow_pickle=False) as data:
        for key in data.files:
            if '__' in key:
                kind, name = key.split('__', 1)
                out['tracks' if kind == 'track' else kind][name] = data[key]
            elif key == 'meta':
                out['meta'] = json.loads(str(data[key]))
            else:
                out[key] = data[key]
    return out


# ----------------------------------------------------------------------------- metrics
def run_row(result: Mapping[str, Any], run=None,
            recorder: Optional[StatusRecorder] = None) -> Dict[str, Any]:
    """Return the per-run metrics of one runner result (the one place they are computed).

    Parameters
    ----------
    result : mapping
        :func:`plume_bringup.runner.run_mission`'s result.
    run : HeadlessMission, optional
        The run itself (``keep=True``): its ground-truth tracks give the method comparison's
        team metrics (:func:`plume_bringup.evaluation.metrics.team_metrics`) and the
        followers' true errors (:func:`plume_bringup.evaluation.metrics.follower_metrics`).
    recorder : StatusRecorder, optional
        The run's recorded status: a follower's desired range per sample (d_f of 26.1 with
        the scale adjustment; without a recorder its fixed ``desired_range``).
    """
    row: Dict[str, Any] = {k: result.get(k) for k in METRIC_COLUMNS if k in result}
    if 'robots' in row:
        row.pop('robots')
    if run is None:
        for robot, stats in sorted((result.get('followers') or {}).items()):
            for key, value in stats.items():
                row[f'{robot}_{key}'] = value
        return row
    tracks = run.tracks()
    mission = run.mission
    members = [s.name for s in run.stacks
               if s.spec.role in ('tracer', 'marine_leader', 'baseline') and not s.silent]
    if members:
        end = dict(mission.end)
        team = em.team_metrics(tracks, members, run.world.source_position,
                               float(end.get('stop_distance', 0.1)), TIGHT_TOLERANCE)
        success = bool(result.get('success'))
        row.update({k: v for k, v in team.items() if k != 'eps_tight_ok'})
        row['success_tight'] = bool(result.get('reached')) and team['eps_tight_ok']
        row['spl'] = em.spl(success, team['shortest_m'], team['path_m'])
        flyers = [s.name for s in run.stacks if s.spec.platform == 'flyer' and s.name in members]
        row.update(em.vertical_error(tracks, members, flyers, run.world.source_position,
                                     float(end.get('stop_distance', 0.1))))
    followers = [s for s in run.stacks if s.spec.role == 'follower']
    if followers:
        stack = sorted(followers, key=lambda s: s.name)[0]
        desired = (recorder.follower.get(stack.name) if recorder is not None else None)
        row.update(follower_row(run, stack, tracks, result,
                                np.asarray(desired, float)[:, [0, 7]] if desired else None))
    return row


def follower_truth(stacks: Mapping[str, Any], follower: str, tracks: Mapping[str, np.ndarray],
                   desired: Optional[np.ndarray] = None) -> Dict[str, float]:
    """Return a follower's statistics from its TRUE errors (12.x, 13.1, 25.3).

    The one computation, for a headless run, a sweep row and a recorded bag: ground-truth
    tracks of the follower and its two leaders, its parameters (``leader_ids``, formation,
    desired range) and, behind lawnmower leaders, their path for the turns.

    Parameters
    ----------
    stacks : mapping
        Robot name -> object with ``controller`` and ``spec.role`` (a runner stack, or the
        same built from a recorded mission).
    follower : str
        The follower's name.
    tracks : mapping
        Robot name -> (N, 5) rows ``(t, x, y, z, yaw)``.
    desired : numpy.ndarray, optional
        (K, 2) rows (t s, desired range m) of the follower's status, or None for its fixed
        ``desired_range``.
    """
    params = stacks[follower].controller.core.params
    leader_a, leader_b = params.leader_ids[0], params.leader_ids[1]
    track = np.asarray(tracks[follower], float)
    times = track[:, 0]
    pos = {n: em.resample(times, tracks[n]) for n in (leader_a, leader_b)}
    if desired is None or not np.isfinite(desired[:, 1]).any():
        desired = params.desired_range
    else:
        ok = np.isfinite(desired[:, 1])
        desired = np.interp(times, desired[ok, 0], desired[ok, 1])
    errors = em.follower_errors(times, pos[leader_a], pos[leader_b], track[:, 1:4], desired,
                                params.formation, params.desired_along, params.desired_cross,
                                params.side)
    leader = stacks.get(leader_a)
    path = getattr(getattr(getattr(leader, 'controller', None), 'core', None), 'path', None)
    if leader is not None and leader.spec.role == 'leader' and path is not None:
        in_turn = turn_samples(path, pos[leader_a], params.upflow_offset + TURN_MARGIN)
        settle = FOLLOWER_SETTLE['lawnmower']
    else:
        in_turn, settle = None, FOLLOWER_SETTLE['tracer_leaders']
    return em.follower_metrics(times, errors, in_turn, settle, FORMATION_EPS_TOLERANCE,
                               FORMATION_DELTA_TOLERANCE)


def follower_row(run, stack, tracks: Mapping[str, np.ndarray], result: Mapping[str, Any],
                 desired: Optional[np.ndarray] = None) -> Dict[str, Any]:
    """Return the ``follower_*`` columns of one follower of a run (true errors, counters).

    ``desired``: (K, 2) rows (t s, desired range m) of the follower's status, or None for its
    fixed ``desired_range``.
    """
    core = stack.controller.core
    stats = follower_truth({s.name: s for s in run.stacks}, stack.name, tracks, desired)
    status = core.status()
    requests = int(core.scheduler.sequence)
    row: Dict[str, Any] = {'follower': stack.name}
    row.update({f'follower_{k}': v for k, v in stats.items()})
    row.update({'follower_requests': requests,
                'follower_replies_missing': int(status['replies_missing']),
                'follower_exchange_loss_fraction':
                    status['replies_missing'] / requests if requests else 0.0,
                'follower_ranges_received': int(status['ranges_received']),
                'follower_outliers_rejected': int(status['outliers_rejected'])})
    estimated = (result.get('followers') or {}).get(stack.name) or {}
    for key in ('eps_mean_m', 'eps_sd_m', 'delta_abs_p95_m'):
        if f'est_{key}' in estimated:
            row[f'follower_est_{key}'] = estimated[f'est_{key}']
    return row


def turn_samples(path, leader_positions: np.ndarray, trail: float) -> np.ndarray:
    """Return per sample whether the leaders are in a turn of ``path``.

    A sample counts as in a turn until the leaders have left it by ``trail`` m (arc length of
    leader A's projection on the centre path).
    """
    segments = [(seg.s0, seg.s0 + seg.length) for seg in path.segments if seg.curvature != 0.0]
    s, out = 0.0, np.zeros(len(leader_positions), bool)
    for i, point in enumerate(np.asarray(leader_positions, float)):
        s = path.project(point[:2], s)
        out[i] = any(s0 <= s <= s1 + trail for s0, s1 in segments)
    return out


# ----------------------------------------------------------------------------- one run
def execute(job: Mapping[str, Any]) -> Dict[str, Any]:
    """Run one job (a run of a cell) and return its row; an exception becomes a failed row.

    ``job``: ``run_id``, ``cell``, ``mission``, ``overrides``, ``labels`` and, optionally,
    ``tracks`` (a path to save the tracks to). The seed is the run id's.
    """
    wall0, cpu0 = time.perf_counter(), time.process_time()   # run cost only, not in a core
    row: Dict[str, Any] = {'run_id': job['run_id'], 'cell': job['cell'],
                           'mission': job['mission']}
    try:
        seed = seed_of(job['run_id'])
        row['seed'] = seed
        from plume_bringup.runner import run_mission
        recorder = StatusRecorder()
        result = run_mission(job['mission'], seed, dict(job.get('overrides') or {}),
                             keep=True, observe=recorder.attach)
        run = result.pop('_run')
        row.update(run_row(result, run, recorder))
        if job.get('tracks'):
            save_tracks(pathlib.Path(job['tracks']), run, recorder)
        row['error'] = ''
    except Exception as exc:  # noqa: BLE001 -- one broken run must not stop a sweep
        row['error'] = f'{type(exc).__name__}: {exc}'.replace('\n', ' ')[:400]
        row['traceback'] = traceback.format_exc()
    row.update(job.get('labels') or {})
    row['wall_s'] = time.perf_counter() - wall0
    row['cpu_s'] = time.process_time() - cpu0
    return row


# ----------------------------------------------------------------------------- CSV
def read_rows(path: pathlib.Path) -> List[Dict[str, str]]:
    """Return the complete rows of a per-run CSV (none if it does not exist).

    A row cut short by an interrupted write (missing fields) is dropped: it runs again.
    """
    path = pathlib.Path(path)
    if not path.exists() or path.stat().st_size == 0:
        return []
    with path.open(newline='') as f:
        reader = csv.DictReader(f)
        return [r for r in reader if r.get('run_id') and None not in r.values()
                and r.get('error') is not None]


def latest_rows(path: pathlib.Path) -> Dict[str, Dict[str, str]]:
    """Return run id -> row of a per-run CSV (a good row wins over a failed one)."""
    out: Dict[str, Dict[str, str]] = {}
    for row in read_rows(path):
        previous = out.get(row['run_id'])
        if previous is None or not row.get('error') or previous.get('error'):
            out[row['run_id']] = row
    return out


def _columns(cells: Sequence[Cell], existing: Sequence[str]) -> List[str]:
    labels: List[str] = []
    for cell in cells:
        labels += [k for k in cell.labels if k not in labels]
    wanted = [*ID_COLUMNS, *labels, *METRIC_COLUMNS, *TAIL_COLUMNS]
    columns = list(existing) or []
    for column in wanted:
        if column not in columns:
            columns.append(column)
    return columns


def _fmt(value: Any) -> str:
    if value is None:
        return ''
    if isinstance(value, (bool, np.bool_)):
        return 'True' if value else 'False'
    if isinstance(value, (float, np.floating)):
        return 'nan' if not math.isfinite(float(value)) else f'{float(value):.6g}'
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value, default=str)
    return str(value)


def _prepare(out_csv: pathlib.Path, columns: List[str]) -> None:
    """Create the CSV with ``columns``, or rewrite it with them if its header lacks some."""
    rows = read_rows(out_csv)
    header: List[str] = []
    if out_csv.exists() and out_csv.stat().st_size:
        with out_csv.open(newline='') as f:
            header = next(csv.reader(f), [])
    if header == columns:
        return
    out_csv.parent.mkdir(parents=True, exist_ok=True)
    with out_csv.open('w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=columns, extrasaction='ignore')
        writer.writeheader()
        for row in rows:
            writer.writerow(row)


# ----------------------------------------------------------------------------- metadata
def git_describe() -> str:
    """Return ``git describe --always --dirty`` of the workspace ('' outside git)."""
    try:
        out = subprocess.run(['git', 'describe', '--always', '--dirty'], capture_output=True,
                             text=True, timeout=10, cwd=pathlib.Path(__file__).parent)
    except (OSError, subprocess.SubprocessError):
        return ''
    return out.stdout.strip() if out.returncode == 0 else ''


def meta_path(out_csv: pathlib.Path) -> pathlib.Path:
    """Return the sidecar of a per-run CSV: ``<stem>.meta.json`` beside it."""
    out_csv = pathlib.Path(out_csv)
    return out_csv.with_name(f'{out_csv.stem}.meta.json')


def _mission_file(name: str) -> str:
    from plume_bringup.mission import config_root, resolve_mission_path
    path = resolve_mission_path(name).resolve()
    root = config_root().resolve().parent
    try:
        return str(path.relative_to(root))
    except ValueError:
        return str(path)


def write_meta(out_csv: pathlib.Path, cells: Sequence[Cell], command: str,
               invocation: Mapping[str, Any]) -> pathlib.Path:
    """Record what made ``out_csv``: command, mission files, cells, git; invocations appended."""
    path = meta_path(out_csv)
    previous = json.loads(path.read_text()) if path.exists() else {}
    known = {c['cell']: c for c in previous.get('cells', [])}
    for cell in cells:
        known[cell.cell] = {'cell': cell.cell, 'mission': cell.mission,
                            'overrides': dict(cell.overrides), 'seeds': list(cell.seeds),
                            'labels': dict(cell.labels)}
    missions = sorted({_mission_file(c['mission']) for c in known.values()})
    meta = {'csv': pathlib.Path(out_csv).name, 'command': command, 'git': git_describe(),
            'missions': missions, 'runs': sum(len(c['seeds']) for c in known.values()),
            'cells': list(known.values()),
            'invocations': previous.get('invocations', []) + [dict(invocation)]}
    path.write_text(json.dumps(meta, indent=1, default=str) + '\n')
    return path


# ----------------------------------------------------------------------------- the sweep
def progress_bar(total: int, stream=None):
    """Return the sweep's progress bar (tqdm on ``stream``, default stderr): runs, ETA."""
    from tqdm import tqdm
    return tqdm(total=int(total), unit='run', desc='[sweep]', file=stream or sys.stderr,
                dynamic_ncols=True, smoothing=0.1)


def report_failures(failures: Sequence[Mapping[str, str]], stream=None,
                    lines: int = 6) -> None:
    """Print each failed run's id, error and the last ``lines`` lines of its traceback."""
    stream = stream if stream is not None else sys.stderr
    if not failures:
        return
    stream.write(f'[sweep] {len(failures)} failed run(s):\n')
    for failure in failures:
        stream.write(f'  {failure["run_id"]}: {failure["error"]}\n')
        tail = [x for x in str(failure.get('traceback') or '').rstrip().splitlines()][-lines:]
        stream.write(''.join(f'      {x}\n' for x in tail))
    stream.flush()


def run_sweep(cells: Iterable[Cell], out_csv: pathlib.Path, workers: int = 2, nice: int = 10,
              progress: bool = True, command: Optional[str] = None,
              retry_failed: bool = False, max_runs: Optional[int] = None,
              scheduler: Optional[str] = None,
              engine: Optional[Callable[..., Iterator[Dict[str, Any]]]] = None
              ) -> Dict[str, int]:
    """Run every run of ``cells`` not yet in ``out_csv``; append its row as it finishes.

    Parameters
    ----------
    cells : iterable of Cell
        The sweep; cell ids must be unique.
    out_csv : pathlib.Path
        Per-run CSV (created, extended with new columns, appended to). Its sidecar
        ``<stem>.meta.json`` is updated; tracks of the cells' ``keep_tracks`` seeds go to
        :func:`tracks_path`.
    workers : int
        Local worker processes (1: in this process; ignored with a scheduler).
    nice : int
        Niceness increment of the workers.
    progress : bool
        Draw a progress line on stderr.
    command : str, optional
        The command recorded in the sidecar (default: this process's command line).
    retry_failed : bool
        Run again the runs whose row records an error.
    max_runs : int, optional
        Run at most this many new runs (the cells' seed-major order is kept).
    scheduler : str, optional
        ``tcp://HOST:PORT`` of a Dask scheduler (default: ``PLUME_DASK_SCHEDULER``, else a
        local cluster of ``workers`` processes).
    engine : callable, optional
        ``engine(jobs, workers, nice, scheduler)`` yielding rows (default
        :func:`plume_bringup.engine.dask_engine`).

    Returns
    -------
    dict
        ``total`` runs of the cells, ``skipped`` (already in the CSV), ``ran``, ``failed``.
    """
    cells = list(cells)
    reserved = {*ID_COLUMNS, *METRIC_COLUMNS, *TAIL_COLUMNS}
    for cell in cells:
        clash = sorted(set(cell.labels) & reserved)
        if clash:
            raise ValueError(f'cell {cell.cell}: labels {", ".join(clash)} are run columns')
    ids = [c.cell for c in cells]
    duplicates = sorted({i for i in ids if ids.count(i) > 1})
    if duplicates:
        raise ValueError(f'duplicate cell ids: {", ".join(duplicates)}')
    out_csv = pathlib.Path(out_csv)
    rows = latest_rows(out_csv)
    done = {r for r, row in rows.items() if not (retry_failed and row.get('error'))}
    jobs = []
    for cell in cells:
        for seed in cell.seeds:
            rid = run_id(cell.cell, seed)
            if rid in done:
                continue
            jobs.append({'run_id': rid, 'cell': cell.cell, 'mission': cell.mission,
                         'overrides': dict(cell.overrides), 'labels': dict(cell.labels),
                         'tracks': str(tracks_path(out_csv, rid))
                         if seed in cell.keep_tracks else ''})
    jobs.sort(key=lambda j: seed_of(j['run_id']))        # stable: seed-major, cell order kept
    if max_runs is not None:
        jobs = jobs[:max(int(max_runs), 0)]
    total = sum(len(c.seeds) for c in cells)
    counts = {'total': total, 'skipped': total - len(jobs), 'ran': 0, 'failed': 0}
    command = command if command is not None else ' '.join(['python', *sys.argv])
    if engine is None:
        from plume_bringup.engine import dask_engine as engine
    from plume_bringup.engine import scheduler_address
    address = scheduler_address(scheduler)
    failures: List[Dict[str, str]] = []
    started = time.monotonic()
    if jobs:
        header: List[str] = []
        if out_csv.exists() and out_csv.stat().st_size:
            with out_csv.open(newline='') as f:
                header = next(csv.reader(f), [])
        columns = _columns(cells, header)
        _prepare(out_csv, columns)
        bar = progress_bar(len(jobs)) if progress else None
        try:
            with out_csv.open('a', newline='') as f:
                writer = csv.DictWriter(f, fieldnames=columns, extrasaction='ignore')
                for row in engine(jobs, workers, nice, address):
                    writer.writerow({k: _fmt(row.get(k)) for k in columns})
                    f.flush()
                    counts['ran'] += 1
                    if row.get('error'):
                        counts['failed'] += 1
                        failures.append({'run_id': str(row.get('run_id')),
                                         'error': str(row['error']),
                                         'traceback': str(row.get('traceback') or '')})
                    if bar is not None:
                        bar.update(1)
                        bar.set_postfix(failed=counts['failed'], refresh=False)
        finally:
            if bar is not None:
                bar.close()
        if progress:
            report_failures(failures)
    write_meta(out_csv, cells, command, {
        'time_utc': datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds'),
        'command': command, 'git': git_describe(),
        'engine': address or ('in-process' if workers <= 1 else f'local dask, {workers} workers'),
        'workers': workers, **counts, 'wall_s': round(time.monotonic() - started, 1),
        'failures': failures})
    return counts


# ----------------------------------------------------------------------------- summaries
def write_rows(path: pathlib.Path, results: Iterable[Mapping[str, Any]]) -> pathlib.Path:
    """Write one CSV row per runner result to ``path`` (``plume-run --csv``); return it."""
    rows = [dict(run_row(r), mission=r.get('mission'), seed=r.get('seed')) for r in results]
    columns = [c for c in RUN_COLUMNS if any(c in r for r in rows)]
    columns += sorted({k for r in rows for k in r} - set(columns))
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, 'w', newline='') as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _fmt(row.get(k)) for k in columns})
    return path


def summarise(results: Sequence[Mapping[str, Any]]) -> Dict[str, float]:
    """Return runs, success rate and mean ± sd of α (%) and ε (m) over ``results``."""
    out: Dict[str, float] = {'runs': float(len(results))}
    successes = [_truthy(r['success']) for r in results if r.get('success') not in (None, '')]
    if successes:
        out['success_rate'] = float(np.mean(successes))
    for key in ('alpha_pct', 'eps_m'):
        values = np.array([_float(r.get(key)) for r in results], float)
        values = values[np.isfinite(values)]
        if values.size:
            out[f'{key}_mean'] = float(values.mean())
            out[f'{key}_sd'] = float(values.std(ddof=1)) if values.size > 1 else 0.0
    return out


def summary_rows(results: Sequence[Mapping[str, Any]]) -> List[str]:
    """Return printable summary lines for a sweep's results."""
    s = summarise(results)
    lines = [f'runs: {int(s["runs"])}']
    if 'success_rate' in s:
        lines.append(f'success: {100.0 * s["success_rate"]:.0f} %')
    for key, unit in (('alpha_pct', '%'), ('eps_m', 'm')):
        if f'{key}_mean' in s:
            lines.append(f'{key}: {s[f"{key}_mean"]:.4f} +- {s[f"{key}_sd"]:.4f} {unit}')
    return lines


def _float(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return float('nan')


def _truthy(value: Any) -> bool:
    """A flag as written (bool) or read back from a CSV ('True'/'False', '1'/'0')."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    return str(value).strip().lower() in ('true', '1', 'yes')

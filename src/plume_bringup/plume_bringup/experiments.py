"""Every published experiment as a sweep over committed mission files (one sweep runner).

Usage (from the workspace root)::

    nice tools/with_env.sh python -m plume_bringup.experiments WHAT [WHAT ...] \
        [--runs N] [--jobs 2 | --scheduler tcp://HOST:PORT] [--quick] [--set KEY=VALUE ...]
        [--tag _variant]

``WHAT``:

``table18_1``
    Table 18.1: the four formations (``table18_1_<formation>.yaml``) x the start recipes of
    18.2.1 (``start.recipe`` right, left, scattered); ``--runs`` seeds per cell (30; quick 5).
    Writes ``results/tracer_table18_1.csv`` and the per-run ``tracer_table18_1_runs.csv``.
``table20_1``
    Table 20.1: per source height (``world.overrides.source_height``) the 2D line
    (``table20_1_2d.yaml``) and the line plus the flying robot (``table20_1_3d.yaml``) on the
    same seeds (100; quick 5). Writes ``tracer_table20_1{tag}.csv``, ``..._runs.csv`` and the
    paired 3D-minus-2D differences ``..._paired.csv``. ``--set`` overrides every cell (e.g.
    ``--set robots.*.params.tracer.scale_centre_includes_flyer=true --tag _flyer_centre``).
``scenarios``
    The scenario figures, one seeded run each (``results/plots/wide_plume.png``,
    ``plume_finding.png``, ``source_declaration.png``, ``windless.png``, ``windless_still.png``).
``follower``
    Part III (12.2, 13.1): ``lawnmower_full`` with per-reception acoustic loss
    (``world.overrides.acoustic_loss_probability`` 0-0.3), own-motion compensation, multipath
    outliers (``world.overrides.outlier_probability``) and an outlier burst (mission events),
    ``sideways`` and ``lawnmower_simple`` (unicycles); 5 seeds per row (quick: 3 seeds, loss 0
    and 0.2 only). Writes ``follower_runs.csv``, ``follower.csv`` and the figures 12.x, 13.1.
``part_v``
    Part V (Fig 25.3): ``marine_triangle_a|b|c`` (the three starts), as shipped, with the
    follower's scale adjustment (26.1) and with the leaders' s_cw capped at 1.7; seed 1
    (``--runs N``: seeds 1..N). Writes ``follower_part_v_runs.csv``, its rows of
    ``follower.csv`` and ``fig25_3_<variant>.png``.
``eval`` (``compare``, ``offset``, ``table20`` for one part)
    The method comparison: four formations and the three single-robot baselines
    (``tunnel_surge_cast.yaml``, ``robots.k1.params.baseline.method``) in the tunnel and in
    meandering wind, recipe cycling with the seed; the start-offset sweep; Table 20.1 in the
    comparison's protocol. Timeout: 3 x the straight-line travel time (:func:`comparison_duration`)
    as each cell's ``duration``. 100 seeds (quick: a few). Writes ``eval[_quick]_runs.csv``,
    ``..._summary.csv``, ``..._summary.md`` and ``plots/eval[_quick]_*.png``.
``all``
    Everything above.

Every per-run CSV has a sidecar ``<name>.meta.json`` (command, mission files, overrides, seeds,
``git describe``); rerunning a command runs only the missing runs (:mod:`plume_bringup.sweep`).
Tracks of the runs a figure needs are kept under ``results/tracks/`` (not committed).
"""

from __future__ import annotations

import argparse
import csv
import math
import pathlib
import sys
import time
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from plume_sim.core.scenarios import build

from plume_bringup.sweep import Cell, latest_rows, run_sweep, tracks_path

RESULTS = pathlib.Path('results')
#: Table 18.1: formation -> mission file; start recipes of 18.2.1
TABLE18_MISSIONS = {'rectangle5_tunnel': 'table18_1_rectangle5', 'inverted_v5':
                    'table18_1_inverted_v5', 'line3': 'table18_1_line3',
                    'inverted_v3': 'table18_1_inverted_v3'}
TABLE18_STARTS = ('right', 'left', 'scattered')
#: Table 20.1: source heights (m) and mode -> mission file
TABLE20_HEIGHTS = (0.10, 0.15, 0.20, 0.25, 0.30)
TABLE20_MISSIONS = {'2d': 'table20_1_2d', '3d': 'table20_1_3d'}

#: the method comparison: method -> (mission file, overrides)
FORMATION_METHODS = {'formation_rectangle5': 'table18_1_rectangle5',
                     'formation_inverted_v5': 'table18_1_inverted_v5',
                     'formation_line3': 'table18_1_line3',
                     'formation_inverted_v3': 'table18_1_inverted_v3'}
BASELINE_METHODS = ('surge_cast', 'casting', 'upwind')
BASELINE_MISSION = 'tunnel_surge_cast'
COMPARE_METHODS = tuple(FORMATION_METHODS) + BASELINE_METHODS
#: meandering wind of the harder condition: the flow of the committed scenario
#: config/scenarios/wind_tunnel_meandering.yaml (plume_sim MeanderingFlow), put on each cell's own
#: scenario, so the two conditions differ only in the wind
MEANDER_SCENARIO = 'wind_tunnel_meandering.yaml'
CONDITIONS = ('tunnel', 'meander')


def condition_overrides(condition: str) -> Dict[str, Any]:
    """Return the mission overrides of a comparison condition (``tunnel``: none)."""
    if condition == 'meander':
        return {'world.overrides.flow': build(MEANDER_SCENARIO)['flow']}
    if condition != 'tunnel':
        raise ValueError(f'unknown condition {condition!r}; known: {CONDITIONS}')
    return {}


COMPARE_OFFSET = 0.5                         #: m, start line off the plume axis (18.2.1 a/b)
OFFSET_METHODS = ('formation_rectangle5', 'formation_line3') + BASELINE_METHODS
OFFSETS = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25)  #: m, to the right of the plume axis
TABLE20_METHODS = {'formation_line3': 'table20_1_2d', 'formation_line3_flyer': 'table20_1_3d'}
TIMEOUT_FACTOR = 3.0                         #: timeout = 3 x straight-line travel time

#: Part III rows: label -> (mission, overrides)
COMPENSATED = {'robots.auv.params.follower.own_motion_compensation': True}
LOSS = 'world.overrides.acoustic_loss_probability'
#: every reception between 300 s and 330 s takes a path 10-40 m longer (ranges 5-20 m long)
BURST = {'events': [{'t': 300.0, 'acoustic_outlier_probability': 1.0},
                    {'t': 330.0, 'acoustic_outlier_probability': 0.0}],
         'world.overrides.acoustic.outlier_min': 10.0,
         'world.overrides.acoustic.outlier_max': 40.0}
FOLLOWER_LOSSES = (0.0, 0.1, 0.2, 0.3)
PART_V_MISSIONS = {'a': 'marine_triangle_a', 'b': 'marine_triangle_b', 'c': 'marine_triangle_c'}
PART_V_VARIANTS = {
    'part_v': {},                                                                # thesis 25
    'part_v_scaled': {'robots.auv.params.follower.scale_adjustment': True},      # (26.1)
    'part_v_scw_max_1.7': {'robots.leader_a.params.tracer.crosswind_scale_max': 1.7,
                           'robots.leader_b.params.tracer.crosswind_scale_max': 1.7},
}
#: the seed whose tracks make the follower figures (the former scripts' choice)
FIGURE_SEED = 1

#: scenario figures: name -> (mission, overrides), seed 0
SCENARIOS: Dict[str, Tuple[str, Dict[str, Any]]] = {
    # Fig 18.3: three robots in a line, centred in the wide plume, close together; the
    # formation widens on the odour and then traces the plume edges
    'wide_plume': ('webots_line3_wide', {
        'duration': 260.0, 'start': {'recipe': 'centre', 'x': 5.0, 'spacing': 0.2},
        'robots.*.params.tracer.crosswind_scale_initial': 0.2,
        'robots.*.params.tracer.crosswind_scale_min': 0.15,
        'robots.*.params.tracer.crosswind_scale_max': 1.5}),
    # the same start in the standard plume (gamma = 4e-7 per 32 ms step), for comparison
    'wide_plume_standard': ('webots_line3_wide', {
        'duration': 260.0, 'start': {'recipe': 'centre', 'x': 5.0, 'spacing': 0.2},
        'world.scenario': 'webots', 'world.overrides': {'growth_rate': 4.0e-7 / 0.032},
        'robots.*.params.tracer.crosswind_scale_initial': 0.2,
        'robots.*.params.tracer.crosswind_scale_min': 0.15,
        'robots.*.params.tracer.crosswind_scale_max': 1.5}),
    # 19.1: diagonal formation moving crosswind (to the left) from outside the plume, switch to
    # tracing above the threshold
    'plume_finding': ('tunnel_line3', {
        'start': {'recipe': 'right', 'offset': 1.45, 'x': 7.0},
        'robots.*.params.tracer.initial_mode': 'finding',
        'robots.*.params.tracer.finding_formation_file': 'diagonal3',
        'robots.*.params.tracer.finding_threshold': 1000.0,
        'robots.*.params.tracer.finding_direction': 1.0}),
    # 19.2: the rectangle goes on past the source until c_f << c_b over the window declares it
    'source_declaration': ('tunnel_rectangle5', {
        'start': {'recipe': 'right', 'x': 0.7}, 'end.reach_source_x': False,
        'robots.*.params.tracer.source_declaration': True,
        'robots.*.params.tracer.crosswind_gain': 1.5e-5,
        'robots.*.params.tracer.declaration_window': 6.0,
        'robots.*.params.tracer.declaration_ratio': 0.25,
        'robots.*.params.tracer.declaration_min_back': 50.0}),
    # 19.3-19.7, Fig 19.1a: windless controller in the 1 m/s tunnel
    'windless': ('windless_line3_wind', {
        'start': {'recipe': 'right', 'x': 0.7},
        'robots.*.params.tracer.centring_gain': 4000.0}),
    # Fig 19.1b: still air, the tunnel flooded with odour first, start 2 m downwind
    'windless_still': ('windless_line3_still', {}),
}


# ----------------------------------------------------------------------------- timeouts
def comparison_duration(mission: str, overrides: Optional[Mapping[str, Any]] = None) -> float:
    """Return the method comparison's timeout (s) of a cell: the mission's ``duration``.

    3 x the straight-line travel time from the nominal start centroid (the start recipe's line
    centre, or the centroid of the robots' start poses) to the source, at the nominal speed:
    the tracers' ``linear_gain`` (0.1 m/s in the tunnel, 0.07 m/s in Webots) or the
    baseline's ``speed``. The one place the comparison's timeout is computed.
    """
    from plume_bringup.mission import load_mission
    from plume_bringup.runner import node_values, robot_parameter_sources
    from plume_bringup.starts import start_settings

    m = load_mission(mission, check_ports=False, overrides=dict(overrides or {}))
    world = dict(m.world.get('overrides') or {})
    source = np.asarray(build(m.world['scenario'], **world)['source']['position'], float)
    if m.start:
        cfg = start_settings(m.start)
        sign = {'right': -1.0, 'left': 1.0}.get(cfg['recipe'], 0.0)
        y0 = float(source[1]) if cfg['y'] is None else float(cfg['y'])
        start = np.array([float(cfg['x']), y0 + sign * float(cfg['offset'])])
    else:
        start = np.mean([[r.start['x'], r.start['y']] for r in m.robots], axis=0)
    speeds = []
    for robot in m.robots:
        sources = robot_parameter_sources(m, robot, 0)
        if robot.role in ('tracer', 'marine_leader'):
            speeds.append(float(node_values(sources, robot, 'tracer').get('linear_gain', 0.1)))
        elif robot.role == 'baseline':
            speeds.append(float(node_values(sources, robot, 'baseline').get('speed', 0.1)))
    speed = min(speeds) if speeds else 0.1
    return TIMEOUT_FACTOR * float(np.linalg.norm(source[:2] - start)) / speed


def method_cell(method: str) -> Tuple[str, Dict[str, Any]]:
    """Return (mission file, overrides) of a method of the comparison."""
    if method in FORMATION_METHODS:
        return FORMATION_METHODS[method], {}
    if method in TABLE20_METHODS:
        return TABLE20_METHODS[method], {}
    if method in BASELINE_METHODS:
        return BASELINE_MISSION, {'robots.k1.params.baseline.method': method}
    raise ValueError(f'unknown method {method!r}; known: '
                     f'{", ".join((*COMPARE_METHODS, *TABLE20_METHODS))}')


def _timed(cell: Cell) -> Cell:
    """Return ``cell`` with its comparison timeout as the mission's duration."""
    duration = comparison_duration(cell.mission, cell.overrides)
    return Cell(cell.cell, cell.mission, {**cell.overrides, 'duration': round(duration, 3)},
                cell.seeds, cell.labels, cell.keep_tracks)


# ----------------------------------------------------------------------------- cells
def table18_cells(seeds: Sequence[int], extra: Optional[Mapping[str, Any]] = None
                  ) -> List[Cell]:
    """Return the Table 18.1 cells: formation x start recipe."""
    return [Cell(f'table18_1/{formation}/{start}', mission,
                 {'start.recipe': start, **(extra or {})}, tuple(seeds),
                 {'formation': formation, 'start': start})
            for formation, mission in TABLE18_MISSIONS.items() for start in TABLE18_STARTS]


def table20_cells(seeds: Sequence[int], heights: Sequence[float] = TABLE20_HEIGHTS,
                  extra: Optional[Mapping[str, Any]] = None) -> List[Cell]:
    """Return the Table 20.1 cells: source height x mode (2D, 3D), the same seeds."""
    return [Cell(f'table20_1/h{height:.2f}/{mode}', mission,
                 {'world.overrides.source_height': float(height), **(extra or {})},
                 tuple(seeds), {'height_m': float(height), 'mode': mode})
            for height in heights for mode, mission in TABLE20_MISSIONS.items()]


def compare_cells(seeds: Sequence[int], methods: Sequence[str] = COMPARE_METHODS,
                  conditions: Sequence[str] = CONDITIONS) -> List[Cell]:
    """Return the method comparison cells.

    The start recipe cycles with the seed (``right``, ``left``, ``scattered`` for seed % 3 =
    0, 1, 2), the same for every method.
    """
    cells = []
    for condition in conditions:
        for method in methods:
            mission, overrides = method_cell(method)
            for k, recipe in enumerate(TABLE18_STARTS):
                mine = tuple(s for s in seeds if s % len(TABLE18_STARTS) == k)
                if not mine:
                    continue
                cells.append(_timed(Cell(
                    f'compare/{condition}/{method}/{recipe}', mission,
                    {**overrides, **condition_overrides(condition), 'start.recipe': recipe,
                     'start.offset': COMPARE_OFFSET}, mine,
                    {'experiment': 'compare', 'method': method, 'condition': condition,
                     'recipe': recipe, 'offset_m': COMPARE_OFFSET})))
    return cells


def offset_cells(seeds: Sequence[int], methods: Sequence[str] = OFFSET_METHODS,
                 offsets: Sequence[float] = OFFSETS) -> List[Cell]:
    """Return the start-offset sweep cells (tunnel, a crosswind line right of the axis)."""
    cells = []
    for offset in offsets:
        for method in methods:
            mission, overrides = method_cell(method)
            cells.append(_timed(Cell(
                f'offset/{method}/{offset:.2f}', mission,
                {**overrides, 'start.recipe': 'right', 'start.offset': float(offset)},
                tuple(seeds), {'experiment': 'offset', 'method': method,
                               'condition': f'tunnel_offset_{offset:.2f}m', 'recipe': 'right',
                               'offset_m': float(offset)})))
    return cells


def eval_table20_cells(seeds: Sequence[int], heights: Sequence[float] = TABLE20_HEIGHTS
                       ) -> List[Cell]:
    """Return Table 20.1 in the comparison's protocol (its timeout), per height and method."""
    return [_timed(Cell(f'table20/{method}/h{height:.2f}', mission,
                        {'world.overrides.source_height': float(height)}, tuple(seeds),
                        {'experiment': 'table20', 'method': method,
                         'condition': f'webots3d_h{height:.2f}', 'recipe': 'centre',
                         'offset_m': 0.5}))
            for height in heights for method, mission in TABLE20_METHODS.items()]


def eval_cells(quick: bool = False, seeds: int = 100,
               only: Optional[Sequence[str]] = None) -> List[Cell]:
    """Return the cells of ``make eval`` (or ``make eval-quick``), parts ``only`` if given."""
    if quick:
        parts = {'compare': compare_cells(range(2)),
                 'offset': offset_cells(range(1), offsets=(0.0, 0.5, 1.0)),
                 'table20': eval_table20_cells(range(1), heights=(0.10,))}
    else:
        parts = {'compare': compare_cells(range(seeds)), 'offset': offset_cells(range(seeds)),
                 'table20': eval_table20_cells(range(seeds))}
    return [c for name, cells in parts.items() if not only or name in only for c in cells]


def follower_cells(seeds: Sequence[int], quick: bool = False) -> List[Cell]:
    """Return the Part III rows: scenario label and loss rate as labels."""
    losses = (0.0, 0.2) if quick else FOLLOWER_LOSSES
    keep = (FIGURE_SEED,)
    cells = []
    for label, extra in (('full', {}), ('full_compensated', COMPENSATED)):
        for loss in losses:
            figure = (label, loss) in (('full', 0.0), ('full_compensated', 0.2))
            cells.append(Cell(f'follower/{label}/loss{loss:.2f}', 'lawnmower_full',
                              {**extra, LOSS: float(loss)}, tuple(seeds),
                              {'row': label, 'loss_rate': float(loss)},
                              keep if figure else ()))
    for label, extra in (('full', {}), ('full_compensated', COMPENSATED)):
        cells.append(Cell(f'follower/{label}_outliers', 'lawnmower_full',
                          {**extra, 'world.overrides.outlier_probability': 0.05}, tuple(seeds),
                          {'row': f'{label}_outliers', 'loss_rate': 0.0}))
        cells.append(Cell(f'follower/{label}_outlier_burst', 'lawnmower_full',
                          {**extra, **BURST}, tuple(seeds),
                          {'row': f'{label}_outlier_burst', 'loss_rate': 0.0}))
    cells.append(Cell('follower/sideways', 'sideways', {}, tuple(seeds),
                      {'row': 'sideways', 'loss_rate': 0.0}, keep))
    cells.append(Cell('follower/unicycle', 'lawnmower_simple', {}, tuple(seeds),
                      {'row': 'unicycle', 'loss_rate': 0.0}, keep))
    return cells


def part_v_cells(seeds: Sequence[int] = (FIGURE_SEED,),
                 variants: Sequence[str] = tuple(PART_V_VARIANTS)) -> List[Cell]:
    """Return the Part V cells: variant x start (marine_triangle_a|b|c)."""
    return [Cell(f'part_v/{variant}/{start}', mission, dict(PART_V_VARIANTS[variant]),
                 tuple(seeds), {'row': variant, 'loss_rate': 0.0, 'start': start},
                 tuple(seeds))
            for variant in variants for start, mission in PART_V_MISSIONS.items()]


def scenario_cells(only: Optional[Sequence[str]] = None) -> List[Cell]:
    """Return one cell per scenario figure (seed 0, tracks kept)."""
    return [Cell(f'scenarios/{name}', mission, overrides, (0,), {'figure': name}, (0,))
            for name, (mission, overrides) in SCENARIOS.items() if not only or name in only]


# ----------------------------------------------------------------------------- statistics
def _float(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _flag(value: Any) -> bool:
    return str(value).strip().lower() in ('true', '1')


def _ok(rows: Iterable[Mapping[str, Any]]) -> List[Mapping[str, Any]]:
    return [r for r in rows if not r.get('error')]


def tracer_summary(rows: Sequence[Mapping[str, Any]]) -> Dict[str, float]:
    """Return runs, failed, success rate and alpha/eps mean and sd over the reached runs."""
    good = _ok(rows)
    reached = [r for r in good if _flag(r.get('reached'))]
    alpha = np.array([_float(r['alpha_pct']) for r in reached], float)
    eps = np.array([_float(r['eps_m']) for r in reached], float)
    alpha, eps = alpha[np.isfinite(alpha)], eps[np.isfinite(eps)]
    return {
        'runs': len(good), 'failed': len(rows) - len(good),
        'success_rate': float(np.mean([_flag(r.get('success')) for r in good]))
        if good else math.nan,
        'alpha_mean_pct': float(alpha.mean()) if alpha.size else math.nan,
        'alpha_sd_pct': float(alpha.std(ddof=1)) if alpha.size > 1 else math.nan,
        'eps_mean_m': float(eps.mean()) if eps.size else math.nan,
        'eps_sd_m': float(eps.std(ddof=1)) if eps.size > 1 else math.nan,
    }


def table18_rows(rows: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Return Table 18.1 (formation, start, runs, failed, success rate, alpha %, eps m)."""
    out = []
    for formation in TABLE18_MISSIONS:
        for start in TABLE18_STARTS:
            cell = [r for r in rows if r.get('formation') == formation
                    and r.get('start') == start]
            if cell:
                out.append({'formation': formation, 'start': start, **tracer_summary(cell)})
    return out


def table20_rows(rows: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Return Table 20.1 (height, mode, runs, failed, eps mean and sd m, success rate)."""
    out = []
    for height in sorted({_float(r['height_m']) for r in rows}):
        for mode in TABLE20_MISSIONS:
            cell = [r for r in rows if abs(_float(r['height_m']) - height) < 1e-9
                    and r.get('mode') == mode]
            if cell:
                s = tracer_summary(cell)
                out.append({'height_m': height, 'mode': mode, 'runs': s['runs'],
                            'failed': s['failed'], 'eps_mean_m': s['eps_mean_m'],
                            'eps_sd_m': s['eps_sd_m'], 'success_rate': s['success_rate']})
    return out


def paired_differences(per_run: Iterable[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Per height: mean of eps_3d - eps_2d over seeds both modes reached, 95 % t interval.

    ``share_3d_lower`` is the fraction of those seeds where the 3D error is the smaller one.
    """
    from scipy import stats
    by_key = {(_float(r['height_m']), r['mode'], int(_float(r['seed']))): r
              for r in _ok(per_run)}
    out = []
    for h in sorted({k[0] for k in by_key}):
        diffs = []
        for s in sorted({k[2] for k in by_key if k[0] == h}):
            a, b = by_key.get((h, '3d', s)), by_key.get((h, '2d', s))
            if a and b and _flag(a.get('reached')) and _flag(b.get('reached')):
                diffs.append(_float(a['eps_m']) - _float(b['eps_m']))
        diffs = np.array(diffs, float)
        n = diffs.size
        mean = float(np.mean(diffs)) if n else math.nan
        half = (float(stats.t.ppf(0.975, n - 1) * np.std(diffs, ddof=1) / math.sqrt(n))
                if n > 1 else math.nan)
        out.append({'height_m': h, 'pairs': n, 'diff_mean_m': mean,
                    'diff_ci_low_m': mean - half, 'diff_ci_high_m': mean + half,
                    'share_3d_lower': float(np.mean(diffs < 0.0)) if n else math.nan})
    return out


FOLLOWER_COLUMNS = ('scenario', 'loss_rate', 'runs', 'delta_straight_p95_m',
                    'delta_turn_max_m', 'eps_mean_m', 'eps_sd_m', 'in_formation_fraction')


def follower_summary(label: str, loss: float, rows: Sequence[Mapping[str, Any]]
                     ) -> Dict[str, Any]:
    """Aggregate a follower row of ``follower.csv``.

    Mean of the per-run p95 |delta| and sd of eps, max of the turn maxima, mean of eps and of
    the in-formation fraction. Part V rows: p95 |delta| over every settled sample (no legs)
    and the fraction of samples behind the leaders.
    """
    good = _ok(rows)

    def values(key):
        return np.array([_float(r.get(key)) for r in good], float)

    def mean(key):
        v = values(key)
        return float(np.nanmean(v)) if np.isfinite(v).any() else math.nan

    part_v = label.startswith('part_v')
    turn = values('follower_delta_turn_max_m')
    return {'scenario': label, 'loss_rate': loss, 'runs': len(good),
            'failed': len(rows) - len(good),
            'delta_straight_p95_m': mean('follower_delta_abs_p95_m' if part_v
                                         else 'follower_delta_straight_p95_m'),
            'delta_turn_max_m': math.nan if part_v or not np.isfinite(turn).any()
            else float(np.nanmax(turn)),
            'eps_mean_m': mean('follower_eps_mean_m'), 'eps_sd_m': mean('follower_eps_sd_m'),
            'in_formation_fraction': mean('follower_following_fraction' if part_v
                                          else 'follower_in_formation_fraction')}


def follower_rows(rows: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Return the ``follower.csv`` rows (in the order of first appearance)."""
    keys: List[Tuple[str, float]] = []
    for r in rows:
        key = (r['row'], _float(r['loss_rate']))
        if key not in keys:
            keys.append(key)
    return [follower_summary(label, loss, [r for r in rows if r['row'] == label
                                           and _float(r['loss_rate']) == loss])
            for label, loss in keys]


# ----------------------------------------------------------------------------- files
def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return '' if math.isnan(value) else f'{value:.6g}'
    return str(value)


def write_table(path: pathlib.Path, rows: Sequence[Mapping[str, Any]],
                columns: Optional[Sequence[str]] = None) -> pathlib.Path:
    """Write ``rows`` (``columns``, default the first row's keys) to ``path``; return it."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    columns = list(columns or (rows[0].keys() if rows else []))
    with path.open('w', newline='') as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        for row in rows:
            writer.writerow([_fmt(row.get(c, math.nan)) for c in columns])
    return path


def _rows(path: pathlib.Path, cells: Sequence[Cell]) -> List[Dict[str, str]]:
    """Return the rows of ``cells`` in the per-run CSV ``path`` (cell and seed order)."""
    rows = latest_rows(path)
    return [rows[rid] for c in cells for rid in c.run_ids() if rid in rows]


def _sweep(cells: Sequence[Cell], path: pathlib.Path, args) -> List[Dict[str, str]]:
    if not args.report_only:
        counts = run_sweep(cells, path, workers=args.jobs, command=args.command,
                           retry_failed=args.retry_failed, max_runs=args.max_runs,
                           scheduler=args.scheduler)
        print(f"[experiments] {path}: {counts['ran']} run ({counts['failed']} failed), "
              f"{counts['skipped']} already there, {counts['total']} in the sweep", flush=True)
    return _rows(path, cells)


def _show(rows: Sequence[Mapping[str, Any]]) -> None:
    for row in rows:
        print('  ' + ', '.join(f'{k}={_fmt(v)}' for k, v in row.items()), flush=True)


def do_table18(args) -> None:
    """Table 18.1 (see the module docstring)."""
    out = args.out
    cells = table18_cells(range(args.runs or (5 if args.quick else 30)), args.overrides)
    rows = _sweep(cells, out / 'tracer_table18_1_runs.csv', args)
    table = table18_rows(rows)
    write_table(out / 'tracer_table18_1.csv', table,
                ('formation', 'start', 'runs', 'failed', 'success_rate', 'alpha_mean_pct',
                 'alpha_sd_pct', 'eps_mean_m', 'eps_sd_m'))
    _show(table)


def do_table20(args) -> None:
    """Table 20.1 (see the module docstring)."""
    out, tag = args.out, args.tag
    cells = table20_cells(range(args.runs or (5 if args.quick else 100)),
                          extra=args.overrides)
    rows = _sweep(cells, out / f'tracer_table20_1{tag}_runs.csv', args)
    table = table20_rows(rows)
    write_table(out / f'tracer_table20_1{tag}.csv', table,
                ('height_m', 'mode', 'runs', 'failed', 'eps_mean_m', 'eps_sd_m'))
    write_table(out / f'tracer_table20_1{tag}_paired.csv', paired_differences(rows),
                ('height_m', 'pairs', 'diff_mean_m', 'diff_ci_low_m', 'diff_ci_high_m',
                 'share_3d_lower'))
    _show(table)


def do_scenarios(args) -> None:
    """The scenario figures (see the module docstring)."""
    from plume_bringup import plots
    path = args.out / 'scenarios_runs.csv'
    cells = scenario_cells()
    rows = {r['figure']: r for r in _sweep(cells, path, args)}
    for written in plots.scenario_plots(args.out / 'plots', {
            name: tracks_path(path, f'scenarios/{name}/s0') for name in SCENARIOS}, rows):
        print(f'  {written}')


def _follower_table(out: pathlib.Path) -> List[Dict[str, Any]]:
    """Rebuild ``follower.csv`` from every row of both follower sweeps, in the cells' order."""
    rows: List[Dict[str, str]] = []
    for name in ('follower_runs.csv', 'follower_part_v_runs.csv'):
        rows += [r for r in latest_rows(out / name).values()]
    order = []
    for cell in follower_cells((0,)) + part_v_cells():
        key = (cell.labels['row'], float(cell.labels['loss_rate']))
        if key not in order:
            order.append(key)
    table = sorted(follower_rows(rows), key=lambda r: order.index(
        (r['scenario'], r['loss_rate'])) if (r['scenario'], r['loss_rate']) in order
        else len(order))
    write_table(out / 'follower.csv', table, FOLLOWER_COLUMNS)
    return table


def do_follower(args) -> None:
    """Part III rows and figures (see the module docstring)."""
    from plume_bringup import plots
    path = args.out / 'follower_runs.csv'
    runs = args.runs or (3 if args.quick else 5)
    cells = follower_cells(range(runs), args.quick)
    if args.overrides:
        cells = [Cell(c.cell, c.mission, {**c.overrides, **args.overrides}, c.seeds, c.labels,
                      c.keep_tracks) for c in cells]
    rows = _sweep(cells, path, args)
    table = _follower_table(args.out)
    figures = {name: tracks_path(path, f'{cell}/s{FIGURE_SEED}') for name, cell in (
        ('full', 'follower/full/loss0.00'), ('full_loss', 'follower/full_compensated/loss0.20'),
        ('sideways', 'follower/sideways'), ('unicycle', 'follower/unicycle'))}
    for written in plots.follower_plots(args.out / 'plots', figures,
                                        [r for r in table if not
                                         str(r['scenario']).startswith('part_v')]):
        print(f'  {written}')
    _show([r for r in table if r['scenario'] in {x.get('row') for x in rows}])


def do_part_v(args) -> None:
    """Part V rows and figures (see the module docstring)."""
    from plume_bringup import plots
    path = args.out / 'follower_part_v_runs.csv'
    seeds = range(FIGURE_SEED, FIGURE_SEED + (args.runs or 1))
    variants = tuple(PART_V_VARIANTS)
    cells = part_v_cells(seeds, variants)
    rows = _sweep(cells, path, args)
    table = _follower_table(args.out)
    for variant in variants:
        runs = [tracks_path(path, f'part_v/{variant}/{start}/s{FIGURE_SEED}')
                for start in PART_V_MISSIONS]
        written = plots.part_v_plot(args.out / 'plots' / f'fig25_3_{variant}.png', variant,
                                    runs, [r for r in rows if r.get('row') == variant])
        if written:
            print(f'  {written}')
    _show([r for r in table if str(r['scenario']).startswith('part_v')])


def do_eval(args, only: Optional[Sequence[str]] = None) -> None:
    """The method comparison (see the module docstring)."""
    from plume_bringup.evaluation.report import write_report
    prefix = 'eval_quick' if args.quick else 'eval'
    cells = eval_cells(args.quick, args.runs or 100, only)
    started = time.monotonic()
    path = args.out / f'{prefix}_runs.csv'
    _sweep(cells, path, args)
    note = '' if args.report_only else f'last invocation {time.monotonic() - started:.0f} s'
    command = 'make eval-quick' if args.quick else 'make eval'
    written = write_report(cells, path, args.out, prefix, command, note)
    for p in written.values():
        print(f'  {p}')


COMMANDS = ('table18_1', 'table20_1', 'scenarios', 'follower', 'part_v', 'eval', 'compare',
            'offset', 'table20', 'all')


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command-line entry point (see the module docstring)."""
    from plume_bringup.mission import parse_override
    parser = argparse.ArgumentParser(prog='python -m plume_bringup.experiments',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('what', nargs='+', choices=COMMANDS)
    parser.add_argument('--runs', type=int, default=None,
                        help='seeds per cell (defaults: table18_1 30, table20_1 100, '
                             'follower 5, part_v 1, eval 100)')
    parser.add_argument('--jobs', type=int, default=2,
                        help='local Dask worker processes (default 2; 1: in this process)')
    parser.add_argument('--scheduler', metavar='tcp://HOST:PORT',
                        help='run the sweeps on this Dask scheduler\'s workers (default: '
                             '$PLUME_DASK_SCHEDULER, else a local cluster of --jobs workers)')
    parser.add_argument('--quick', action='store_true',
                        help='a quick version (fewer seeds and rows; eval: eval_quick files)')
    parser.add_argument('--out', type=pathlib.Path, default=RESULTS)
    parser.add_argument('--set', action='append', default=[], metavar='KEY.PATH=VALUE',
                        help='mission override for every cell (table18_1, table20_1, '
                             'follower), repeatable')
    parser.add_argument('--tag', default='', help='suffix of the table20_1 output files')
    parser.add_argument('--retry-failed', action='store_true', help='rerun failed runs')
    parser.add_argument('--max-runs', type=int, default=None,
                        help='run at most this many new runs per sweep, then report')
    parser.add_argument('--report-only', action='store_true',
                        help='run nothing; rebuild the tables and figures from the CSVs')
    args = parser.parse_args(argv)
    if args.runs is not None and args.runs < 1 or args.jobs < 1:
        parser.error('--runs and --jobs must be >= 1')
    args.overrides = dict(parse_override(s) for s in args.set)
    args.command = 'python -m plume_bringup.experiments ' + ' '.join(
        list(argv) if argv is not None else sys.argv[1:])
    what = list(COMMANDS[:6]) if 'all' in args.what else list(dict.fromkeys(args.what))
    steps = {'table18_1': do_table18, 'table20_1': do_table20, 'scenarios': do_scenarios,
             'follower': do_follower, 'part_v': do_part_v, 'eval': do_eval,
             'compare': lambda a: do_eval(a, ['compare']),
             'offset': lambda a: do_eval(a, ['offset']),
             'table20': lambda a: do_eval(a, ['table20'])}
    for name in what:
        print(f'[experiments] {name}', flush=True)
        steps[name](args)
    return 0


if __name__ == '__main__':
    sys.exit(main())

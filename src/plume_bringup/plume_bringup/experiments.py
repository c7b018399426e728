"""Every published experiment as a sweep over committed mission files (one sweep runner).

Usage (from the workspace root)::

    nice tools/with_env.sh python -m plume_bringup.experiments WHAT [WHAT ...] \
        [--runs N] [--jobs 2 | --scheduler tcp://HOST:PORT] [--quick] [--set KEY=VALUE ...]
        [--tag _variant]

``WHAT``:

``table18_1``
    Table 18.1: the four formations x the start recipes of 18.2.1 (``start.recipe`` right,
    left, scattered); ``--runs`` seeds per cell (30; quick 5). First in the real-trial tunnel
    (``table18_1_<formation>.yaml``, scenario ``wind_tunnel_trial``, docs/fidelity.md):
    ``results/tracer_table18_1.csv`` and the per-run ``tracer_table18_1_runs.csv``; then in
    the Webots-style replica (``table18_1_<formation>_webots.yaml``, scenario ``wind_tunnel``):
    ``tracer_table18_1_webots.csv`` and ``tracer_table18_1_webots_runs.csv``.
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
    (``world.overrides.acoustic_loss_probability`` 0-0.3), multipath outliers
    (``world.overrides.outlier_probability``), an outlier burst (mission events) and bursty
    loss (``world.overrides.acoustic.burst_loss_probability`` 0.2, bursts of 10 s), each with
    the default (robust) estimator (rows ``full*``) and with the thesis's filters (rows
    ``full_thesis*``, ``estimator: thesis``, ``leader_timeout: 0``; ``full_thesis_compensated``
    adds own-motion compensation); ``sideways`` and ``lawnmower_simple`` (unicycles); 5 seeds
    per row (quick: 3 seeds, only the rows of the link targets, default estimator: loss 0.2
    and 0.3, outliers, outlier burst, bursty loss). Writes ``follower_runs.csv``,
    ``follower.csv`` and the figures 12.x, 13.1.
``part_v``
    Part V (Fig 25.3): ``marine_triangle_a|b|c`` (the three starts), as shipped, with the
    follower's scale adjustment (26.1), with the leaders' s_cw capped at 1.7 and with the
    literal speed law of (24.12) (``speed_gain`` 1), and the variable-depth follower of 26.2
    (``marine_variable_depth.yaml``, start a); seed 1 (``--runs N``: seeds 1..N).
    Writes ``follower_part_v_runs.csv``, its rows of ``follower.csv``,
    ``fig25_3_<variant>.png``, ``fig25_3_contraction.png|json`` (the leaders' span on the way
    to the hose), Figs 25.4-25.6 of start a (``fig25_{4,5,6}_part_v.png``) and
    ``fig26_2_variable_depth.png|json``.
``eval`` (``compare``, ``offset``, ``table20`` for one part)
    The method comparison: four formations and the three single-robot baselines
    (``tunnel_surge_cast.yaml``, ``robots.k1.params.baseline.method``) in the tunnel and in
    meandering wind, recipe cycling with the seed; the start-offset sweep; Table 20.1 in the
    comparison's protocol. Timeout: 3 x the straight-line travel time (:func:`comparison_duration`)
    as each cell's ``duration``. 100 seeds (quick: a few). Writes ``eval[_quick]_runs.csv``,
    ``..._summary.csv``, ``..._summary.md`` and ``plots/eval[_quick]_*.png``.
``offset_sweep``
    Starts anywhere (beyond the thesis): ``supervisor_offplume5`` started as a crosswind line
    0-1.5 m right and 0.25-1.25 m left of the plume axis, the mission supervisor on and off
    (the thesis's tracer) in the same seeds (10; quick 2 and fewer offsets). Writes
    ``offset_sweep_runs.csv`` and ``offset_sweep.csv`` (offset_m, side, supervisor, runs,
    success_rate, alpha_mean_pct, eps_mean_m).
``tracer_3d_full``
    Full-3D tracing with several flyers (beyond the thesis): per source height (1, 0.5, 0.25,
    0, 0.75 m) the thesis's line plus one flyer (``table20_1_3d.yaml``, ``single_flyer``) and
    five flyers with vertical centring (``tracer3d_full_square5.yaml``, ``square5_flyers``)
    on the same seeds: 100 at 1 m, 10 at 0.75 m, ``--runs`` (30; quick 2, heights 1 and
    0.5) elsewhere (seed-major: ``--max-runs`` stops with every cell at about as many seeds).
    Writes ``tracer_3d_full_runs.csv``, ``tracer_3d_full.csv`` (height_m, formation, runs,
    success_rate, err_h_mean_m, err_v_mean_m, ...) and the top and side views of seed 0
    (``plots/tracer_3d_full_h1.00.png``, ``..._h0.50.png``).
``robot_loss``
    Robot loss (beyond the thesis): in the real-trial tunnel a robot (a corner, the centre or
    two of the rectangle of five; a side or the centre of the line of three) is silenced
    during tracing, with ``loss_cycles`` 2, and with the thesis's stale-edge rule only
    (``_thesis``); 30 seeds (quick 2). Writes ``robot_loss_runs.csv`` and ``robot_loss.csv``
    (scenario, runs, success_rate, time_to_drop_cycles_max, alpha_mean_pct, eps_mean_m,
    failed).
``all``
    Everything above but ``offset_sweep``, ``tracer_3d_full`` and ``robot_loss``.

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
#: the Webots-style replicas of the Table 18.1 missions, and the output prefixes of both
TABLE18_WEBOTS_MISSIONS = {f: f'{m}_webots' for f, m in TABLE18_MISSIONS.items()}
TABLE18_OUTPUTS = (('table18_1', TABLE18_MISSIONS, 'tracer_table18_1'),
                   ('table18_1_webots', TABLE18_WEBOTS_MISSIONS, 'tracer_table18_1_webots'))
TABLE18_COLUMNS = ('formation', 'start', 'runs', 'failed', 'success_rate', 'alpha_mean_pct',
                   'alpha_sd_pct', 'eps_mean_m', 'eps_sd_m')
#: Table 20.1: source heights (m) and mode -> mission file
TABLE20_HEIGHTS = (0.10, 0.15, 0.20, 0.25, 0.30)
TABLE20_MISSIONS = {'2d': 'table20_1_2d', '3d': 'table20_1_3d'}

#: the method comparison: method -> (mission file, overrides)
#: (the tunnel replica's Table 18.1 missions: the baselines' tunnel, so every method of the
#: comparison runs in the same scenario with the same sensors)
FORMATION_METHODS = {'formation_rectangle5': 'table18_1_rectangle5_webots',
                     'formation_inverted_v5': 'table18_1_inverted_v5_webots',
                     'formation_line3': 'table18_1_line3_webots',
                     'formation_inverted_v3': 'table18_1_inverted_v3_webots'}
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
THESIS_FILTERS = {'robots.auv.params.follower.estimator': 'thesis',
                  'robots.auv.params.follower.leader_timeout': 0.0}
COMPENSATED = {**THESIS_FILTERS, 'robots.auv.params.follower.own_motion_compensation': True}
#: estimator variants of the lawnmower rows: label prefix -> overrides
FOLLOWER_ESTIMATORS = {'full': {}, 'full_thesis': THESIS_FILTERS,
                       'full_thesis_compensated': COMPENSATED}
LOSS = 'world.overrides.acoustic_loss_probability'
#: bursty (Gilbert-Elliott) loss: paths bad 20 % of the time, in bursts of 10 s on average
BURST_LOSS_MEAN = 0.2
BURST_LOSS = {'world.overrides.acoustic.burst_loss_probability': BURST_LOSS_MEAN,
              'world.overrides.acoustic.burst_mean_duration': 10.0}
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
    # (24.12) read literally, v = |u| m/s (tracer_marine.yaml has 0.5 m/s per unit urge)
    'part_v_speed_gain_1': {'robots.leader_a.params.tracer.speed_gain': 1.0,
                            'robots.leader_b.params.tracer.speed_gain': 1.0},
}
#: Part V figures of start a (Figs 25.4-25.6) and the contraction summary of every start
PART_V_FIGURE_START = 'a'
#: 26.2: the variable-depth follower (start a), its row of follower.csv and Fig 26.2
PART_V_DEPTH = ('part_v_variable_depth', 'marine_variable_depth')
#: m from the hose at which the leaders' separation is reported (the final approach of 25.2)
PART_V_APPROACH = (40.0, 20.0, 10.0)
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
def table18_cells(seeds: Sequence[int], extra: Optional[Mapping[str, Any]] = None,
                  missions: Optional[Mapping[str, str]] = None, prefix: str = 'table18_1'
                  ) -> List[Cell]:
    """Return the Table 18.1 cells: formation x start recipe (default: the real-trial missions)."""
    missions = TABLE18_MISSIONS if missions is None else missions
    return [Cell(f'{prefix}/{formation}/{start}', mission,
                 {'start.recipe': start, **(extra or {})}, tuple(seeds),
                 {'formation': formation, 'start': start})
            for formation, mission in missions.items() for start in TABLE18_STARTS]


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
    """Return the Part III rows: scenario label and loss rate as labels.

    Quick: only the rows of the link targets (loss 0.2 and 0.3, outliers, outlier burst,
    bursty loss), default estimator. ``loss_rate`` of the bursty rows is their mean loss.
    """
    keep = (FIGURE_SEED,)
    seeds = tuple(seeds)
    estimators = ('full',) if quick else tuple(FOLLOWER_ESTIMATORS)
    losses = (0.2, 0.3) if quick else FOLLOWER_LOSSES
    cells = []
    for label in estimators:
        extra = FOLLOWER_ESTIMATORS[label]
        for loss in losses:
            figure = (label, loss) in (('full', 0.0), ('full', 0.2))
            cells.append(Cell(f'follower/{label}/loss{loss:.2f}', 'lawnmower_full',
                              {**extra, LOSS: float(loss)}, seeds,
                              {'row': label, 'loss_rate': float(loss)},
                              keep if figure else ()))
    for label in estimators:
        extra = FOLLOWER_ESTIMATORS[label]
        cells.append(Cell(f'follower/{label}_outliers', 'lawnmower_full',
                          {**extra, 'world.overrides.outlier_probability': 0.05}, seeds,
                          {'row': f'{label}_outliers', 'loss_rate': 0.0}))
        cells.append(Cell(f'follower/{label}_outlier_burst', 'lawnmower_full',
                          {**extra, **BURST}, seeds,
                          {'row': f'{label}_outlier_burst', 'loss_rate': 0.0}))
        cells.append(Cell(f'follower/{label}_burst_loss', 'lawnmower_full',
                          {**extra, **BURST_LOSS}, seeds,
                          {'row': f'{label}_burst_loss', 'loss_rate': BURST_LOSS_MEAN}))
    if not quick:
        cells.append(Cell('follower/sideways', 'sideways', {}, seeds,
                          {'row': 'sideways', 'loss_rate': 0.0}, keep))
        cells.append(Cell('follower/unicycle', 'lawnmower_simple', {}, seeds,
                          {'row': 'unicycle', 'loss_rate': 0.0}, keep))
    return cells


def part_v_cells(seeds: Sequence[int] = (FIGURE_SEED,),
                 variants: Sequence[str] = tuple(PART_V_VARIANTS)) -> List[Cell]:
    """Return the Part V cells: variant x start (marine_triangle_a|b|c)."""
    cells = [Cell(f'part_v/{variant}/{start}', mission, dict(PART_V_VARIANTS[variant]),
                  tuple(seeds), {'row': variant, 'loss_rate': 0.0, 'start': start},
                  tuple(seeds))
             for variant in variants for start, mission in PART_V_MISSIONS.items()]
    row, mission = PART_V_DEPTH
    cells.append(Cell(f'part_v/{row}/{PART_V_FIGURE_START}', mission, {}, tuple(seeds),
                      {'row': row, 'loss_rate': 0.0, 'start': PART_V_FIGURE_START},
                      tuple(seeds)))
    return cells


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
    seeds = range(args.runs or (5 if args.quick else 30))
    for prefix, missions, name in TABLE18_OUTPUTS:
        cells = table18_cells(seeds, args.overrides, missions, prefix)
        rows = _sweep(cells, out / f'{name}_runs.csv', args)
        table = table18_rows(rows)
        write_table(out / f'{name}.csv', table, TABLE18_COLUMNS)
        print(f'[experiments] {name}.csv', flush=True)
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
    if args.only:
        cells = [c for c in cells if c.labels['row'] in args.only]
    if args.overrides:
        cells = [Cell(c.cell, c.mission, {**c.overrides, **args.overrides}, c.seeds, c.labels,
                      c.keep_tracks) for c in cells]
    rows = _sweep(cells, path, args)
    table = _follower_table(args.out)
    figures = {name: tracks_path(path, f'{cell}/s{FIGURE_SEED}') for name, cell in (
        ('full', 'follower/full/loss0.00'), ('full_loss', 'follower/full/loss0.20'),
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
    contraction = {}
    for variant in variants:
        runs = [tracks_path(path, f'part_v/{variant}/{start}/s{FIGURE_SEED}')
                for start in PART_V_MISSIONS]
        written = plots.part_v_plot(args.out / 'plots' / f'fig25_3_{variant}.png', variant,
                                    runs, [r for r in rows if r.get('row') == variant])
        if written:
            print(f'  {written}')
        contraction[variant] = {start: part_v_contraction(run)
                                for start, run in zip(PART_V_MISSIONS, runs) if run.exists()}
    for written in part_v_figures(args.out / 'plots', tracks_path(
            path, f'part_v/part_v/{PART_V_FIGURE_START}/s{FIGURE_SEED}'), contraction):
        print(f'  {written}')
    depth = tracks_path(path, f'part_v/{PART_V_DEPTH[0]}/{PART_V_FIGURE_START}/s{FIGURE_SEED}')
    if depth.exists():
        print(f"  {part_v_depth_figure(args.out / 'plots' / 'fig26_2_variable_depth.png', depth)}")
    _show([r for r in table if str(r['scenario']).startswith('part_v')])
    for variant, starts in contraction.items():
        for start, c in starts.items():
            numbers = [f'{k}={_fmt(v)}' for k, v in c.items() if not isinstance(v, list)]
            print(f'  {variant}/{start}: ' + ', '.join(numbers))


def part_v_contraction(tracks: pathlib.Path) -> Dict[str, Any]:
    """Return how the leaders of one Part V run scale with the distance to the hose (25.2).

    From its tracks file: the leaders' separation (m) when their midpoint is
    :data:`PART_V_APPROACH` m down-flow of the hose, its largest value and the time and
    distance where it peaks, the smallest within 30 m of the hose, the final value, and
    leader A's s_cw over the same points; plus the series (distance, separation) for plots.
    """
    from plume_bringup.sweep import load_tracks
    run = load_tracks(tracks)
    roles = run['meta']['roles']
    leaders = sorted(n for n, role in roles.items() if role == 'marine_leader')
    a, b = (np.asarray(run['tracks'][n], float) for n in leaders)
    t = a[:, 0]
    bx, by = np.interp(t, b[:, 0], b[:, 1]), np.interp(t, b[:, 0], b[:, 2])
    sep = np.hypot(a[:, 1] - bx, a[:, 2] - by)
    source = np.asarray(run['source'], float)
    up = -np.asarray(run['meta']['world'].get('overrides', {}).get('flow', {}).get(
        'velocity', [-1.0, 0.0, 0.0]), float)[:2]
    up = up / max(float(np.linalg.norm(up)), 1e-9)
    mid = np.column_stack([(a[:, 1] + bx) / 2, (a[:, 2] + by) / 2])
    dist = (source[:2] - mid) @ up                           # m down-flow of the hose
    status = np.asarray(run['tracer'][leaders[0]], float)
    scw = np.interp(t, status[:, 0], status[:, 2])
    out: Dict[str, Any] = {'sep_start_m': float(sep[0]), 'sep_max_m': float(np.max(sep)),
                           't_sep_max_s': float(t[int(np.argmax(sep))]),
                           'dist_sep_max_m': float(dist[int(np.argmax(sep))]),
                           'scw_max': float(np.max(scw))}
    for d in PART_V_APPROACH:
        i = int(np.argmax(dist <= d)) if np.any(dist <= d) else len(t) - 1
        out[f'sep_at_{d:.0f}m'] = float(sep[i])
        out[f'scw_at_{d:.0f}m'] = float(scw[i])
    near = dist <= 30.0
    out['sep_min_last_30m'] = float(np.min(sep[near])) if near.any() else math.nan
    out['sep_final_m'] = float(sep[-1])
    out['scw_final'] = float(scw[-1])
    out['series'] = [dist.tolist(), sep.tolist(), scw.tolist(), t.tolist()]
    return out


def part_v_depth_figure(path: pathlib.Path, tracks: pathlib.Path) -> pathlib.Path:
    """Fig 26.2-like: the variable-depth follower's depth, s_v, readings and target range.

    Writes the PNG and a JSON of its numbers next to it (depth range, s_v range, the
    follower's and the leaders' mean readings).
    """
    import json
    from plume_bringup import plots
    from plume_bringup.sweep import load_tracks
    run = load_tracks(tracks)
    roles = run['meta']['roles']
    leaders = sorted(n for n, role in roles.items() if role == 'marine_leader')
    follower = next(n for n, role in roles.items() if role == 'follower')
    auv = np.asarray(run['tracks'][follower], float)
    status = np.asarray(run['follower'][follower], float)
    plt = plots._pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    axes[0].plot(auv[:, 0], -auv[:, 3], color='green', lw=1, label=f'{follower} depth')
    numbers: Dict[str, Any] = {'depth_min_m': float(np.min(-auv[:, 3])),
                               'depth_max_m': float(np.max(-auv[:, 3]))}
    for name in leaders:
        tracer = np.asarray(run['tracer'][name], float)
        axes[0].plot(tracer[:, 0], 0.5 * tracer[:, 3], lw=0.8, ls='--',
                     label=f's_v D from {name} (D = 0.5 m)')
        axes[1].plot(tracer[:, 0], tracer[:, 7], lw=0.8, label=f'{name} (surface)')
        numbers[f'{name}_s_v_range'] = [float(np.min(tracer[:, 3])),
                                        float(np.max(tracer[:, 3]))]
        numbers[f'{name}_reading_mean'] = float(np.nanmean(tracer[:, 7]))
    axes[1].plot(status[:, 0], status[:, 8], color='green', lw=1, label=f'{follower} (relayed)')
    numbers['follower_reading_mean'] = float(np.nanmean(status[:, 8]))
    axes[2].plot(status[:, 0], status[:, 7], color='green', lw=1)
    axes[0].invert_yaxis()
    axes[0].set_ylabel('depth [m]')
    axes[1].set_ylabel('max-filtered freshness [ppt]')
    axes[2].set_ylabel('target range d_f (26.2) [m]')
    axes[2].set_xlabel('t [s]')
    axes[0].set_title('26.2 variable depth (headless, start a): depth reference s_v D from the '
                      'leaders\' replies', fontsize=9)
    for ax in axes[:2]:
        ax.legend(fontsize=7, loc='upper left')
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    path.with_suffix('.json').write_text(json.dumps(numbers, indent=1))
    return path


def _part_v_signals(tracks: pathlib.Path) -> Dict[str, Any]:
    """Return a headless Part V run's tracks as the signals of the thesis-figure plots."""
    from plume_bringup.sweep import load_tracks
    run = load_tracks(tracks)
    odom = {n: {'t': tr[:, 0], 'x': tr[:, 1], 'y': tr[:, 2], 'z': tr[:, 3], 'yaw': tr[:, 4]}
            for n, tr in run['tracks'].items()}
    status = {n: {'t': s[:, 0], 'max_filtered_odour': s[:, 7], 'crosswind_scale': s[:, 2]}
              for n, s in run['tracer'].items()}
    follower = {n: {'t': s[:, 0], 'max_filtered_odour': s[:, 8], 'desired_range': s[:, 7]}
                for n, s in run['follower'].items()}
    return {'odom': odom, 'status': status, 'follower': follower,
            'roles': run['meta']['roles'], 'source': run['source'], 'meta': run['meta']}


def part_v_figures(out: pathlib.Path, tracks: pathlib.Path,
                   contraction: Mapping[str, Mapping[str, Mapping[str, Any]]]
                   ) -> List[pathlib.Path]:
    """Figs 25.4-25.6 of start a (headless, seed 1) and the leaders' contraction (25.2).

    Writes ``fig25_4_part_v.png`` (max-filtered readings), ``fig25_5_part_v.png`` and
    ``fig25_6_part_v.png`` (actual speed and heading of the leaders and of the follower),
    ``fig25_3_contraction.png`` (separation and s_cw against the distance to the hose, every
    start and variant) and ``fig25_3_contraction.json`` (the numbers, without the series).
    """
    import json
    from plume_bringup import plots
    written: List[pathlib.Path] = []
    out = pathlib.Path(out)
    if tracks.exists():
        signals = _part_v_signals(tracks)
        leaders = sorted(n for n, r in signals['roles'].items() if r == 'marine_leader')
        follower = [n for n, r in signals['roles'].items() if r == 'follower']
        numbers = {'25.4': plots.fig_marine_odour(signals, out / 'fig25_4_part_v.png'),
                   '25.5': plots.fig_speed_heading(
                       signals, out / 'fig25_5_part_v.png', leaders,
                       'Fig 25.5-like (headless, start a): leaders\' actual speed and heading'),
                   '25.6': plots.fig_speed_heading(
                       signals, out / 'fig25_6_part_v.png', follower,
                       'Fig 25.6-like (headless, start a): follower\' actual speed and heading')}
        written += [out / f'fig25_{k}_part_v.png' for k in (4, 5, 6)]
        (out / 'fig25_4_6_part_v.json').write_text(json.dumps(numbers, indent=1, default=float))
        written.append(out / 'fig25_4_6_part_v.json')
    if any(contraction.values()):
        plt = plots._pyplot()
        fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        styles = dict(zip(PART_V_VARIANTS, ('-', '--', ':', '-.')))
        colours = dict(zip(PART_V_MISSIONS, ('tab:red', 'tab:blue', 'tab:green')))
        for variant, starts in contraction.items():
            for start, c in starts.items():
                dist, sep, scw, _ = c['series']
                kw = dict(ls=styles.get(variant, '-'), color=colours.get(start), lw=0.9)
                axes[0].plot(dist, sep, label=f'{variant} {start}', **kw)
                axes[1].plot(dist, scw, **kw)
        axes[0].set_ylabel('leader separation [m]')
        axes[1].set_ylabel('s_cw (leader A)')
        axes[1].set_xlabel('distance of the leaders\' midpoint down-flow of the hose [m]')
        axes[1].invert_xaxis()
        axes[0].legend(fontsize=6, ncol=2)
        axes[0].set_title('Part V: formation span on the way to the hose (25.2: contracts '
                          'on the final approach)', fontsize=9)
        for ax in axes:
            ax.grid(alpha=0.3)
        fig.tight_layout()
        out.mkdir(parents=True, exist_ok=True)
        fig.savefig(out / 'fig25_3_contraction.png', dpi=120)
        plt.close(fig)
        summary = {v: {s: {k: x for k, x in c.items() if k != 'series'} for s, c in st.items()}
                   for v, st in contraction.items()}
        (out / 'fig25_3_contraction.json').write_text(json.dumps(summary, indent=1))
        written += [out / 'fig25_3_contraction.png', out / 'fig25_3_contraction.json']
    return written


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


# ----------------------------------------------------------------------------- starts anywhere
#: the start-offset sweep with and without the mission supervisor (beyond the thesis): the
#: rectangle of five of ``supervisor_offplume5`` as a crosswind line ``OFFSET_SWEEP_SPACING``
#: m apart (1.5 m right still fits the 3.5 m tunnel; the source is 1.6 m from the left wall,
#: so the left side stops at 1.25 m), ``off`` = the thesis's tracer (parked until odour, then
#: tracing), same seeds and starts
OFFSET_SWEEP_MISSION = 'supervisor_offplume5'
OFFSET_SWEEP_OFFSETS = {'right': (0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5),
                        'left': (0.25, 0.5, 0.75, 1.0, 1.25)}
OFFSET_SWEEP_SPACING = 0.15
OFFSET_SWEEP_X = 2.0
OFFSET_SWEEP_COLUMNS = ('offset_m', 'side', 'supervisor', 'runs', 'success_rate',
                        'alpha_mean_pct', 'eps_mean_m')


def offset_sweep_cells(seeds: Sequence[int], offsets: Optional[Mapping[str, Sequence[float]]]
                       = None, extra: Optional[Mapping[str, Any]] = None) -> List[Cell]:
    """Return the start-offset cells: side x offset x supervisor (on, off), same seeds."""
    cells = []
    for side, values in (offsets or OFFSET_SWEEP_OFFSETS).items():
        for offset in values:
            for supervisor in ('on', 'off'):
                cells.append(Cell(
                    f'offset_sweep/{side}/{offset:.2f}/{supervisor}', OFFSET_SWEEP_MISSION,
                    {'start': {'recipe': side, 'offset': float(offset), 'x': OFFSET_SWEEP_X,
                               'spacing': OFFSET_SWEEP_SPACING},
                     'robots.*.params.tracer.supervisor': supervisor, **(extra or {})},
                    tuple(seeds), {'offset_m': float(offset), 'side': side,
                                   'supervisor': supervisor}))
    return cells


def do_offset_sweep(args) -> None:
    """The start-offset sweep with the supervisor on and off: ``offset_sweep.csv``."""
    seeds = range(args.runs or (2 if args.quick else 10))
    offsets = ({'right': (0.0, 0.5, 1.0, 1.5), 'left': (0.5, 1.0)} if args.quick
               else OFFSET_SWEEP_OFFSETS)
    cells = offset_sweep_cells(seeds, offsets, args.overrides)
    path = args.out / 'offset_sweep_runs.csv'
    _sweep(cells, path, args)
    rows = latest_rows(path)
    table = []
    for cell in cells:
        summary = tracer_summary([rows[r] for r in cell.run_ids() if r in rows])
        table.append({**cell.labels, **{k: summary[k] for k in OFFSET_SWEEP_COLUMNS[3:]}})
    write_table(args.out / 'offset_sweep.csv', table, OFFSET_SWEEP_COLUMNS)
    print('[experiments] offset_sweep.csv', flush=True)
    _show(table)


# ----------------------------------------------------------------------------- full 3D
#: full-3D tracing with several flyers (beyond the thesis; 20.2: with one flyer "there can be
#: no lateral adjustments when the plume does not reach ground level"): formation -> mission,
#: the thesis's line of three plus one flyer and five flyers with vertical centring, the same
#: scenario, start (10 m downwind, 0.5 m off-axis, drawn per seed) and seeds
TRACER3D_FULL_MISSIONS = {'single_flyer': 'table20_1_3d',
                          'square5_flyers': 'tracer3d_full_square5'}
#: source heights (m), in run order: the headline height first
TRACER3D_FULL_HEIGHTS = (1.0, 0.5, 0.25, 0.0, 0.75)
#: seeds per cell at these heights (the headline 1 m; 0.75 m a cheap extra), ``--runs``
#: (default 30) at the others
TRACER3D_FULL_RUNS = {1.0: 100, 0.75: 10}
TRACER3D_FULL_COLUMNS = ('height_m', 'formation', 'runs', 'success_rate', 'err_h_mean_m',
                         'err_v_mean_m', 'success_3d_rate', 'failed', 'eps_mean_m',
                         'flyer_z_mean_m')
#: m, the largest err_v of a 3D success (as success_radius bounds the crosswind error)
TRACER3D_FULL_VERTICAL_TOLERANCE = 0.25


def tracer_3d_full_cells(runs: int, heights: Sequence[float] = TRACER3D_FULL_HEIGHTS,
                         extra: Optional[Mapping[str, Any]] = None,
                         headline: Optional[Mapping[float, int]] = None) -> List[Cell]:
    """Return the full-3D cells: source height x formation, the same seeds per height."""
    headline = TRACER3D_FULL_RUNS if headline is None else headline
    cells = []
    for height in heights:
        seeds = tuple(range(headline.get(float(height), runs)))
        for formation, mission in TRACER3D_FULL_MISSIONS.items():
            cells.append(Cell(f'tracer_3d_full/h{height:.2f}/{formation}', mission,
                              {'world.overrides.source_height': float(height), **(extra or {})},
                              seeds, {'height_m': float(height), 'formation': formation},
                              keep_tracks=(0,) if height in (0.5, 1.0) else ()))
    return cells


def tracer_3d_full_rows(rows: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Return ``tracer_3d_full.csv``: per height and formation success and final 3D errors.

    ``err_h_mean_m``: mean over the runs of the formation centroid's horizontal distance to
    the source at the end (``final_distance_m``: where the centroid reaches x_s - 0.1 m, else
    at the timeout); ``err_v_mean_m``: mean |mean flyer height - source height| there
    (``err_v_m``); ``success_rate`` the thesis's (18.2.2, horizontal) success and
    ``success_3d_rate`` that and ``err_v_m`` <= TRACER3D_FULL_VERTICAL_TOLERANCE.
    """
    out = []
    for height in sorted({_float(r['height_m']) for r in rows}):
        for formation in TRACER3D_FULL_MISSIONS:
            cell = [r for r in rows if abs(_float(r['height_m']) - height) < 1e-9
                    and r.get('formation') == formation]
            if not cell:
                continue
            s = tracer_summary(cell)
            good = _ok(cell)

            def mean(key):
                v = np.array([_float(r.get(key)) for r in good], float)
                return float(np.nanmean(v)) if np.isfinite(v).any() else math.nan
            ok3d = [_flag(r.get('success')) and _float(r.get('err_v_m'))
                    <= TRACER3D_FULL_VERTICAL_TOLERANCE for r in good]
            out.append({'height_m': height, 'formation': formation, 'runs': s['runs'],
                        'success_rate': s['success_rate'],
                        'err_h_mean_m': mean('final_distance_m'),
                        'err_v_mean_m': mean('err_v_m'),
                        'success_3d_rate': float(np.mean(ok3d)) if good else math.nan,
                        'failed': s['failed'], 'eps_mean_m': mean('eps_m'),
                        'flyer_z_mean_m': mean('flyer_z_m')})
    return out


def do_tracer_3d_full(args) -> None:
    """Full-3D tracing with several flyers: ``tracer_3d_full.csv`` (module docstring)."""
    if args.quick:
        cells = tracer_3d_full_cells(args.runs or 2, (1.0, 0.5), args.overrides, {})
    else:
        cells = tracer_3d_full_cells(args.runs or 30, extra=args.overrides)
    path = args.out / 'tracer_3d_full_runs.csv'
    rows = _sweep(cells, path, args)
    table = tracer_3d_full_rows(rows)
    write_table(args.out / 'tracer_3d_full.csv', table, TRACER3D_FULL_COLUMNS)
    print('[experiments] tracer_3d_full.csv', flush=True)
    _show(table)
    from plume_bringup import plots
    for seed_height in (1.0, 0.5):
        runs = {f: tracks_path(path, f'tracer_3d_full/h{seed_height:.2f}/{f}/s0')
                for f in TRACER3D_FULL_MISSIONS}
        if all(p.exists() for p in runs.values()):
            written = plots.tracer_3d_views(
                args.out / 'plots' / f'tracer_3d_full_h{seed_height:.2f}.png', runs,
                seed_height)
            print(f'  {written}')


# ----------------------------------------------------------------------------- robot loss
#: robot loss (beyond the thesis): scenario -> (mission, overrides). A robot is silenced by a
#: mission event in the real-trial tunnel (``table18_1_*``, start recipe 'right' drawn per
#: seed) during tracing; with ``loss_cycles`` 2 its team mates drop it and re-form
#: (``Formation.without``); ``_thesis`` keeps only the stale-edge rule of 17.2.3 (the silent
#: robot stays in the formation, its edges drop)
ROBOT_LOSS_CYCLES = {'robots.*.params.tracer.loss_cycles': 2}
ROBOT_LOSS_SCENARIOS = {
    'rectangle5_corner': ('table18_1_rectangle5', {
        'events': [{'t': 60.0, 'silence': 'k5'}], **ROBOT_LOSS_CYCLES}),
    'rectangle5_centre': ('table18_1_rectangle5', {
        'events': [{'t': 60.0, 'silence': 'k3'}], **ROBOT_LOSS_CYCLES}),
    'rectangle5_two': ('table18_1_rectangle5', {
        'events': [{'t': 50.0, 'silence': 'k5'}, {'t': 90.0, 'silence': 'k2'}],
        **ROBOT_LOSS_CYCLES}),
    'line3_side': ('table18_1_line3', {
        'events': [{'t': 60.0, 'silence': 'k1'}], **ROBOT_LOSS_CYCLES}),
    'line3_centre': ('table18_1_line3', {
        'events': [{'t': 60.0, 'silence': 'k2'}], **ROBOT_LOSS_CYCLES}),
    'rectangle5_corner_thesis': ('table18_1_rectangle5', {
        'events': [{'t': 60.0, 'silence': 'k5'}], 'robots.*.params.tracer.loss_cycles': 0}),
}
ROBOT_LOSS_COLUMNS = ('scenario', 'runs', 'success_rate', 'time_to_drop_cycles_max',
                      'dropped_rate', 'alpha_mean_pct', 'eps_mean_m', 'failed')


def robot_loss_cells(seeds: Sequence[int], extra: Optional[Mapping[str, Any]] = None
                     ) -> List[Cell]:
    """Return the robot-loss cells (:data:`ROBOT_LOSS_SCENARIOS`), the same seeds each."""
    return [Cell(f'robot_loss/{name}', mission, {**overrides, **(extra or {})}, tuple(seeds),
                 {'loss_scenario': name})
            for name, (mission, overrides) in ROBOT_LOSS_SCENARIOS.items()]


def robot_loss_rows(cells: Sequence[Cell], rows: Mapping[str, Mapping[str, Any]]
                    ) -> List[Dict[str, Any]]:
    """Return ``robot_loss.csv``: per scenario success and the slowest drop of a robot.

    ``time_to_drop_cycles_max``: over the runs and every (silenced robot, team mate) pair
    that was dropped, the control cycle at or after the silence at which the team mate
    dropped it (:func:`plume_bringup.runner.drop_delays`); ``dropped_rate``: the fraction of
    runs in which every team mate dropped every silenced robot. Both empty (NaN) where the
    tracers keep the thesis's rule, which never drops a robot.
    """
    table = []
    for cell in cells:
        cell_rows = [rows[r] for r in cell.run_ids() if r in rows]
        summary = tracer_summary(cell_rows)
        good = _ok(cell_rows)
        drops = np.array([_float(r.get('drop_cycles_max')) for r in good], float)
        dropped = [_flag(r.get('dropped_all')) for r in good
                   if str(r.get('dropped_all', '')) not in ('', 'None', 'nan')]
        table.append({'scenario': cell.labels['loss_scenario'], 'runs': summary['runs'],
                      'success_rate': summary['success_rate'],
                      'time_to_drop_cycles_max': (float(np.nanmax(drops))
                                                  if np.isfinite(drops).any() else math.nan),
                      'dropped_rate': float(np.mean(dropped)) if dropped else math.nan,
                      'alpha_mean_pct': summary['alpha_mean_pct'],
                      'eps_mean_m': summary['eps_mean_m'], 'failed': summary['failed']})
    return table


def do_robot_loss(args) -> None:
    """Robot loss in the real-trial tunnel: ``robot_loss.csv`` (module docstring)."""
    cells = robot_loss_cells(range(args.runs or (2 if args.quick else 30)), args.overrides)
    path = args.out / 'robot_loss_runs.csv'
    _sweep(cells, path, args)
    table = robot_loss_rows(cells, latest_rows(path))
    write_table(args.out / 'robot_loss.csv', table, ROBOT_LOSS_COLUMNS)
    print('[experiments] robot_loss.csv', flush=True)
    _show(table)


COMMANDS = ('table18_1', 'table20_1', 'scenarios', 'follower', 'part_v', 'eval', 'compare',
            'offset', 'table20', 'offset_sweep', 'tracer_3d_full', 'robot_loss', 'all')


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
    parser.add_argument('--only', action='append', default=[], metavar='ROW',
                        help='follower: run only the rows of this scenario label (e.g. full, '
                             'sideways), repeatable; the table keeps every row measured')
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
             'table20': lambda a: do_eval(a, ['table20']),
             'offset_sweep': do_offset_sweep, 'tracer_3d_full': do_tracer_3d_full,
             'robot_loss': do_robot_loss}
    for name in what:
        print(f'[experiments] {name}', flush=True)
        steps[name](args)
    return 0


if __name__ == '__main__':
    sys.exit(main())

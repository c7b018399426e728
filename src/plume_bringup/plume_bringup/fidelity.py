"""Every thesis figure and table beside ours, one command: ``python -m plume_bringup.fidelity``.

The catalogue ``config/fidelity.yaml`` lists each thesis figure and table (Figs 12.1-25.6,
Tables 18.1 and 20.1, the figure-less Sections 19.1, 19.2 and 26.2): the missions, the command
that makes our counterpart, our plot or table, the thesis's numbers or description, and the
comparison that measures the verdict (:data:`CHECKS`). Commands:

* ``python -m plume_bringup.fidelity`` prints the page (``results/FIDELITY.md``) to stdout;
* ``--write`` writes it;
* ``--run [--only PRODUCER ...]`` first makes the figures the catalogue's producers draw
  from graph runs: each run is ``plume-launch MISSION --seed 1 [--set ...]`` recorded into
  ``--bag-dir`` (default ``bags/fidelity``; a recorded run of the same mission and overrides
  found there is reused unless ``--fresh``), read back from its bag
  (:func:`plume_bringup.plots.read_signals`) and drawn into
  ``results/plots/fig<chapter>_<n>_<what>.png`` with the numbers the page compares in a
  JSON next to it.

Our numbers are read from those JSON files and from the committed result CSVs, so the page
follows the results. A row whose output or data file does not exist is shown as missing with
what is pending; a verdict is only given where a check measured it.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import math
import pathlib
import re
import shutil
import subprocess
import sys
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import yaml

from plume_bringup.mission import config_root

ROOT = config_root().parent        # the workspace: config/, results/
CATALOGUE = ROOT / 'config' / 'fidelity.yaml'
PAGE = ROOT / 'results' / 'FIDELITY.md'
PLOTS = ROOT / 'results' / 'plots'

# The thesis figures and tables the page must cover, in the thesis's order. 19.2 and 19.3
# stand for Sections 19.1 (plume finding) and 19.2 (source declaration), 26.2 for Section
# 26.2 (variable depth): the thesis describes them without a figure.
REQUIRED_IDS = ('12.1', '12.2', '13.1', '18.3', '18.4', '18.5', '18.6', '18.7', '18.8',
                '18.9', '18.10', '18.11', '18.12', '18.13', '18.14', 'T18.1', '19.1', '19.2',
                '19.3', '20.1', '20.2', '20.3', 'T20.1', '25.3', '25.4', '25.5', '25.6',
                '26.2')
ENTRY_KEYS = {'id', 'thesis', 'what', 'missions', 'command', 'outputs', 'data', 'check',
              'thesis_says', 'requires', 'pending', 'note'}

SETS_FILE = 'fidelity_sets.json'   # in a run directory: the --set overrides of its launch
Verdict = Tuple[str, str]          # (our numbers, verdict)


class CatalogueError(ValueError):
    """The fidelity catalogue is malformed (unknown id, missing id, unknown check)."""


# ----------------------------------------------------------------------------- catalogue
def load_catalogue(path: pathlib.Path = CATALOGUE) -> Dict[str, Any]:
    """Read and validate the catalogue; return ``{'seed', 'producers', 'entries'}``.

    Raises
    ------
    CatalogueError
        An entry has an id outside :data:`REQUIRED_IDS` or twice, a required id has no
        entry, an entry has an unknown key or check, or a producer is not in
        :data:`PRODUCERS`.
    """
    doc = (yaml.safe_load(pathlib.Path(path).read_text()) or {}).get('fidelity') or {}
    return validate(doc)


def validate(doc: Mapping[str, Any]) -> Dict[str, Any]:
    """Validate a parsed catalogue (the ``fidelity`` mapping); return it normalised."""
    entries = list(doc.get('entries') or [])
    seen: Dict[str, Mapping[str, Any]] = {}
    for entry in entries:
        key = str(entry.get('id'))
        if key not in REQUIRED_IDS:
            raise CatalogueError(f'unknown figure or table id {key!r} (known: '
                                 f'{", ".join(REQUIRED_IDS)})')
        if key in seen:
            raise CatalogueError(f'figure or table {key!r} listed twice')
        extra = set(entry) - ENTRY_KEYS
        if extra:
            raise CatalogueError(f'{key}: unknown keys {sorted(extra)}')
        check = entry.get('check', 'none')
        if check != 'none' and check not in CHECKS:
            raise CatalogueError(f'{key}: unknown check {check!r}')
        seen[key] = entry
    missing = [k for k in REQUIRED_IDS if k not in seen]
    if missing:
        raise CatalogueError(f'no entry for {", ".join(missing)}')
    producers = dict(doc.get('producers') or {})
    unknown = sorted(set(producers) - set(PRODUCERS))
    if unknown:
        raise CatalogueError(f'unknown producers {unknown} (known: {sorted(PRODUCERS)})')
    return {'seed': int(doc.get('seed', 1)), 'producers': producers,
            'entries': [dict(seen[k], id=k) for k in REQUIRED_IDS]}


# ----------------------------------------------------------------------------- data
def _read_csv(path: pathlib.Path) -> List[Dict[str, str]]:
    with open(path, newline='') as handle:
        return list(csv.DictReader(handle))


def load_data(entry: Mapping[str, Any], root: pathlib.Path = ROOT) -> Dict[str, Any]:
    """Return the entry's data files that exist: path -> CSV rows or the JSON's numbers."""
    out: Dict[str, Any] = {}
    for name in entry.get('data') or []:
        path = root / name
        if not path.exists():
            continue
        if path.suffix == '.csv':
            out[name] = _read_csv(path)
        else:
            doc = json.loads(path.read_text())
            out[name] = doc.get('numbers', doc) if isinstance(doc, dict) else doc
    return out


def _f(value, default=math.nan) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return default


def _rows(data: Mapping[str, Any], name: str) -> List[Dict[str, str]]:
    return data.get(name) or []


def _json(data: Mapping[str, Any], suffix: str) -> Dict[str, Any]:
    for name, value in data.items():
        if name.endswith(suffix):
            return value
    raise KeyError(suffix)


def _verdict(ok: bool, yes: str, no: str) -> str:
    return f'matches: {yes}' if ok else f'differs, because {no}'


# ----------------------------------------------------------------------------- checks
def _follower_row(data, scenario, loss='0') -> Dict[str, str]:
    for row in _rows(data, 'results/follower.csv'):
        if row.get('scenario') == scenario and _f(row.get('loss_rate'), 0.0) == _f(loss):
            return row
    raise KeyError(scenario)


def check_follower_simple(entry, data) -> Verdict:
    """Fig 12.1: the unicycles on 2 s modem ranges against the continuous-range case."""
    row = _follower_row(data, 'unicycle')
    ours = (f"unicycles on 2 s modem ranges: straight-leg |delta| p95 "
            f"{_f(row['delta_straight_p95_m']):.2f} m, largest |delta| in turns "
            f"{_f(row['delta_turn_max_m']):.1f} m, in formation "
            f"{100 * _f(row['in_formation_fraction']):.0f} %")
    return ours, _verdict(
        _f(row['delta_turn_max_m']) < 1.0, 'only small deviations in the turns (< 1 m)',
        'the continuous noiseless-range case is not reproduced: ours ranges every 2 s, so the '
        'turns cost metres of delta (criterion: < 1 m), not minute deviations')


def check_follower_full(entry, data) -> Verdict:
    """Fig 12.2: |delta| under 4 m in turns, under 1 m straight, epsilon around zero."""
    row = _follower_row(data, 'full')
    turn, straight = _f(row['delta_turn_max_m']), _f(row['delta_straight_p95_m'])
    eps = _f(row['eps_mean_m'])
    ours = (f"|delta| max in turns {turn:.2f} m, straight p95 {straight:.2f} m, epsilon "
            f"mean {eps:+.3f} m")
    ok = turn <= 4.0 and straight < 1.0 and abs(eps) < 0.25
    return ours, _verdict(ok, 'under 4 m in turns, under 1 m straight, epsilon about 0',
                          'one of |delta| <= 4 m in turns, < 1 m straight, |epsilon| < '
                          '0.25 m fails')


def check_follower_sideways(entry, data) -> Verdict:
    """Fig 13.1: numbers only (the thesis's trial gives none)."""
    row = _follower_row(data, 'sideways')
    ours = (f"simulated: straight-leg |delta| p95 {_f(row['delta_straight_p95_m']):.2f} m, "
            f"in formation {100 * _f(row['in_formation_fraction']):.0f} %")
    return ours, 'not compared: the thesis gives no numbers for this real trial'


def check_wide_plume(entry, data) -> Verdict:
    """Fig 18.3: the line widens in the wide plume and reaches the source."""
    n = _json(data, '.json')
    ours = (f"span {n['span_start_m']:.2f} m at the start, {n['span_max_m']:.2f} m at most, "
            f"{n['span_last_third_m']:.2f} m over the last third; alpha "
            f"{n['alpha_pct']:.2f} %, epsilon {n['eps_m']:.3f} m")
    initial = n.get('span_initial_scale_m', 0.0)
    ours += f"; the initial scale's span {initial:.2f} m"
    widens = n['span_max_m'] > 1.1 * max(n['span_start_m'], initial)
    if not n['reached']:
        return ours, 'differs, because the formation does not reach the source'
    return ours, _verdict(widens, 'the formation widens beyond its start and its initial '
                          'scale, and reaches the source',
                          'the formation does not widen with the plume (criterion: span > '
                          "1.1x both the start's and the initial scale's): it only opens to "
                          'its initial scale, then narrows towards the source')


def check_control_outputs(entry, data) -> Verdict:
    """Fig 18.4: parked ~11 s, v about 1 +- 10 %, omega steadier than v."""
    n = _json(data, '.json')
    ours = (f"parked {n['parked_s']:.1f} s; v {n['v_mean']:.2f} +- "
            f"{100 * n['v_rel_sd']:.0f} % (sd); sd omega {n['omega_sd']:.3f} against sd v "
            f"{n['v_sd']:.3f} (both dimensionless)")
    failures = []
    if abs(n['parked_s'] - 11.0) > 3.0:
        failures.append('the parked time is not about 11 s')
    if not 0.85 <= n['v_mean'] <= 1.15 or n['v_rel_sd'] > 0.15:
        failures.append('v is not 1 +- 10-15 %')
    if n['omega_sd'] >= n['v_sd']:
        failures.append('omega is not steadier than v (formation control and range-bearing '
                        'noise drive omega)')
    return ours, _verdict(not failures, 'parked about 11 s, v about 1 +- 10 %, omega '
                          'steadier than v', '; '.join(failures))


def check_wind_kalman(entry, data) -> Verdict:
    """Fig 18.5: the Kalman estimate is much closer to the true direction than z."""
    n = _json(data, '.json')
    ours = (f"rms error against the true direction: z {n['z_rms_deg']:.1f} deg, theta "
            f"{n['theta_rms_deg']:.1f} deg")
    return ours, _verdict(n['theta_rms_deg'] < 0.7 * n['z_rms_deg'],
                          "theta's error is under 70 % of z's",
                          "theta's error is not under 70 % of z's")


def check_odour_intermittency(entry, data) -> Verdict:
    """Fig 18.6: centre above left; both intermittent (raw cv >= 1 or >= 20 % zeros)."""
    n = _json(data, '.json')
    left, centre = n['robots'][0], n['robots'][1]
    a, b = n[left], n[centre]
    ours = (f"mean raw: left {a['raw_mean']:.3g}, centre {b['raw_mean']:.3g}; cv "
            f"{a['raw_cv']:.2f} / {b['raw_cv']:.2f}; zero samples "
            f"{100 * a['raw_zero_fraction']:.0f} % / {100 * b['raw_zero_fraction']:.0f} %")

    def intermittent(x):
        return x['raw_cv'] >= 1.0 or x['raw_zero_fraction'] >= 0.2
    failures = []
    if b['raw_mean'] <= a['raw_mean']:
        failures.append('the centre robot does not read higher')
    if not (intermittent(a) and intermittent(b)):
        failures.append('the readings are not intermittent (criterion: cv >= 1 or >= 20 % '
                        'zero samples): they rise smoothly towards the source')
    return ours, _verdict(not failures, 'the centre reads higher and both are intermittent',
                          '; '.join(failures))


def check_left_mean(entry, data) -> Verdict:
    """Fig 18.7: c_l is the two left robots' mean and steadier than either reading."""
    n = _json(data, '.json')
    cvs = [n[f'{r}_cv'] for r in n['left']]
    ours = (f"c_l against the mean of {', '.join(n['left'])}: median difference "
            f"{100 * n['c_l_rel_diff_median']:.1f} %; cv c_l {n['c_l_cv']:.2f}, the robots "
            + ' / '.join(f'{c:.2f}' for c in cvs))
    ok = n['c_l_rel_diff_median'] < 0.1 and n['c_l_cv'] <= min(cvs)
    return ours, _verdict(ok, 'c_l is their mean and steadier than either',
                          'c_l is not within 10 % of their mean or not steadier than '
                          'both readings')


def check_rectangle_convergence(entry, data) -> Verdict:
    """Fig 18.8: the centroid is on the plume axis within 30 s of the start."""
    n = _json(data, '.json')
    ours = (f"start {n['start_offset_m']:+.2f} m off the axis; centroid within 0.1 m of it "
            f"after {n['centred_after_s']:.0f} s; alpha {n['alpha_pct']:.2f} %, epsilon "
            f"{n['eps_m']:.3f} m")
    if abs(n['start_offset_m']) < 0.1:
        return ours, ('differs, because the mission starts the rectangle in formation on '
                      'the plume axis, not in two clusters on the sides, so convergence is '
                      'not exercised; and the centroid weaves about the axis (alpha '
                      f"{n['alpha_pct']:.1f} %) rather than a nearly straight path")
    failures = []
    if n['centred_after_s'] > 30.0:
        failures.append('the centroid takes longer than 30 s to centre')
    if n['alpha_pct'] >= 1.0:
        failures.append(f"the path is not nearly straight: the robots weave about the axis "
                        f"(alpha {n['alpha_pct']:.1f} %; criterion < 1 %, the largest of "
                        'Table 18.1, as the Webots runs give no number)')
    return ours, _verdict(not failures, 'centred within 30 s on a nearly straight path '
                          '(alpha < 1 %)', '; '.join(failures))


def check_rectangle_graph(entry, data) -> Verdict:
    """Fig 18.9: every node but the centre one ends three edges."""
    n = _json(data, '.json')
    degrees = n['degrees']
    centre = n['centre']
    ours = 'edges per node: ' + ', '.join(f'{r} {d}' for r, d in sorted(degrees.items()))
    ok = all(d == 3 for r, d in degrees.items() if r != centre)
    return ours, _verdict(ok, 'every node but the centre ends three edges',
                          'some outer node does not end three edges')


def check_tunnel_rectangle(entry, data) -> Verdict:
    """Fig 18.10: every start narrows the span towards the source and ends near it."""
    n = _json(data, '.json')
    parts = [f"{k}: span {v['span_start_m']:.2f} -> {v['span_end_m']:.2f} m, epsilon "
             f"{v['eps_m']:.3f} m, alpha {v['alpha_pct']:.2f} %" for k, v in n.items()]
    ok = all(v['span_end_m'] < v['span_start_m'] and v['eps_m'] < 0.1 for v in n.values())
    return '; '.join(parts), _verdict(
        ok, 'each start narrows the formation and ends within 0.1 m (idealised tunnel; the '
        "real trials' spread is Table 18.1's row)",
        'some start does not narrow or ends more than 0.1 m off')


def check_odour_grid(entry, data) -> Verdict:
    """Fig 18.11: extreme variations (raw cv >= 1) and rising readings for every robot."""
    n = _json(data, '.json')
    ours = '; '.join(f"{r}: {v['first_third_mean']:.3g} -> {v['last_third_mean']:.3g}, cv "
                     f"{v['raw_cv']:.2f}" for r, v in sorted(n.items()))
    ok = all(v['raw_cv'] >= 1.0 for v in n.values())
    return ours, _verdict(ok, 'every robot shows extreme variations (cv >= 1)',
                          'some robot reads smoothly (cv < 1)')


def check_wind_estimates(entry, data) -> Verdict:
    """Fig 18.12: noisy estimates (sd >= 3 deg) and one biased unit (mean error > 5 deg)."""
    n = _json(data, '.json')
    ours = '; '.join(f"{r}: {v['error_mean_deg']:+.1f} +- {v['error_sd_deg']:.1f} deg"
                     for r, v in sorted(n.items()))
    noisy = all(v['error_sd_deg'] >= 3.0 for v in n.values())
    biased = sum(abs(v['error_mean_deg']) > 5.0 for v in n.values()) == 1
    return ours, _verdict(noisy and biased, 'noisy estimates and one biased unit',
                          'the estimates are not all noisy (sd >= 3 deg) or not exactly one '
                          'unit is biased (> 5 deg)')


def check_alternatives(entry, data) -> Verdict:
    """Fig 18.14: each alternative formation reaches the source (epsilon < 0.1 m)."""
    n = _json(data, '.json')
    ours = '; '.join(f"{k}: alpha {v['alpha_pct']:.2f} %, epsilon {v['eps_m']:.3f} m"
                     for k, v in n.items())
    ok = all(v['reached'] and v['eps_m'] < 0.1 for v in n.values())
    return ours, _verdict(ok, 'every formation reaches the source within 0.1 m',
                          'some formation ends more than 0.1 m off or short of the source')


def check_table18_1(entry, data) -> Verdict:
    """Table 18.1: each formation's mean alpha in 0.24-1.01 % and epsilon in 0.01-0.10 m."""
    rows = _rows(data, 'results/tracer_table18_1.csv')
    if not rows:
        raise KeyError('results/tracer_table18_1.csv')
    by: Dict[str, List[Dict[str, str]]] = {}
    for row in rows:
        by.setdefault(row['formation'], []).append(row)
    parts, bad = [], []
    alphas, epss = [], []
    for formation, rs in by.items():
        a = sum(_f(r['alpha_mean_pct']) for r in rs) / len(rs)
        e = sum(_f(r['eps_mean_m']) for r in rs) / len(rs)
        runs = sum(int(_f(r.get('runs'), 0)) for r in rs)
        alphas.append(a)
        epss.append(e)
        parts.append(f'{formation} ({runs} runs): alpha {a:.2f} %, epsilon {e:.3f} m')
        if not (0.24 <= a <= 1.01 and 0.01 <= e <= 0.10):
            bad.append(formation)
    ours = '; '.join(parts) + (f'; all cells: alpha {sum(alphas) / len(alphas):.2f} %, '
                               f'epsilon {sum(epss) / len(epss):.3f} m')
    webots = _rows(data, 'results/tracer_table18_1_webots.csv')
    if webots:
        ours += f' (Webots replica: tracer_table18_1_webots.csv, {len(webots)} cells)'
    return ours, _verdict(not bad, "every formation's means are within the thesis's spread",
                          f"{', '.join(bad)} fall outside alpha 0.24-1.01 % or epsilon "
                          '0.01-0.10 m')


def check_windless(entry, data) -> Verdict:
    """Fig 19.1: (a) more oscillation than the wind-based line, source reached; (b) left wall."""
    n = _json(data, '.json')
    wind, still = n['windless_line3_wind'], n['windless_line3_still']
    base = next((_f(r['alpha_pct']) for r in _rows(data, 'results/missions.csv')
                 if r.get('mission') == 'tunnel_line3'), math.nan)
    left = still['centroid_y_max_m'] - still['source_y_m']
    ours = (f"(a) alpha {wind['alpha_pct']:.2f} % (wind-based tunnel_line3 {base:.2f} %), "
            f"epsilon {wind['eps_m']:.3f} m; (b) epsilon {still['eps_m']:.3f} m, centroid at "
            f"most {left:+.2f} m left of the source's crosswind position (left wall "
            f"{still['arena_y_max_m'] - still['source_y_m']:.1f} m)")
    failures = []
    if not (wind['reached'] and wind['eps_m'] < 0.25 and wind['alpha_pct'] > 2 * base):
        failures.append('(a) is not both more oscillating (alpha > 2x) and successful')
    if left < 0.5:
        failures.append('(b) does not go to the left side first (criterion: centroid > '
                        '0.5 m left of the source): our still air has no bias towards a '
                        'wall (the thesis suspects one in its tunnel)')
    return ours, _verdict(not failures, '(a) oscillates more and reaches the source; (b) '
                          'goes left first', '; '.join(failures))


def check_finding(entry, data) -> Verdict:
    """Section 19.1: the team switches from finding to tracing."""
    n = _json(data, '19_2_finding.json')
    first = n['first_time_s']
    ours = ', '.join(f'{k} from {v:.1f} s' for k, v in sorted(first.items(), key=lambda i: i[1]))
    ok = 'finding' in first and 'tracing' in first and first['tracing'] > first['finding']
    return ours, _verdict(ok, 'finding first, then tracing after the threshold',
                          'the team never switches from finding to tracing')


def check_declaration(entry, data) -> Verdict:
    """Section 19.2: declared once past the source (0-1 m upwind of it, 0.25 m crosswind)."""
    n = _json(data, '19_2_finding.json')
    if 'declared_centroid_dx_m' not in n:
        return 'no declaration', 'differs, because no robot declared the source'
    dx, dy = n['declared_centroid_dx_m'], n['declared_centroid_dy_m']
    ours = (f"declared at {n['first_time_s'].get('source_declared', math.nan):.1f} s, "
            f'centroid {dx:+.2f} m upwind and {dy:+.2f} m crosswind of the source')
    return ours, _verdict(0.0 <= dx <= 1.0 and abs(dy) <= 0.25,
                          'declared just past the source (0-1 m upwind, within 0.25 m '
                          'crosswind)', 'the declaration is not 0-1 m past the source '
                          'within 0.25 m crosswind')


def check_heights(entry, data) -> Verdict:
    """Fig 20.1: 0 and 0.25 m centred, 0.5 m ~0.2 m off, 1 m undetected, flyer low."""
    n = _json(data, '.json')
    ours = '; '.join(f"h {h} m: offset {v['final_offset_m']:.3f} m, peak/peak(h=0) "
                     f"{v['peak_ratio']:.2g}, flyer {v['flyer_final_z_m']:.2f} m"
                     for h, v in n.items())
    failures = []
    for h in ('0', '0.25'):
        if h in n and n[h]['final_offset_m'] > 0.1:
            failures.append(f'h = {h} m ends {n[h]["final_offset_m"]:.2f} m off')
    if '0.5' in n and not 0.1 <= n['0.5']['final_offset_m'] <= 0.35:
        failures.append(f"h = 0.5 m ends {n['0.5']['final_offset_m']:.2f} m off, not about "
                        '0.2 m')
    if '0' in n and n['0']['flyer_max_z_m'] > 0.2:
        failures.append(f"with a ground source the flyer climbs to {n['0']['flyer_max_z_m']:.2f}"
                        ' m instead of staying at its lowest bias')
    if '1' in n and n['1']['peak_ratio'] > 1e-4:
        centring = ('as in the thesis there is no centring (it ends '
                    f"{n['1']['final_offset_m']:.2f} m off)"
                    if n['1']['final_offset_m'] > 0.3 else 'and the team still centres')
        failures.append(f"h = 1 m is still detected (peak {n['1']['peak_ratio']:.1e} of the "
                        "ground-source peak, above the thesis's 0.1 on 0-1000), "
                        f'{centring}: the vertical dispersion reaches the ground too strongly')
    return ours, _verdict(not failures, "the four outcomes hold", '; '.join(failures))


def check_table20_1(entry, data) -> Verdict:
    """Table 20.1: 3D below 2D at every height; paired interval below 0 at >= 3 heights."""
    thesis = {'0.1': (3.1, 2.5), '0.15': (3.3, 2.5), '0.2': (3.8, 2.4), '0.25': (4.9, 3.3),
              '0.3': (6.6, 5.2)}
    rows = _rows(data, 'results/tracer_table20_1.csv')
    paired = _rows(data, 'results/tracer_table20_1_paired.csv')
    if not rows:
        raise KeyError('results/tracer_table20_1.csv')
    cells = {(f"{_f(r['height_m']):g}", r['mode']): r for r in rows}
    heights = sorted({h for h, _ in cells}, key=float)
    parts, lower, within = [], 0, True
    for h in heights:
        d2 = _f(cells.get((h, '2d'), {}).get('eps_mean_m')) * 1000
        d3 = _f(cells.get((h, '3d'), {}).get('eps_mean_m')) * 1000
        runs = cells.get((h, '3d'), {}).get('runs', '?')
        parts.append(f'{h} m: 2D {d2:.1f}, 3D {d3:.1f} mm ({runs} runs)')
        lower += d3 < d2
        if h in thesis and (d2 > 2 * thesis[h][0] or d3 > 2 * thesis[h][1]):
            within = False
    below = sum(_f(r['diff_ci_high_m']) < 0 for r in paired)
    ours = '; '.join(parts) + f'; paired 3D-2D interval below 0 at {below} heights'
    ok = lower == len(heights) and below >= 3 and within
    return ours, _verdict(ok, '3D below 2D at every height, paired interval below 0 at >= 3',
                          f'3D is below 2D at {lower} of {len(heights)} heights, the paired '
                          f'interval is below 0 at {below} (>= 3 needed)'
                          + ('' if within else ', and errors exceed 2x the thesis\'s'))


def check_part_v_tracks(entry, data) -> Verdict:
    """Fig 25.3: every start reaches the source and the leaders draw together at the end."""
    rows = [r for r in _rows(data, 'results/missions.csv')
            if r.get('mission', '').startswith('marine_triangle_')]
    ok_runs = [r['mission'][-1] for r in rows if r.get('success') == 'True']
    starts = _json(data, 'fig25_3_contraction.json')['part_v']
    ours = (f"graph runs reaching the source (missions.csv): {', '.join(ok_runs) or 'none'} "
            f"of {len(rows)}; leaders' separation start -> largest -> final: "
            + '; '.join(f"{k} {v['sep_start_m']:.1f} -> {v['sep_max_m']:.1f} -> "
                        f"{v['sep_final_m']:.1f} m" for k, v in sorted(starts.items())))
    apart = [k for k, v in starts.items() if v['sep_final_m'] >= 0.8 * v['sep_max_m']]
    failures = []
    if len(ok_runs) < len(rows) or not rows:
        failures.append('not every start reaches the source')
    if apart or not starts:
        failures.append(f"the leaders do not draw together (final >= 0.8x the largest) "
                        f"from start {', '.join(sorted(apart))}")
    return ours, _verdict(not failures, 'every start succeeds and the leaders contract',
                          '; '.join(failures))


def check_marine_odour(entry, data) -> Verdict:
    """Fig 25.4: at the end the follower reads more than both leaders."""
    n = _json(data, '.json')
    f, leaders = n['follower'], n['leaders']
    ours = '; '.join(f"{k}: {n[k]['first_third_mean']:.3g} -> {n[k]['last_third_mean']:.3g}"
                     for k in (f, *leaders)) + ' (first -> last third)'
    ok = all(n[f]['last_third_mean'] > n[k]['last_third_mean'] for k in leaders)
    return ours, _verdict(ok, 'the follower ends reading more than the leaders',
                          'the follower does not read more than the leaders at the end')


def check_leaders_speed_heading(entry, data) -> Verdict:
    """Fig 25.5: leaders' speed nearly constant (sd < 10 %) and the formation rescales."""
    n = _json(data, '.json')
    leaders = [k for k in n if isinstance(n[k], dict) and 'speed_mean' in n[k]]
    sep = n['separation_m']
    ours = '; '.join(f"{k}: {n[k]['speed_mean']:.2f} m/s +- "
                     f"{100 * n[k]['speed_rel_sd']:.0f} %, heading off up-flow "
                     f"{n[k]['heading_first_third_deg']:+.0f} -> "
                     f"{n[k]['heading_last_third_deg']:+.0f} deg (last third rms "
                     f"{n[k].get('heading_last_third_rms_deg', math.nan):.0f} deg)"
                     for k in leaders)
    ours += f"; separation {sep['start']:.1f} -> {sep['max']:.1f} -> {sep['end']:.1f} m"
    steady = all(n[k]['speed_rel_sd'] < 0.1 for k in leaders)
    contracts = sep['end'] < 0.8 * sep['max']
    failures = []
    if not steady:
        failures.append('a leader\'s speed varies by 10 % or more')
    if not contracts:
        failures.append('the headings never turn towards each other: the formation does not '
                        'contract at the end')
    return ours, _verdict(not failures, 'steady speed, the formation widens then contracts',
                          '; '.join(failures))


def check_follower_speed_heading(entry, data) -> Verdict:
    """Fig 25.6: the follower is less steady than the leaders, heading near up-flow at the end."""
    n = _json(data, '25_6_follower.json')
    leaders = _json(data, '25_5_leaders.json')
    name = next(k for k in n if isinstance(n[k], dict) and 'speed_mean' in n[k])
    f = n[name]
    lead_sd = [v['speed_rel_sd'] for v in leaders.values()
               if isinstance(v, dict) and 'speed_rel_sd' in v]
    ours = (f"{name}: {f['speed_mean']:.2f} m/s +- {100 * f['speed_rel_sd']:.0f} % (leaders "
            + ' / '.join(f'{100 * s:.0f} %' for s in lead_sd)
            + f"), heading off up-flow over the last third {f['heading_last_third_deg']:+.0f} "
            f"deg mean, {f['heading_last_third_rms_deg']:.0f} deg rms")
    failures = []
    if f['speed_rel_sd'] <= max(lead_sd):
        failures.append('the follower is not less steady than the leaders')
    if f['heading_last_third_rms_deg'] >= 20.0:
        failures.append('its heading swings far off up-flow over the last third (rms >= '
                        '20 deg)')
    return ours, _verdict(not failures, 'less steady than the leaders, heading near up-flow '
                          '(rms < 20 deg)', '; '.join(failures))


def check_variable_depth(entry, data) -> Verdict:
    """Section 26.2: numbers only (the thesis gives no result to compare)."""
    n = _json(data, 'fig26_2_variable_depth.json')
    ours = (f"follower depth {n['depth_min_m']:.2f}-{n['depth_max_m']:.2f} m; leaders' s_v "
            f"{n['leader_a_s_v_range'][0]:.2f}-{n['leader_a_s_v_range'][1]:.2f}; mean reading "
            f"follower {n['follower_reading_mean']:.3g}, leaders "
            f"{n['leader_a_reading_mean']:.3g} / {n['leader_b_reading_mean']:.3g}")
    return ours, 'not compared: the thesis outlines variable depth without a result'


def check_tunnel3d(entry, data) -> Verdict:
    """Fig 20.2: the flyer climbs to about 0.42 m and the ground robots reach the source."""
    n = _json(data, '20_2_tunnel3d.json')
    ours = (f"flyer final z {n['flyer_final_z_m']:.2f} m; epsilon {n['eps_m']:.3f} m")
    return ours, _verdict(abs(n['flyer_final_z_m'] - 0.42) < 0.06 and n['eps_m'] < 0.1,
                          'the flyer ends near 0.42 m and the team near the source',
                          'the flyer does not end near 0.42 m or the team ends off the source')


def check_tunnel3d_odour(entry, data) -> Verdict:
    """Fig 20.3: the bottom mean tracks two thirds of the top reading."""
    n = _json(data, '20_2_tunnel3d.json')
    ratio = n['bottom_over_top']
    return (f'bottom/top mean ratio {ratio:.2f}',
            _verdict(0.5 <= ratio <= 0.8, 'the bottom mean is about 2/3 of the top',
                     'the bottom mean is not about 2/3 of the top'))


CHECKS: Dict[str, Callable[[Mapping[str, Any], Mapping[str, Any]], Verdict]] = {
    'follower_simple': check_follower_simple, 'follower_full': check_follower_full,
    'follower_sideways': check_follower_sideways, 'wide_plume': check_wide_plume,
    'control_outputs': check_control_outputs, 'wind_kalman': check_wind_kalman,
    'odour_intermittency': check_odour_intermittency, 'left_mean': check_left_mean,
    'rectangle_convergence': check_rectangle_convergence,
    'rectangle_graph': check_rectangle_graph, 'tunnel_rectangle': check_tunnel_rectangle,
    'odour_grid': check_odour_grid, 'wind_estimates': check_wind_estimates,
    'alternatives': check_alternatives, 'table18_1': check_table18_1,
    'windless': check_windless, 'finding': check_finding, 'declaration': check_declaration,
    'heights': check_heights, 'table20_1': check_table20_1,
    'part_v_tracks': check_part_v_tracks, 'marine_odour': check_marine_odour,
    'leaders_speed_heading': check_leaders_speed_heading,
    'follower_speed_heading': check_follower_speed_heading,
    'tunnel3d': check_tunnel3d, 'tunnel3d_odour': check_tunnel3d_odour,
    'variable_depth': check_variable_depth,
}


# ----------------------------------------------------------------------------- rows
def evaluate(entry: Mapping[str, Any], root: pathlib.Path = ROOT) -> Dict[str, str]:
    """Return the page row of one entry: status (ok | missing), ours, verdict.

    Missing when a ``requires`` file, an output or a data file does not exist (the verdict
    then says what is pending); a check that cannot find its numbers counts as missing too.
    """
    absent = [p for p in (entry.get('requires') or []) if not (root / p).exists()]
    absent += [p for p in (entry.get('outputs') or []) + (entry.get('data') or [])
               if not (root / p).exists()]
    pending = entry.get('pending') or f"run `{entry.get('command')}`"
    if absent:
        return {'status': 'missing', 'ours': 'missing: ' + ', '.join(f'`{p}`' for p in absent),
                'verdict': f'missing: pending {pending}'}
    check = entry.get('check', 'none')
    if check == 'none':
        return {'status': 'ok', 'ours': 'see the plot',
                'verdict': f"not compared: {entry.get('note', 'no measurable claim')}"}
    try:
        ours, verdict = CHECKS[check](entry, load_data(entry, root))
    except (KeyError, IndexError, StopIteration, TypeError, ValueError,
            ZeroDivisionError) as error:
        return {'status': 'missing', 'ours': f'numbers not found ({error})',
                'verdict': f'missing: pending {pending}'}
    return {'status': 'ok', 'ours': ours, 'verdict': verdict}


def _cell(text: Any) -> str:
    return ' '.join(str(text).split()).replace('|', '\\|')


def _links(paths: Sequence[str]) -> str:
    out = []
    for p in paths:
        rel = p[len('results/'):] if p.startswith('results/') else f'../{p}'
        out.append(f'[`{pathlib.PurePath(p).name}`]({rel})')
    return ', '.join(out) or '-'


def render(catalogue: Mapping[str, Any], root: pathlib.Path = ROOT) -> str:
    """Return the fidelity page (markdown): one row per thesis figure or table."""
    rows = [(entry, evaluate(entry, root)) for entry in catalogue['entries']]
    counts = {k: sum(1 for _, r in rows if r['verdict'].startswith(k))
              for k in ('matches', 'differs', 'not compared', 'missing')}
    lines = [
        '# Fidelity: every thesis figure and table beside ours',
        '',
        'Generated by `python -m plume_bringup.fidelity --write` from `config/fidelity.yaml`; '
        'do not edit. `--run` first remakes the figures from graph runs (`plume-launch`, seed '
        f"{catalogue['seed']}, recorded bags). Our numbers come from the JSON next to each "
        'figure and from the committed result CSVs; each verdict is measured by the check '
        'named in the catalogue (`plume_bringup.fidelity.CHECKS`), with the criterion in the '
        'verdict. Thesis numbers are paraphrased from the figure or section given.',
        '',
        f"{len(rows)} figures and tables: {counts['matches']} match, {counts['differs']} "
        f"differ, {counts['not compared']} not compared, {counts['missing']} missing.",
        '',
        '| thesis | what | mission | command | ours | thesis says | our numbers | verdict |',
        '|---|---|---|---|---|---|---|---|',
    ]
    for entry, row in rows:
        missions = ', '.join(f'`{m}`' for m in entry.get('missions') or []) or '-'
        lines.append('| ' + ' | '.join([
            _cell(f"**{entry['id']}** {entry.get('thesis', '')}"), _cell(entry.get('what', '')),
            missions, _cell(f"`{entry.get('command', '')}`"),
            _links(entry.get('outputs') or []), _cell(entry.get('thesis_says', '')),
            _cell(row['ours']), _cell(row['verdict'])]) + ' |')
    lines.append('')
    return '\n'.join(lines)


# ----------------------------------------------------------------------------- graph runs
def _get(mapping: Mapping[str, Any], dotted: str):
    node: Any = mapping
    for part in dotted.split('.'):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _run_dirs(bag_dir: pathlib.Path, mission: str, seed: int) -> List[pathlib.Path]:
    """Run directories ``<mission>_<UTC>_s<seed>`` of exactly this mission, oldest first."""
    pattern = re.compile(rf'{re.escape(mission)}_(\d{{8}}T\d{{6}})_s{seed}')
    runs = [(m.group(1), p) for p in pathlib.Path(bag_dir).glob(f'{mission}_*_s{seed}')
            if (m := pattern.fullmatch(p.name))]
    return [p for _, p in sorted(runs)]


def find_run(bag_dir: pathlib.Path, mission: str, sets: Mapping[str, Any],
             seed: int) -> Optional[pathlib.Path]:
    """Return the newest recorded run of ``mission`` with ``sets`` and ``seed``, or None.

    A run launched here carries its overrides in :data:`SETS_FILE`; any other recorded run
    matches when its resolved ``mission.yaml`` holds every override's value.
    """
    found = []
    for path in _run_dirs(bag_dir, mission, seed):
        resolved = path / 'mission.yaml'
        if not resolved.exists() or not (path / 'bag').is_dir():
            continue
        doc = (yaml.safe_load(resolved.read_text()) or {}).get('mission') or {}
        if doc.get('name') != mission:
            continue
        sidecar = path / SETS_FILE            # the overrides a fidelity launch gave the run
        if sidecar.exists():
            given = json.loads(sidecar.read_text())
            if set(given) == set(sets) and all(_same(given[k], v) for k, v in sets.items()):
                found.append(path)
        elif all(_same(_get(doc, key), value) for key, value in sets.items()):
            found.append(path)
    return found[-1] if found else None


def _same(a, b) -> bool:
    try:
        return math.isclose(float(a), float(b), abs_tol=1e-9)
    except (TypeError, ValueError):
        return a == b


def launch(mission: str, sets: Mapping[str, Any], seed: int, bag_dir: pathlib.Path
           ) -> pathlib.Path:
    """Run ``plume-launch MISSION --seed SEED [--set K=V ...]``; return its run directory."""
    exe = shutil.which('plume-launch')
    cmd = [exe] if exe else [sys.executable, '-m', 'plume_bringup.launcher']
    cmd += [mission, '--seed', str(seed), '--bag-dir', str(bag_dir), '--progress-period', '0']
    for key, value in sets.items():
        cmd += ['--set', f'{key}={value}']
    print('fidelity: plume-launch ' + ' '.join(cmd[1:] if exe else cmd[3:]), flush=True)
    subprocess.run(cmd, check=True)
    runs = [p for p in _run_dirs(bag_dir, mission, seed) if (p / 'bag').is_dir()]
    if not runs:
        raise RuntimeError(f'plume-launch {mission} wrote no run under {bag_dir}')
    (runs[-1] / SETS_FILE).write_text(json.dumps(dict(sets)) + '\n')
    return runs[-1]


def _git_describe() -> str:
    try:
        return subprocess.run(['git', 'describe', '--always', '--dirty'], cwd=ROOT,
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ''


def _formation(signals: Mapping[str, Any]) -> Dict[str, Any]:
    path = pathlib.Path(signals['mission']['formation'])
    spec = yaml.safe_load(path.read_text())['formation']
    return {'robots': list(spec['robots']),
            'cw': dict(zip(spec['robots'], map(float, spec['crosswind_bias']))),
            'uw': dict(zip(spec['robots'], map(float, spec['upwind_bias']))),
            'edges': [tuple(e) for e in spec.get('edges', [])], 'file': str(path)}


def _left_centre(signals) -> Tuple[List[str], str]:
    form = _formation(signals)
    top = max(form['cw'].values())
    left = [r for r in form['robots'] if form['cw'][r] == top]
    centre = min(form['robots'], key=lambda r: (abs(form['cw'][r]), -form['uw'][r]))
    return left, centre


def _produce_webots_line3(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    s = runs[0]
    left, centre = _left_centre(s)
    form = _formation(s)
    params = plots._mission_parameters(s)
    line = plots.fig_line_tracks(s, out / 'fig18_3_wide_plume.png', 'Fig 18.3-like: line of '
                                 'three, wide plume (Webots replica), outline every 35 s')
    line['span_initial_scale_m'] = float(params.get('crosswind_scale_initial', 1.0)) * (
        max(form['cw'].values()) - min(form['cw'].values()))
    return {
        '18.3': ('fig18_3_wide_plume', line),
        '18.4': ('fig18_4_controls', plots.fig_control_outputs(
            s, out / 'fig18_4_controls.png', centre)),
        '18.5': ('fig18_5_wind_kalman', plots.fig_wind_kalman(
            s, out / 'fig18_5_wind_kalman.png', centre)),
        '18.6': ('fig18_6_odour', plots.fig_odour_raw_filtered(
            s, out / 'fig18_6_odour.png', [left[0], centre], ['A (left)', 'B (centre)'])),
    }


def _produce_webots_rectangle5(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    s = runs[0]
    form = _formation(s)
    left, centre = _left_centre(s)
    front_uw = max(form['uw'].values())
    front = [r for r in form['robots'] if form['uw'][r] == front_uw]
    left = sorted(left, key=lambda r: -form['uw'][r])          # front-left first
    return {
        '18.7': ('fig18_7_left_mean', plots.fig_left_mean(
            s, out / 'fig18_7_left_mean.png', left, centre)),
        '18.8': ('fig18_8_rectangle', plots.fig_rectangle_tracks(
            s, out / 'fig18_8_rectangle.png', front)),
    }


def _produce_formations(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    forms = ROOT / 'config' / 'formations'
    rect = forms / 'rectangle5_tunnel.yaml'
    numbers = plots.fig_formation_graphs([('rectangle of five (tunnel)', rect)],
                                         out / 'fig18_9_rectangle_graph.png')
    spec = yaml.safe_load(rect.read_text())['formation']
    degrees = {r: sum(r in e for e in spec['edges']) for r in spec['robots']}
    centre = min(spec['robots'], key=lambda r: (abs(float(
        spec['crosswind_bias'][spec['robots'].index(r)])), -degrees[r]))
    numbers.update({'degrees': degrees, 'centre': centre})
    alternatives = [('inverted V of five', forms / 'inverted_v5.yaml'),
                    ('line of three', forms / 'line3.yaml'),
                    ('inverted V of three', forms / 'inverted_v3.yaml')]
    alt = plots.fig_formation_graphs(alternatives, out / 'fig18_13_formations.png')
    return {'18.9': ('fig18_9_rectangle_graph', numbers),
            '18.13': ('fig18_13_formations', alt)}


def _labelled(runs, labels) -> List[Tuple[str, Any]]:
    return list(zip(labels, runs))


def _produce_tunnel_rectangle5(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    return {'18.10': ('fig18_10_tunnel_rectangle', plots.fig_tracks_panels(
        _labelled(runs, ['(a) right start', '(b) left start', '(c) scattered start']),
        out / 'fig18_10_tunnel_rectangle.png', 40.0,
        'Fig 18.10-like: tunnel rectangle of five (idealised tunnel scenario)'))}


def _produce_real_trial(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    rect = runs[0]
    form = _formation(rect)
    ordered = sorted(form['robots'], key=lambda r: (-form['uw'][r], -form['cw'][r]))
    front_uw = max(form['uw'].values())
    layout = [[r for r in ordered if form['uw'][r] == front_uw],
              [r for r in ordered if form['uw'][r] != front_uw]]
    return {
        '18.11': ('fig18_11_odour_grid', plots.fig_odour_grid(
            rect, out / 'fig18_11_odour_grid.png', layout)),
        '18.12': ('fig18_12_wind_estimates', plots.fig_wind_estimates(
            rect, out / 'fig18_12_wind_estimates.png')),
        '18.14': ('fig18_14_alternatives', plots.fig_tracks_panels(
            _labelled(runs[1:], ['(a) inverted V of five', '(b) line of three',
                                 '(c) inverted V of three']),
            out / 'fig18_14_alternatives.png', 40.0, 'Fig 18.14-like: alternative formations')),
    }


def _produce_windless(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    numbers = plots.fig_tracks_panels(
        _labelled(runs, ['windless_line3_wind', 'windless_line3_still']),
        out / 'fig19_1_windless.png', 40.0, 'Fig 19.1-like: windless controller, (a) 1 m/s '
        'wind, (b) still air')
    for label, s in zip(('windless_line3_wind', 'windless_line3_still'), runs):
        robots = [r for r, role in s['roles'].items() if role == 'tracer']
        centroid = plots._centroid_xy(s, robots)
        numbers[label]['start_y_m'] = float(centroid[0, 2])
        numbers[label]['centroid_y_max_m'] = float(centroid[:, 2].max())
        numbers[label]['source_y_m'] = float(s['source'][1])
        numbers[label]['arena_y_max_m'] = float(s['arena'][1][1])
    return {'19.1': ('fig19_1_windless', numbers)}


def _produce_finding(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    s = runs[0]
    numbers = plots.fig_mode_timeline(s, out / 'fig19_2_finding.png',
                                      'Sections 19.1-19.2: finding (diagonal), tracing, '
                                      'declaration (red star)')
    declared = sorted(r for r, status in s['status'].items()
                      if (status['mode'] == plots.MODE_SOURCE_DECLARED).any())
    declarer = (declared or sorted(s['status']))[0]
    numbers['front_back'] = plots.fig_front_back(s, out / 'fig19_3_declaration.png', declarer)
    return {'19.2': ('fig19_2_finding', numbers)}


def _produce_heights(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    labelled = [(float(_get(s['mission'], 'world.overrides.source_height')), s) for s in runs]
    numbers = plots.fig_heights(labelled, out / 'fig20_1_heights.png', _flyer(runs[0]), 0.0)
    ground_peak = numbers.get('0', {}).get('peak_reading') or max(
        v['peak_reading'] for v in numbers.values())
    for value in numbers.values():
        value['peak_ratio'] = value['peak_reading'] / ground_peak if ground_peak else math.nan
        value.pop('detected', None)
    return {'20.1': ('fig20_1_heights', numbers)}


def _flyer(signals) -> str:
    return next(r['name'] for r in signals['mission'].get('robots', [])
                if r.get('platform') == 'flyer')


def _produce_tunnel3d(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    s = runs[0]
    return {'20.2': ('fig20_2_tunnel3d', plots.fig_tunnel3d(
        s, out / 'fig20_2_tunnel3d.png', out / 'fig20_3_tunnel3d_odour.png', _flyer(s)))}


def _produce_marine_a(runs, out: pathlib.Path) -> Dict[str, Any]:
    from plume_bringup import plots
    s = runs[0]
    roles = s['roles']
    leaders = sorted(r for r, role in roles.items() if role in ('leader', 'marine_leader'))
    follower = next(r for r, role in roles.items() if role == 'follower')
    return {
        '25.4': ('fig25_4_marine_odour', plots.fig_marine_odour(
            s, out / 'fig25_4_marine_odour.png')),
        '25.5': ('fig25_5_leaders', plots.fig_speed_heading(
            s, out / 'fig25_5_leaders.png', leaders, 'Fig 25.5-like: leaders (start a)')),
        '25.6': ('fig25_6_follower', plots.fig_speed_heading(
            s, out / 'fig25_6_follower.png', [follower],
            'Fig 25.6-like: follower (start a)')),
    }


PRODUCERS: Dict[str, Callable[[Sequence[Mapping[str, Any]], pathlib.Path], Dict[str, Any]]] = {
    'webots_line3': _produce_webots_line3, 'webots_rectangle5': _produce_webots_rectangle5,
    'formations': _produce_formations, 'tunnel_rectangle5': _produce_tunnel_rectangle5,
    'real_trial': _produce_real_trial, 'windless': _produce_windless,
    'finding': _produce_finding, 'heights': _produce_heights, 'tunnel3d': _produce_tunnel3d,
    'marine_a': _produce_marine_a,
}


def run_producer(name: str, spec: Mapping[str, Any], seed: int, bag_dir: pathlib.Path,
                 out: pathlib.Path = PLOTS, root: pathlib.Path = ROOT,
                 fresh: bool = False) -> List[pathlib.Path]:
    """Make one producer's figures; return the JSONs written.

    Each run is reused from ``bag_dir`` when recorded there (:func:`find_run`) unless
    ``fresh``, else launched.
    """
    from plume_bringup import plots
    absent = [p for p in spec.get('requires') or [] if not (root / p).exists()]
    if absent:
        print(f'fidelity: {name} skipped, pending {", ".join(absent)}', flush=True)
        return []
    signals, provenance = [], []
    for run in spec.get('runs') or []:
        mission, sets = run['mission'], dict(run.get('set') or {})
        path = (None if fresh else find_run(bag_dir, mission, sets, seed)) or \
            launch(mission, sets, seed, bag_dir)
        signals.append(plots.read_signals(path))
        provenance.append({'mission': mission, 'set': sets, 'seed': seed, 'run': path.name})
    made = PRODUCERS[name](signals, out)
    written = []
    for figure, (stem, numbers) in made.items():
        target = out / f'{stem}.json'
        target.write_text(json.dumps({
            'figure': figure, 'producer': name,
            'command': f'python -m plume_bringup.fidelity --run --only {name}',
            'runs': provenance, 'git': _git_describe(),
            'made': datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%dT%H:%MZ'),
            'numbers': numbers}, indent=1, default=_plain) + '\n')
        written.append(target)
    return written


def _plain(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command line: print or write the fidelity page, optionally remaking the figures."""
    parser = argparse.ArgumentParser(prog='python -m plume_bringup.fidelity',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('--run', action='store_true',
                        help='make the figures from graph runs first (reusing recorded runs)')
    parser.add_argument('--only', action='append', default=[], metavar='PRODUCER',
                        help='with --run: only this producer (repeatable)')
    parser.add_argument('--write', action='store_true', help=f'write {PAGE.relative_to(ROOT)}')
    parser.add_argument('--bag-dir', default=str(ROOT / 'bags' / 'fidelity'),
                        help='folder of the graph runs (default bags/fidelity)')
    parser.add_argument('--fresh', action='store_true',
                        help='with --run: launch every run again (after a mission changed)')
    parser.add_argument('--catalogue', default=str(CATALOGUE))
    args = parser.parse_args(argv)
    catalogue = load_catalogue(pathlib.Path(args.catalogue))
    if args.run:
        unknown = sorted(set(args.only) - set(catalogue['producers']))
        if unknown:
            parser.error(f'unknown producer {unknown} (known: {sorted(catalogue["producers"])})')
        bag_dir = pathlib.Path(args.bag_dir)
        bag_dir.mkdir(parents=True, exist_ok=True)
        for name, spec in catalogue['producers'].items():
            if args.only and name not in args.only:
                continue
            try:
                for path in run_producer(name, spec, catalogue['seed'], bag_dir,
                                         fresh=args.fresh):
                    print(f'fidelity: wrote {path.relative_to(ROOT)}', flush=True)
            except NotImplementedError as error:          # a producer not written yet
                print(f'fidelity: {name} skipped ({error})', flush=True)
    page = render(catalogue)
    if args.write:
        PAGE.write_text(page)
        print(f'fidelity: wrote {PAGE.relative_to(ROOT)}')
    else:
        sys.stdout.write(page)
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""Tables and plots of the evaluation: summary CSV, markdown results section, box plots.

Inputs are the per-run rows of the method comparison's sweep (:mod:`plume_bringup.sweep`,
cells of :mod:`plume_bringup.experiments`; read back from the CSV, so a report can be
regenerated without rerunning anything). Every row carries the labels ``experiment``
(``compare``, ``offset``, ``table20``), ``method``, ``condition``, ``recipe`` and ``offset_m``.
Conventions:

- success rate over every finished run (errors excluded and counted), Wilson 95 % interval;
- alpha, team alpha and epsilon over the runs that reached the final coordinate (the thesis
  measures them at the final coordinate; the success rate is always printed beside them);
- time to source over the successful runs; SPL over every run (failures count 0).
"""

from __future__ import annotations

import csv
import math
import pathlib
from typing import Dict, Iterable, List, Mapping, Sequence, Tuple

import numpy as np

from plume_bringup.evaluation import metrics as em
from plume_bringup.sweep import Cell, latest_rows, TIGHT_TOLERANCE

SUCCESS_TOLERANCE = 0.25     #: m, the missions' end.success_radius (max eps of a success)
TIMEOUT_FACTOR = 3.0         #: the timeout is 3 x the straight-line travel time

SUMMARY_COLUMNS = ('method', 'condition', 'runs', 'success_rate', 'success_ci_low',
                   'success_ci_high', 'alpha_mean_pct', 'alpha_total_path_mean_pct',
                   'eps_mean_m', 'time_mean_s', 'spl_mean')

#: Table 18.1 of the thesis (wind tunnel, one run per cell): (alpha %, eps m) per experiment.
THESIS_TABLE18 = {
    'formation_rectangle5': {'right': (0.30, 0.05), 'left': (0.78, 0.04),
                             'scattered': (0.38, 0.01)},
    'formation_inverted_v5': {'right': (0.32, 0.04), 'left': (0.97, 0.06),
                              'scattered': (0.34, 0.04)},
    'formation_line3': {'right': (0.42, 0.04), 'left': (1.01, 0.10),
                        'scattered': (0.51, 0.01)},
    'formation_inverted_v3': {'right': (0.89, 0.01), 'left': (0.35, 0.04),
                              'scattered': (0.24, 0.04)},
}
THESIS_TABLE18_OVERALL = {'alpha_mean_pct': 0.54, 'alpha_sd_pct': 0.28, 'eps_mean_m': 0.04,
                          'eps_sd_m': 0.03}
#: Table 20.1 of the thesis (Webots, 100 runs per entry): height m -> mode -> (mean, sd) mm.
THESIS_TABLE20 = {0.10: {'2d': (3.1, 2.3), '3d': (2.5, 1.8)},
                  0.15: {'2d': (3.3, 2.4), '3d': (2.5, 1.7)},
                  0.20: {'2d': (3.8, 3.4), '3d': (2.4, 1.8)},
                  0.25: {'2d': (4.9, 3.5), '3d': (3.3, 2.5)},
                  0.30: {'2d': (6.6, 4.6), '3d': (5.2, 3.8)}}
RECIPE_LABEL = {'right': 'E1 (line right)', 'left': 'E2 (line left)',
                'scattered': 'E3 (scattered)'}
FORMATION_LABEL = {'formation_rectangle5': 'rectangle 5', 'formation_inverted_v5':
                   'inverted V 5', 'formation_line3': 'line 3', 'formation_inverted_v3':
                   'inverted V 3', 'formation_line3_flyer': 'line 3 + flyer',
                   'surge_cast': 'surge-cast (1 robot)', 'casting': 'casting (1 robot)',
                   'upwind': 'upwind (1 robot)'}


def _float(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return float('nan')


def _flag(value) -> bool:
    return str(value).strip() in ('1', 'True', 'true')


def select(rows: Mapping[str, Mapping], cells: Iterable[Cell]) -> List[Mapping]:
    """Return the rows of the given cells that exist (in cell and seed order)."""
    return [rows[rid] for c in cells for rid in c.run_ids() if rid in rows]


def _part(cells: Iterable[Cell], experiment: str) -> List[Cell]:
    return [c for c in cells if c.labels.get('experiment') == experiment]


def summarise(rows: Sequence[Mapping]) -> Dict[str, float]:
    """Return the summary statistics of one configuration (see the module docstring)."""
    good = [r for r in rows if not r.get('error')]
    n = len(good)
    k = sum(_flag(r['success']) for r in good)
    low, high = em.wilson_interval(k, n)
    reached = [r for r in good if _flag(r['reached'])]
    succeeded = [r for r in good if _flag(r['success'])]
    alpha = em.describe([_float(r['alpha_pct']) for r in reached])
    team = em.describe([_float(r['alpha_team_pct']) for r in reached])
    eps = em.describe([_float(r['eps_m']) for r in reached])
    tts = em.describe([_float(r['time_to_source_s']) for r in succeeded])
    spl = em.describe([_float(r['spl']) for r in good])
    tight = sum(_flag(r['success_tight']) for r in good)
    return {'runs': n, 'errors': len(rows) - n, 'successes': k,
            'success_rate': k / n if n else float('nan'),
            'success_ci_low': low, 'success_ci_high': high,
            'tight_rate': tight / n if n else float('nan'),
            'reached_rate': len(reached) / n if n else float('nan'),
            'alpha_mean_pct': alpha['mean'], 'alpha_sd_pct': alpha['sd'],
            'alpha_median_pct': alpha['median'],
            'alpha_total_path_mean_pct': team['mean'], 'alpha_total_path_sd_pct': team['sd'],
            'eps_mean_m': eps['mean'], 'eps_sd_m': eps['sd'], 'eps_median_m': eps['median'],
            'eps_q1_m': eps['q1'], 'eps_q3_m': eps['q3'],
            'time_mean_s': tts['mean'], 'time_sd_s': tts['sd'],
            'spl_mean': spl['mean'], 'spl_sd': spl['sd']}


def group(rows: Iterable[Mapping], keys: Sequence[str]) -> Dict[Tuple, List[Mapping]]:
    """Group rows by the values of ``keys`` (insertion order kept)."""
    out: Dict[Tuple, List[Mapping]] = {}
    for row in rows:
        out.setdefault(tuple(row[k] for k in keys), []).append(row)
    return out


def summary_table(rows: Sequence[Mapping]) -> List[Dict[str, object]]:
    """Return the summary rows (method, condition, statistics), per experiment in order."""
    table = []
    for experiment in dict.fromkeys(r['experiment'] for r in rows):
        part = [r for r in rows if r['experiment'] == experiment]
        for (method, condition), cell in group(part, ('method', 'condition')).items():
            table.append({'method': method, 'condition': condition, **summarise(cell)})
    return table


def _fmt(value, digits: int = 4) -> str:
    if isinstance(value, float):
        return 'nan' if math.isnan(value) else f'{value:.{digits}g}'
    return str(value)


def write_summary_csv(path: pathlib.Path, table: Sequence[Mapping]) -> None:
    """Write ``results/eval_summary.csv`` with exactly :data:`SUMMARY_COLUMNS` (rates 0-1)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('w', newline='') as f:
        writer = csv.writer(f)
        writer.writerow(SUMMARY_COLUMNS)
        for row in table:
            writer.writerow([_fmt(row[c], 6) for c in SUMMARY_COLUMNS])


# -- plots -----------------------------------------------------------------------------
def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


#: panel key -> per-run column
COLUMN = {'epsilon': 'eps_m', 'alpha': 'alpha_pct', 'alpha_team': 'alpha_team_pct',
          'time_to_source': 'time_to_source_s', 'spl': 'spl'}


def box_plots(path: pathlib.Path, rows: Sequence[Mapping], methods: Sequence[str],
              conditions: Sequence[str]) -> pathlib.Path:
    """Box plots of epsilon, alpha, team alpha, time and SPL per method and condition."""
    plt = _plt()
    panels = (('epsilon', 'final crosswind error eps (m)', 1.0, True),
              ('alpha', 'centroid overhead alpha (%)', 1.0, True),
              ('alpha_team', 'team overhead sum d_i / Delta - 1 (%)', 1.0, True),
              ('time_to_source', 'time to source (s), successes', 1.0, False),
              ('spl', 'SPL (failures 0)', 1.0, False))
    fig, axes = plt.subplots(len(panels), len(conditions), squeeze=False,
                             figsize=(5.5 * len(conditions), 3.0 * len(panels)))
    for j, condition in enumerate(conditions):
        for i, (key, label, scale, reached_only) in enumerate(panels):
            ax = axes[i][j]
            data, names = [], []
            for m in methods:
                cell = [r for r in rows if r['method'] == m and r['condition'] == condition
                        and not r.get('error')]
                if key == 'time_to_source':
                    cell = [r for r in cell if _flag(r['success'])]
                elif reached_only:
                    cell = [r for r in cell if _flag(r['reached'])]
                vals = [_float(r[COLUMN[key]]) * scale for r in cell]
                data.append([v for v in vals if math.isfinite(v)] or [float('nan')])
                names.append(FORMATION_LABEL.get(m, m).replace(' (1 robot)', '\n(1 robot)'))
            ax.boxplot(data, showfliers=True)
            ax.set_xticks(range(1, len(names) + 1))
            ax.set_xticklabels(names, fontsize=7, rotation=30)
            ax.set_ylabel(label, fontsize=8)
            if key in ('alpha', 'alpha_team', 'epsilon'):
                # symlog: zero-valued runs stay visible; only the non-negative half is drawn
                ax.set_yscale('symlog', linthresh=0.01 if key == 'epsilon' else 0.1)
                finite = [v for d in data for v in d if math.isfinite(v)]
                if finite:
                    ax.set_ylim(0.0, 2.0 * max(max(finite), 0.01))
            if i == 0:
                ax.set_title(condition)
            ax.grid(True, alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def offset_plot(path: pathlib.Path, table: Sequence[Mapping], methods: Sequence[str]
                ) -> pathlib.Path:
    """Success rate (with Wilson intervals) against the start offset, one line per method."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    for m in methods:
        cells = sorted((_offset_of(r['condition']), r) for r in table
                       if r['method'] == m and r['condition'].startswith('tunnel_offset_'))
        if not cells:
            continue
        x = [c[0] for c in cells]
        y = np.array([c[1]['success_rate'] for c in cells])
        err = np.array([[c[1]['success_rate'] - c[1]['success_ci_low'] for c in cells],
                        [c[1]['success_ci_high'] - c[1]['success_rate'] for c in cells]])
        err = np.clip(err, 0.0, None)   # the Wilson bound of 0/n or n/n is the rate +- 1 ulp
        ax.errorbar(x, y, yerr=err, marker='o', capsize=3, label=FORMATION_LABEL.get(m, m))
    ax.set_xlabel('start line offset right of the plume axis (m)')
    ax.set_ylabel(f'success rate (eps <= {SUCCESS_TOLERANCE} m)')
    ax.set_ylim(-0.05, 1.05)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _offset_of(condition: str) -> float:
    return float(condition[len('tunnel_offset_'):-1])


def table20_plot(path: pathlib.Path, rows: Sequence[Mapping]) -> pathlib.Path:
    """Box plots of epsilon (mm) per source height, 2D against 3D, with the thesis means."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4))
    heights = sorted(THESIS_TABLE20)
    for offset, (method, mode, colour) in zip((-0.012, 0.012), (
            ('formation_line3', '2d', 'tab:blue'),
            ('formation_line3_flyer', '3d', 'tab:orange'))):
        data = []
        for h in heights:
            vals = [_float(r['eps_m']) * 1000 for r in rows if r['method'] == method
                    and r['condition'] == f'webots3d_h{h:.2f}' and _flag(r.get('reached'))]
            data.append([v for v in vals if math.isfinite(v)] or [float('nan')])
        ax.boxplot(data, positions=[h + offset for h in heights], widths=0.018,
                   patch_artist=True, boxprops={'facecolor': colour, 'alpha': 0.5})
        ax.plot(heights, [THESIS_TABLE20[h][mode][0] for h in heights], 'x--', color=colour,
                label=f'thesis {mode.upper()} mean')
    ax.set_xticks(heights)
    ax.set_xticklabels([f'{h:.2f}' for h in heights])
    ax.set_xlim(0.07, 0.33)
    ax.set_xlabel('source height (m)')
    ax.set_ylabel('final crosswind error (mm)')
    ax.set_title('Table 20.1: ours (boxes; blue 2D, orange 3D) vs thesis (x)')
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


# -- markdown --------------------------------------------------------------------------
def _pct(x: float) -> str:
    return 'n/a' if not math.isfinite(x) else f'{100 * x:.0f} %'


def _mean_sd(mean: float, sd: float, digits: int = 3, unit: str = '') -> str:
    if not math.isfinite(mean):
        return 'n/a'
    sd_text = f' ± {sd:.{digits}g}' if math.isfinite(sd) else ''
    return f'{mean:.{digits}g}{sd_text}{unit}'


def markdown(cells: Sequence[Cell], rows: Mapping[str, Mapping],
             table: Sequence[Mapping], command: str, plots: Mapping[str, str],
             wall_note: str = '') -> str:
    """Return the results section (markdown) of the method comparison."""
    lines = ['## Results (generated by `' + command + '`)', '']
    wanted = {rid for c in cells for rid in c.run_ids()}
    n_rows = len(wanted & set(rows))
    failed = sum(1 for rid in wanted & set(rows) if rows[rid].get('error'))
    missions = sorted({c.mission for c in cells})
    lines += [
        f'Runs in this report: {n_rows} of the {len(wanted)} the sweep defines'
        + (f', {failed} failed' if failed else '')
        + (f' ({wall_note})' if wall_note else '') + '. Every run is a committed mission file '
        f'({", ".join(f"`{m}`" for m in missions)}) with per-cell overrides, run by the '
        'headless runner (`plume-run`, the ROS graph\'s world, sensor rigs and end rule, no '
        'DDS); every method gets the same seeds and start recipes. A run ends when the '
        'centroid reaches the final coordinate (0.1 m downwind of the source) or at the '
        f'mission duration, {TIMEOUT_FACTOR:g}x the straight-line travel time at the nominal '
        'speed (0.1 m/s in the tunnel, 0.07 m/s in Webots). Success: final coordinate '
        'reached with |y_c - y_s| <= '
        f'{SUCCESS_TOLERANCE} m (Wilson 95 % interval); "tight" uses {TIGHT_TOLERANCE} m. '
        'alpha, team alpha (sum of all robots\' paths / centroid displacement - 1) and eps are '
        'over the runs that reached the final coordinate, time over successes, SPL over all '
        'runs.', '']
    compare = [r for r in table if r['condition'] in ('tunnel', 'meander')]
    if compare:
        lines += ['### All methods: wind tunnel and meandering wind', '',
                  '| condition | method | runs | success [95 % CI] | tight | alpha % | '
                  'team alpha % | eps m (median) | time s | SPL |',
                  '|---|---|---|---|---|---|---|---|---|---|']
        for r in compare:
            lines.append(
                f"| {r['condition']} | {FORMATION_LABEL.get(r['method'], r['method'])} | "
                f"{r['runs']} | {_pct(r['success_rate'])} [{_pct(r['success_ci_low'])}, "
                f"{_pct(r['success_ci_high'])}] | {_pct(r['tight_rate'])} | "
                f"{_mean_sd(r['alpha_mean_pct'], r['alpha_sd_pct'])} | "
                f"{_mean_sd(r['alpha_total_path_mean_pct'], r['alpha_total_path_sd_pct'])} | "
                f"{_mean_sd(r['eps_mean_m'], r['eps_sd_m'], 2)} ({_fmt(r['eps_median_m'], 2)})"
                f" | {_mean_sd(r['time_mean_s'], r['time_sd_s'], 4)} | "
                f"{_fmt(r['spl_mean'], 3)} |")
        lines += ['', f"![box plots]({plots.get('compare', '')})", '']
    compare_cells = _part(cells, 'compare')
    lines += table18_markdown(compare_cells, rows)
    lines += table20_markdown(table)
    offset_rows = [r for r in table if r['condition'].startswith('tunnel_offset_')]
    if offset_rows:
        offsets = sorted({_offset_of(r['condition']) for r in offset_rows})
        methods = list(dict.fromkeys(r['method'] for r in offset_rows))
        lines += ['### Start-offset sweep (tunnel, crosswind line right of the plume axis)', '',
                  '| method | ' + ' | '.join(f'{o:.2f} m' for o in offsets) + ' |',
                  '|---|' + '---|' * len(offsets)]
        for m in methods:
            cells = []
            for o in offsets:
                hit = [r for r in offset_rows if r['method'] == m
                       and abs(_offset_of(r['condition']) - o) < 1e-9]
                cells.append(f"{_pct(hit[0]['success_rate'])} (n={hit[0]['runs']})"
                             if hit else '')
            lines.append(f'| {FORMATION_LABEL.get(m, m)} | ' + ' | '.join(cells) + ' |')
        lines += ['', f"![offset sweep]({plots.get('offset', '')})", '']
    lines += paired_markdown(compare_cells, rows)
    lines += speed_markdown(compare_cells, rows)
    lines += ['### Protocol notes and deviations', ''] + [f'- {d}' for d in DEVIATIONS] + ['']
    return '\n'.join(lines) + '\n'


#: Deviations from the thesis and from the comparison protocol, printed under the results.
DEVIATIONS = (
    'Simulated, not real: the thesis Table 18.1 is 12 real wind-tunnel runs with '
    'SwisTrack tracks (low-pass filtered); ours are ground-truth tracks of the plume_sim '
    'replica sampled at 10 Hz (the world\'s odometry period), so our alpha has no tracking '
    'noise and is expected lower.',
    'The sensors are the missions\' simulated drivers (config/params/drivers_sim.yaml and, in '
    'the tunnel, drivers_tunnel.yaml: IR boards at 5 Hz, a directional wind error of 0.11 rad '
    'instead of the axis noise of 7.14), exactly as in the ROS graph.',
    'Start recipes are plume_bringup.starts (mission field start:): E1/E2 a crosswind line '
    '0.5 m right/left of the plume axis (spacing 0.25 m), E3 scattered in a 0.8 m x 2 m box; '
    'the thesis gives no numbers. The comparison cycles E1, E2, E3 with the seed.',
    'One end rule for every method (plume_bringup.end_rule): the final coordinate 0.1 m '
    'downwind of the source, or the mission duration, set per cell to 3 x the straight-line '
    'travel time at the nominal speed (0.1 m/s in the tunnel, 0.07 m/s in Webots; '
    'plume_bringup.experiments.comparison_duration). Success is eps <= 0.25 m at the final '
    'coordinate (<= 0.27 m from the source). Time is counted from the plume release (t = 0): '
    'about 13 s of plume travel before the first odour reaches the start line is included for '
    'every method.',
    'Single-robot baselines are ours (formation_control.core.baselines, the baseline node\'s '
    'core): surge-cast with an expanding crosswind zig-zag (0.5 m first leg, +50 % per leg, '
    'capped at 1.5 m) instead of MAPIR\'s random exploration; casting at 45 deg to the wind; '
    'detection threshold 50 sensor units (the tracer\'s finding threshold), loss after 1 s '
    'without a detection; speed 0.1 m/s (the tracer\'s tunnel linear_gain). They run the '
    'mission tunnel_surge_cast with robots.k1.params.baseline.method set per method.',
    'Team alpha is sum_i d_i / Delta_centroid - 1, so an N-robot formation moving straight '
    'scores (N - 1) x 100 %: it prices the extra robots.',
    'Table 20.1 runs the missions table20_1_2d and table20_1_3d (tracer_webots_3d parameters, '
    'line3 vs line3_flyer, start line 10 m downwind and 0.5 m off-centre, odour and wind '
    'sampled every 32 ms), the same missions and seeds as results/tracer_table20_1_runs.csv; '
    'only the duration differs (here the comparison timeout; the runs arrive after ~150 s).',
    'Start-offset sweep: the tracer assumes a robot starts in the plume (18.1) and waits '
    'parked until the first odour; from 1.0 m the whole line (0.5 m wide) starts outside the '
    'detectable plume, so the formations never start. Plume finding (19.1) is the mode '
    'for that case; it is not in this sweep because its crosswind direction is given, which '
    'would flatter it.',
)


def speed_markdown(cells: Sequence[Cell], rows: Mapping[str, Mapping]) -> List[str]:
    """Headless real-time factor (sim time / CPU time per run, niced, shared CPU)."""
    selected = [r for r in select(rows, cells) if not r.get('error')
                and r['condition'] == 'tunnel']
    out = []
    for method in dict.fromkeys(r['method'] for r in selected):
        rtf = [_float(r['sim_time']) / _float(r['cpu_s']) for r in selected
               if r['method'] == method and _float(r['cpu_s']) > 0]
        if rtf:
            out.append(f'{FORMATION_LABEL.get(method, method)} {np.median(rtf):.0f}x')
    if not out:
        return []
    return ['Headless speed per run (median sim time / CPU time of the run, tunnel, one '
            'niced worker of two on a shared 2-core machine): ' + ', '.join(out) + '.', '']


def paired_markdown(cells: Sequence[Cell], rows: Mapping[str, Mapping],
                    reference: str = 'formation_rectangle5') -> List[str]:
    """Paired Wilcoxon signed-rank tests of eps, reference formation vs every other method."""
    from scipy.stats import wilcoxon
    selected = [r for r in select(rows, cells) if not r.get('error')]
    if not selected:
        return []
    out = ['### Paired comparison (same seeds): final crosswind error, '
           f'{FORMATION_LABEL.get(reference, reference)} vs each method', '',
           '| condition | method | pairs | median eps difference m (method - reference) | '
           'Wilcoxon p |', '|---|---|---|---|---|']
    for condition in dict.fromkeys(r['condition'] for r in selected):
        ref = {r['seed']: _float(r['eps_m']) for r in selected
               if r['method'] == reference and r['condition'] == condition}
        for method in dict.fromkeys(r['method'] for r in selected):
            if method == reference:
                continue
            pairs = [(_float(r['eps_m']), ref[r['seed']]) for r in selected
                     if r['method'] == method and r['condition'] == condition
                     and r['seed'] in ref]
            pairs = [(a, b) for a, b in pairs if math.isfinite(a) and math.isfinite(b)]
            if len(pairs) < 6:
                continue
            diff = np.array([a - b for a, b in pairs])
            p_value = float(wilcoxon(diff).pvalue) if np.any(diff != 0) else 1.0
            out.append(f'| {condition} | {FORMATION_LABEL.get(method, method)} | {len(pairs)} '
                       f'| {np.median(diff):+.3f} | {p_value:.2g} |')
    out.append('')
    return out


def table18_markdown(cells: Sequence[Cell], rows: Mapping[str, Mapping]) -> List[str]:
    """Table 18.1 (tunnel, per formation and start recipe) beside the thesis's values."""
    selected = [r for r in select(rows, cells) if r['condition'] == 'tunnel'
                and r['method'] in THESIS_TABLE18]
    if not selected:
        return []
    lines = ['### Table 18.1 reproduced (wind tunnel; thesis: 1 real run per cell)', '',
             '| start | formation | ours: runs, alpha % | thesis alpha | ours: eps m | '
             'thesis eps |', '|---|---|---|---|---|---|']
    cells = group(selected, ('method', 'recipe'))
    for recipe in ('right', 'left', 'scattered'):
        for method in THESIS_TABLE18:
            cell = cells.get((method, recipe), [])
            s = summarise(cell)
            a, e = THESIS_TABLE18[method][recipe]
            lines.append(f'| {RECIPE_LABEL[recipe]} | {FORMATION_LABEL[method]} | '
                         f"{s['runs']}, {_mean_sd(s['alpha_mean_pct'], s['alpha_sd_pct'], 2)} | "
                         f'{a:.2f} % | {_mean_sd(s["eps_mean_m"], s["eps_sd_m"], 2)} | '
                         f'{e:.2f} m |')
    s = summarise(selected)
    t = THESIS_TABLE18_OVERALL
    lines += ['', f"All formations and starts: ours alpha = "
              f"{_mean_sd(s['alpha_mean_pct'], s['alpha_sd_pct'], 2)} %, eps = "
              f"{_mean_sd(s['eps_mean_m'], s['eps_sd_m'], 2)} m over {s['runs']} runs "
              f"(success {_pct(s['success_rate'])}); thesis alpha = {t['alpha_mean_pct']} % ± "
              f"{t['alpha_sd_pct']} %, eps = {t['eps_mean_m']} m ± {t['eps_sd_m']} m over 12 "
              'real runs (tracks low-pass filtered; ours are ground truth sampled at 2 Hz).', '']
    return lines


def table20_markdown(table: Sequence[Mapping]) -> List[str]:
    """Table 20.1 (final crosswind error by source height, 2D vs 3D) beside the thesis's."""
    cells = {(r['method'], r['condition']): r for r in table
             if r['condition'].startswith('webots3d_h')}
    if not cells:
        return []
    heights = sorted(THESIS_TABLE20)
    lines = ['### Table 20.1 reproduced (Webots replica, mean ± sd of eps in mm)', '',
             '| | ' + ' | '.join(f'{h:.2f} m' for h in heights) + ' |',
             '|---|' + '---|' * len(heights)]
    for mode, method in (('2d', 'formation_line3'), ('3d', 'formation_line3_flyer')):
        ours = []
        for h in heights:
            r = cells.get((method, f'webots3d_h{h:.2f}'))
            ours.append('' if r is None else
                        f"{_mean_sd(r['eps_mean_m'] * 1000, r['eps_sd_m'] * 1000, 2)} "
                        f"(n={r['runs']})")
        lines.append(f'| ours {mode.upper()} | ' + ' | '.join(ours) + ' |')
        lines.append(f'| thesis {mode.upper()} | ' + ' | '.join(
            f'{THESIS_TABLE20[h][mode][0]} ± {THESIS_TABLE20[h][mode][1]}' for h in heights)
            + ' |')
    lines.append('')
    return lines


def write_report(cells: Sequence[Cell], runs_csv: pathlib.Path, out_dir: pathlib.Path,
                 prefix: str, command: str, wall_note: str = '') -> Dict[str, pathlib.Path]:
    """Write ``<prefix>_summary.csv``, ``<prefix>_summary.md`` and ``plots/<prefix>_*.png``."""
    rows = latest_rows(runs_csv)
    selected = select(rows, cells)
    table = summary_table(selected)
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    plots_dir = out_dir / 'plots'
    plots_dir.mkdir(parents=True, exist_ok=True)
    written = {'summary_csv': out_dir / f'{prefix}_summary.csv'}
    write_summary_csv(written['summary_csv'], table)
    plot_links: Dict[str, str] = {}      # relative to the summary (written into out_dir)
    compare = _part(cells, 'compare')
    compare_rows = select(rows, compare)
    if compare_rows:
        methods = list(dict.fromkeys(c.labels['method'] for c in compare))
        conditions = list(dict.fromkeys(c.labels['condition'] for c in compare))
        written['compare_plot'] = box_plots(plots_dir / f'{prefix}_compare.png', compare_rows,
                                            methods, conditions)
        plot_links['compare'] = f'plots/{prefix}_compare.png'
    if any(r['condition'].startswith('tunnel_offset_') for r in table):
        methods = list(dict.fromkeys(c.labels['method'] for c in _part(cells, 'offset')))
        written['offset_plot'] = offset_plot(plots_dir / f'{prefix}_offset.png', table, methods)
        plot_links['offset'] = f'plots/{prefix}_offset.png'
    table20_rows = select(rows, _part(cells, 'table20'))
    if table20_rows:
        written['table20_plot'] = table20_plot(plots_dir / f'{prefix}_table20.png',
                                               table20_rows)
        plot_links['table20'] = f'plots/{prefix}_table20.png'
    text = markdown(cells, rows, table, command, plot_links, wall_note)
    if 'table20' in plot_links:
        text += f"\n![Table 20.1]({plot_links['table20']})\n"
    written['summary_md'] = out_dir / f'{prefix}_summary.md'
    written['summary_md'].write_text(text)
    return written


def load_table(path: pathlib.Path) -> List[Dict[str, str]]:
    """Read a summary CSV back (for tests and the README)."""
    with pathlib.Path(path).open(newline='') as f:
        return list(csv.DictReader(f))


__all__ = ['SUMMARY_COLUMNS', 'write_report', 'summary_table', 'summarise', 'select',
           'load_table', 'markdown']

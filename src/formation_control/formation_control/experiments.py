"""Regenerate the tracer's evaluation results (Table 18.1, Table 20.1, scenario plots).

Usage (from the workspace root, sources or install space on the path)::

    nice python -m formation_control.experiments table18_1 [--runs 30] [--jobs 2]
    nice python -m formation_control.experiments table20_1 [--runs 100] [--jobs 2] \
        [--set NAME=VALUE ...] [--tag _variant]
    nice python -m formation_control.experiments scenarios
    nice python -m formation_control.experiments all

Writes ``results/tracer_table18_1.csv`` (formation, start, runs, success_rate, alpha_mean_pct,
alpha_sd_pct, eps_mean_m, eps_sd_m), ``results/tracer_table20_1.csv`` (height_m, mode, runs,
eps_mean_m, eps_sd_m) with its per-run rows (``tracer_table20_1_runs.csv``) and the paired
3D-minus-2D difference per height (``tracer_table20_1_paired.csv``), and PNG plots under
``results/plots/``. ``--set`` overrides tracer parameters of the Table 20.1 runs and ``--tag``
suffixes their file names (e.g. ``--set scale_centre_includes_flyer=true --tag _flyer_centre``).
Runs are seeded (seed = run index), so the tables are reproducible; they run on ``--jobs``
processes.
"""

from __future__ import annotations

import argparse
import csv
import math
import multiprocessing
import os
import pathlib
import sys
from typing import Dict, Iterable, List, Mapping, Optional, Tuple

import numpy as np

from formation_control.headless import run_mission

#: The four formations of Table 18.1 and the three start recipes of 18.2.1.
TABLE18_FORMATIONS = ('rectangle5_tunnel', 'inverted_v5', 'line3', 'inverted_v3')
TABLE18_STARTS = ('right', 'left', 'scattered')
#: Source heights of Table 20.1 (m).
TABLE20_HEIGHTS = (0.10, 0.15, 0.20, 0.25, 0.30)

TUNNEL_MISSION = {'scenario': 'wind_tunnel', 'params': 'tracer_tunnel', 'duration': 400.0}

#: Table 20.1 (Webots, 20.2): three ground robots, plus the flying robot in the 3D mode.
WEBOTS_3D_MISSION = {'scenario': 'webots_3d', 'params': 'tracer_webots_3d', 'duration': 500.0,
                     'sensor_period': 0.032,
                     # 0.5 m off-centre as Fig 20.1, 10 m downwind (the thesis: ~14 m) to fit
                     # the CPU budget of the 100-run table
                     'start': {'recipe': 'centre', 'x': 9.0, 'offset': 0.0, 'y': 2.5},
                     'flyer_z_limits': [0.15, 0.6]}


def _summary(results: List[dict]) -> Dict[str, float]:
    alpha = np.array([r['alpha'] for r in results if r['reached']], dtype=float)
    eps = np.array([r['epsilon'] for r in results if r['reached']], dtype=float)
    return {
        'runs': len(results),
        'success_rate': float(np.mean([r['success'] for r in results])) if results else math.nan,
        'alpha_mean_pct': float(np.mean(alpha) * 100) if alpha.size else math.nan,
        'alpha_sd_pct': float(np.std(alpha, ddof=1) * 100) if alpha.size > 1 else math.nan,
        'eps_mean_m': float(np.mean(eps)) if eps.size else math.nan,
        'eps_sd_m': float(np.std(eps, ddof=1)) if eps.size > 1 else math.nan,
    }


def _run_one(job: Tuple[Mapping, int]) -> dict:
    mission, seed = job
    result = run_mission(mission, seed)
    keep = ('reached', 'success', 'alpha', 'epsilon', 'time_to_source', 'final_distance',
            'declared_time', 'name')
    return {k: result[k] for k in keep}


def _run_jobs(jobs: List[Tuple[Mapping, int]], n_jobs: int) -> List[dict]:
    if n_jobs <= 1:
        return [_run_one(j) for j in jobs]
    ctx = multiprocessing.get_context('fork')
    with ctx.Pool(n_jobs, initializer=_nice) as pool:
        return pool.map(_run_one, jobs, chunksize=1)


def _nice() -> None:
    try:
        os.nice(10)
    except OSError:
        pass


def _write_csv(path: pathlib.Path, header: Iterable[str], rows: List[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    header = list(header)
    with path.open('w', newline='') as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for row in rows:
            writer.writerow([_fmt(row[h]) for h in header])


def _fmt(value) -> str:
    if isinstance(value, float):
        return f'{value:.6g}'
    return str(value)


def table18_1(runs: int = 30, n_jobs: int = 2, out_dir: pathlib.Path = pathlib.Path('results'),
              formations: Iterable[str] = TABLE18_FORMATIONS,
              starts: Iterable[str] = TABLE18_STARTS) -> List[dict]:
    """Wind-tunnel replica: every formation x start recipe, ``runs`` seeded runs each."""
    jobs, labels = [], []
    for formation in formations:
        for start in starts:
            mission = dict(TUNNEL_MISSION, formation=formation, start={'recipe': start},
                           name=f'{formation}/{start}')
            for seed in range(runs):
                jobs.append((mission, seed))
                labels.append((formation, start))
    results = _run_jobs(jobs, n_jobs)
    rows = []
    for formation in formations:
        for start in starts:
            cell = [r for r, lab in zip(results, labels) if lab == (formation, start)]
            rows.append(dict(formation=formation, start=start, **_summary(cell)))
    _write_csv(out_dir / 'tracer_table18_1.csv',
               ['formation', 'start', 'runs', 'success_rate', 'alpha_mean_pct',
                'alpha_sd_pct', 'eps_mean_m', 'eps_sd_m'], rows)
    return rows


def table20_1(runs: int = 100, n_jobs: int = 2, out_dir: pathlib.Path = pathlib.Path('results'),
              heights: Iterable[float] = TABLE20_HEIGHTS,
              param_overrides: Optional[Mapping] = None, tag: str = '') -> List[dict]:
    """3D evaluation (20.2): per source height, the 2D line vs the line plus a flying robot.

    Both modes run the same seeds, so the runs are paired. Writes the table
    (``tracer_table20_1{tag}.csv``), the per-run rows (``..._runs.csv``) and the paired
    difference of the final errors, 3D minus 2D, per height (``..._paired.csv``).
    """
    jobs, labels = [], []
    for height in heights:
        for mode, formation in (('2d', 'line3'), ('3d', 'line3_flyer')):
            mission = dict(WEBOTS_3D_MISSION, formation=formation,
                           world_overrides={'source_height': height},
                           name=f'{mode}/{height}')
            if param_overrides:
                mission['param_overrides'] = dict(param_overrides)
            for seed in range(runs):
                jobs.append((mission, seed))
                labels.append((height, mode, seed))
    results = _run_jobs(jobs, n_jobs)
    rows = []
    for height in heights:
        for mode in ('2d', '3d'):
            cell = [r for r, lab in zip(results, labels) if lab[:2] == (height, mode)]
            s = _summary(cell)
            rows.append({'height_m': height, 'mode': mode, 'runs': s['runs'],
                         'eps_mean_m': s['eps_mean_m'], 'eps_sd_m': s['eps_sd_m'],
                         'success_rate': s['success_rate']})
    _write_csv(out_dir / f'tracer_table20_1{tag}.csv',
               ['height_m', 'mode', 'runs', 'eps_mean_m', 'eps_sd_m'], rows)
    per_run = [{'height_m': lab[0], 'mode': lab[1], 'seed': lab[2], 'reached': r['reached'],
                'success': r['success'], 'epsilon_m': r['epsilon'],
                'time_to_source_s': r['time_to_source']}
               for r, lab in zip(results, labels)]
    _write_csv(out_dir / f'tracer_table20_1{tag}_runs.csv',
               ['height_m', 'mode', 'seed', 'reached', 'success', 'epsilon_m',
                'time_to_source_s'], per_run)
    _write_csv(out_dir / f'tracer_table20_1{tag}_paired.csv',
               ['height_m', 'pairs', 'diff_mean_m', 'diff_ci_low_m', 'diff_ci_high_m',
                'share_3d_lower'], paired_differences(per_run))
    return rows


def paired_differences(per_run: Iterable[Mapping]) -> List[dict]:
    """Per height: mean of eps_3d - eps_2d over seeds both modes reached, with a 95 % t interval.

    ``share_3d_lower`` is the fraction of those seeds where the 3D error is the smaller one.
    """
    from scipy import stats
    by_key = {(float(r['height_m']), r['mode'], int(r['seed'])):
              dict(r, reached=_truthy(r['reached']), epsilon_m=float(r['epsilon_m']))
              for r in per_run}
    heights = sorted({float(r['height_m']) for r in per_run})
    out = []
    for h in heights:
        seeds = sorted({s for (hh, _, s) in by_key if hh == h})
        diffs = np.array([by_key[(h, '3d', s)]['epsilon_m'] - by_key[(h, '2d', s)]['epsilon_m']
                          for s in seeds
                          if (h, '3d', s) in by_key and (h, '2d', s) in by_key
                          and by_key[(h, '3d', s)]['reached'] and by_key[(h, '2d', s)]['reached']],
                         dtype=float)
        n = diffs.size
        mean = float(np.mean(diffs)) if n else math.nan
        half = (float(stats.t.ppf(0.975, n - 1) * np.std(diffs, ddof=1) / math.sqrt(n))
                if n > 1 else math.nan)
        out.append({'height_m': h, 'pairs': n, 'diff_mean_m': mean,
                    'diff_ci_low_m': mean - half, 'diff_ci_high_m': mean + half,
                    'share_3d_lower': float(np.mean(diffs < 0.0)) if n else math.nan})
    return out


def main(argv: List[str] = None) -> int:
    """Command-line entry point (see the module docstring)."""
    parser = argparse.ArgumentParser(prog='python -m formation_control.experiments',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('what', choices=('table18_1', 'table20_1', 'scenarios', 'all'))
    parser.add_argument('--runs', type=int, default=None,
                        help='runs per cell (default 30 for Table 18.1, 100 for Table 20.1)')
    parser.add_argument('--jobs', type=int, default=2, help='worker processes (default 2)')
    parser.add_argument('--out', type=pathlib.Path, default=pathlib.Path('results'))
    parser.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                        help='tracer parameter override for table20_1 (YAML value), repeatable')
    parser.add_argument('--tag', default='',
                        help='suffix of the table20_1 output files (e.g. _flyer_centre)')
    args = parser.parse_args(argv)
    if args.set and args.what != 'table20_1':
        parser.error('--set and --tag apply to table20_1 only')
    if args.what in ('table18_1', 'all'):
        for row in table18_1(args.runs or 30, args.jobs, args.out):
            print(_row_text(row))
    if args.what in ('table20_1', 'all'):
        overrides = _parse_sets(parser, args.set)
        for row in table20_1(args.runs or 100, args.jobs, args.out,
                             param_overrides=overrides, tag=args.tag):
            print(_row_text(row))
    if args.what in ('scenarios', 'all'):
        from formation_control.plots import scenario_plots
        for path in scenario_plots(args.out / 'plots'):
            print(path)
    return 0


def _truthy(value) -> bool:
    """A per-run flag as written (bool) or read back from CSV ('True'/'False')."""
    return value if isinstance(value, bool) else str(value).strip().lower() == 'true'


def _parse_sets(parser: argparse.ArgumentParser, items: List[str]) -> Dict[str, object]:
    import yaml
    out = {}
    for item in items:
        name, sep, value = item.partition('=')
        if not sep or not name:
            parser.error(f'--set {item!r}: expected NAME=VALUE')
        out[name.strip()] = yaml.safe_load(value)
    return out


def _row_text(row: Mapping) -> str:
    return ' '.join(f'{k}={_fmt(v)}' for k, v in row.items())


if __name__ == '__main__':
    sys.exit(main())

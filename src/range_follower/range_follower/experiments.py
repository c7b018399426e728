"""Regenerate the follower results: ``results/follower.csv`` and the plots in ``results/plots``.

Usage (from the workspace root)::

    tools/bootstrap.sh
    nice tools/with_env.sh python -m range_follower.experiments [--runs 5] [--jobs 2] [--quick]

(the console script ``follower_experiments`` is installed in ``install/range_follower/lib/
range_follower``, i.e. ``ros2 run range_follower follower_experiments``). Seeds are
``0 .. runs-1`` for every row, so the CSV is reproducible. ``--quick`` (2 runs, no Part V
scaled variant) is for a smoke check only.

Rows of ``results/follower.csv`` (columns fixed by issue 6)::

    scenario, loss_rate, runs, delta_straight_p95_m, delta_turn_max_m, eps_mean_m,
    eps_sd_m, in_formation_fraction

- ``simplified``: 12.1 (unicycle, continuous noiseless ranges, heading from range rates);
  deterministic, so one run.
- ``full``: 12.2 with the thesis's filters, per-reception acoustic loss ``loss_rate``
  (0, 0.1, 0.2, 0.3; a ranging exchange needs two receptions, so the exchange loss is about
  1 - (1 - loss_rate)^2: 19 %, 36 %, 51 %, reported per run in ``follower_runs.csv``).
- ``full_compensated``: the same with ``own_motion_compensation`` (deviation, see
  :meth:`range_follower.core.follower.FollowerCore._update_rate_inputs`).
- ``full_outliers`` / ``full_compensated_outliers``: 5 % of receptions take a multipath path
  2-20 m longer (the world's defaults), i.e. ~10 % of ranges are 1-10 m too long.
- ``full_outlier_burst`` / ``full_compensated_outlier_burst``: every reception between 300 s
  and 330 s takes a path 10-40 m longer (burst: ranges 5-20 m too long), otherwise clean.
- ``sideways``: 13.1 (in-line leaders, follower 10 m to the right); epsilon/delta are the
  along/cross-track errors p_eps/p_delta.
- ``part5`` / ``part5_scaled``: Fig 25.3, tracer leaders on the freshwater plume, runs = the
  three starting offsets; ``delta_straight_p95_m`` is the 95th percentile of |delta| after
  60 s (no legs there), ``delta_turn_max_m`` is empty, and ``in_formation_fraction`` is the
  fraction of samples with the follower behind the leaders' baseline. ``part5_scaled`` uses
  the scale adjustment (26.1) with s_cw piggybacked on the replies; ``part5_scw_max_1.7``
  keeps the thesis follower but caps the leaders' s_cw at 1.7, below the (24.16) bound of
  2 sqrt(1 - (0.5/10)^2) = 1.997 at which the follower's up-flow offset shrinks to ~0.

Aggregation over runs: ``delta_straight_p95_m`` and ``eps_sd_m`` are the mean of the per-run
values, ``delta_turn_max_m`` the maximum, ``eps_mean_m`` and ``in_formation_fraction`` the
mean. Metric definitions: :mod:`range_follower.headless`.
"""

from __future__ import annotations

import argparse
import csv
import math
import multiprocessing
import os
import pathlib
import sys
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

CSV_COLUMNS = ('scenario', 'loss_rate', 'runs', 'delta_straight_p95_m', 'delta_turn_max_m',
               'eps_mean_m', 'eps_sd_m', 'in_formation_fraction')
RUN_COLUMNS = ('scenario', 'loss_rate', 'seed', 'delta_straight_p95_m', 'delta_turn_max_m',
               'eps_mean_m', 'eps_sd_m', 'in_formation_fraction', 'exchange_loss_fraction',
               'replies_missing', 'outliers_rejected', 'following_throughout')
COMPENSATED = {'own_motion_compensation': True}
BURST = {'start': 300.0, 'end': 330.0}
PART5_OFFSETS = (-8.0, 0.0, 8.0)
PART5_VARIANTS = {
    'part5': {},                                                   # thesis 25: fixed d
    'part5_scaled': {'follower': {'scale_adjustment': True}},      # (26.1)
    'part5_scw_max_1.7': {'tracer_overrides': {'crosswind_scale_max': 1.7}},
}


def row_specs(quick: bool = False) -> List[Tuple[str, float, Dict[str, Any]]]:
    """Return (scenario label, loss rate, mission) for every CSV row."""
    specs: List[Tuple[str, float, Dict[str, Any]]] = [('simplified', 0.0,
                                                       {'scenario': 'simplified'})]
    for label, follower in (('full', {}), ('full_compensated', COMPENSATED)):
        for loss in (0.0, 0.1, 0.2, 0.3):
            specs.append((label, loss, {'scenario': 'full', 'loss_rate': loss,
                                        'follower': follower}))
    for label, follower in (('full', {}), ('full_compensated', COMPENSATED)):
        specs.append((f'{label}_outliers', 0.0, {'scenario': 'full', 'follower': follower,
                                                 'outlier_probability': 0.05}))
        specs.append((f'{label}_outlier_burst', 0.0, {'scenario': 'full',
                                                      'follower': follower,
                                                      'outlier_burst': BURST,
                                                      'outlier_min': 10.0,
                                                      'outlier_max': 40.0}))
    specs.append(('sideways', 0.0, {'scenario': 'sideways'}))
    if quick:
        specs = [s for s in specs if s[1] in (0.0, 0.2)]
    return specs


def _run_one(job: Tuple[str, float, Dict[str, Any], int, bool]) -> Dict[str, Any]:
    label, loss, mission, seed, record = job
    if label.startswith('part5'):
        from range_follower.part5 import run_mission as run_part5
        result = run_part5(mission, seed=seed)
        if not record:
            result.pop('samples', None)
            result.pop('field', None)
    else:
        from range_follower.headless import run_mission
        result = run_mission({**mission, 'record': record}, seed=seed)
        result.pop('mission', None)
        result.pop('path', None)
    result['scenario'] = label
    result['loss_rate'] = loss
    return result


def _aggregate(label: str, loss: float, results: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
    def values(key):
        return np.array([r.get(key, math.nan) for r in results], dtype=float)

    if label.startswith('part5'):
        return {'scenario': label, 'loss_rate': loss, 'runs': len(results),
                'delta_straight_p95_m': float(np.nanmean(values('delta_abs_p95_m'))),
                'delta_turn_max_m': math.nan,
                'eps_mean_m': float(np.nanmean(values('eps_mean_m'))),
                'eps_sd_m': float(np.nanmean(values('eps_sd_m'))),
                'in_formation_fraction': float(np.nanmean(values('following_fraction')))}
    return {'scenario': label, 'loss_rate': loss, 'runs': len(results),
            'delta_straight_p95_m': float(np.nanmean(values('delta_straight_p95_m'))),
            'delta_turn_max_m': float(np.nanmax(values('delta_turn_max_m'))),
            'eps_mean_m': float(np.nanmean(values('eps_mean_m'))),
            'eps_sd_m': float(np.nanmean(values('eps_sd_m'))),
            'in_formation_fraction': float(np.nanmean(values('in_formation_fraction')))}


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return '' if math.isnan(value) else f'{value:.4f}'
    return str(value)


def write_csv(path: pathlib.Path, rows: Sequence[Dict[str, Any]], columns: Sequence[str]
              ) -> None:
    """Write ``rows`` with ``columns`` to ``path`` (floats with 4 decimals, NaN empty)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, 'w', newline='') as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        for row in rows:
            writer.writerow([_fmt(row.get(c, math.nan)) for c in columns])


# ---------------------------------------------------------------------- plots
def _trajectory_axes(ax, samples, every: float = 40.0, sideways: bool = False) -> None:
    t = np.array([s['t'] for s in samples])
    for key, colour, label in (('a', 'tab:blue', 'leader A'), ('b', 'tab:cyan', 'leader B'),
                               ('f', 'tab:red', 'follower')):
        x = np.array([s[f'x_{key}'] for s in samples])
        y = np.array([s[f'y_{key}'] for s in samples])
        ax.plot(x, y, color=colour, lw=1.0, label=label)
        marks = np.isclose(np.mod(t + 1e-6, every), 0.0, atol=0.3)
        ax.plot(x[marks], y[marks], 'o', color=colour, ms=3)
    for s in samples:
        if abs(math.fmod(s['t'] + 1e-6, every)) < 0.3:
            ax.plot([s['x_a'], s['x_b'], s['x_f'], s['x_a']],
                    [s['y_a'], s['y_b'], s['y_f'], s['y_a']], color='0.6', lw=0.5)
    ax.set_aspect('equal')
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    ax.legend(loc='best', fontsize=7)


def plot_all(out: pathlib.Path, recorded: Dict[str, Dict[str, Any]],
             rows: Sequence[Dict[str, Any]], part5: Dict[str, List[Dict[str, Any]]]) -> List[str]:
    """Write the figures; return their file names."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    out.mkdir(parents=True, exist_ok=True)
    written = []

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(out / name, dpi=120)
        plt.close(fig)
        written.append(name)

    sim = recorded.get('simplified')
    if sim:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
        _trajectory_axes(axes[0], sim['samples'])
        axes[0].set_title('Fig 12.1a (simplified): trajectories, positions every 40 s')
        t = [s['t'] for s in sim['samples']]
        axes[1].plot(t, [s['z_a'] for s in sim['samples']], label='$z_2$ (A)')
        axes[1].plot(t, [s['z_b'] for s in sim['samples']], label='$z_3$ (B)')
        axes[1].axhline(13.0, color='k', lw=0.5)
        axes[1].set_xlabel('t (s)')
        axes[1].set_ylabel('range (m)')
        axes[1].set_title('Fig 12.1b: distances to the leaders')
        axes[1].legend()
        save(fig, 'fig12_1_simplified.png')
    full = recorded.get('full')
    if full:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
        _trajectory_axes(axes[0], full['samples'])
        axes[0].set_title('Fig 12.2a (full, MEDUSA, acoustic): trajectories')
        t = [s['t'] for s in full['samples']]
        axes[1].plot(t, [s['eps'] for s in full['samples']], label=r'$\epsilon$')
        axes[1].plot(t, [s['delta'] for s in full['samples']], label=r'$\delta$')
        axes[1].axhline(0.0, color='k', lw=0.5)
        axes[1].set_xlabel('t (s)')
        axes[1].set_ylabel('error (m)')
        axes[1].set_title('Fig 12.2b: common- and differential-mode errors')
        axes[1].legend()
        save(fig, 'fig12_2_full.png')
    lossy = recorded.get('full_loss')
    if lossy:
        samples, events = lossy['samples'], lossy['events']
        t = np.array([s['t'] for s in samples])
        fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        axes[0].plot(t, [s['z_a'] for s in samples], 'b-', lw=1, label='$z_2$ true')
        axes[0].plot(t, [s['range_a_hat'] for s in samples], 'b--', lw=1,
                     label=r'$\hat z_2$ (KF)')
        axes[0].plot(t, [s['z_b'] for s in samples], 'g-', lw=1, label='$z_3$ true')
        axes[0].plot(t, [s['range_b_hat'] for s in samples], 'g--', lw=1,
                     label=r'$\hat z_3$ (KF)')
        for leader, colour in (('leader_a', 'b'), ('leader_b', 'g')):
            pts = [(e['t'], e['range']) for e in events
                   if e['event'] == 'range' and e['leader'] == leader]
            if pts:
                axes[0].plot(*zip(*pts), '.', color=colour, ms=3)
        axes[0].set_ylabel('range (m)')
        axes[0].set_title('Fig 12.4a-like (20 % loss, compensated): true vs estimated ranges'
                          ' (dots: acoustic ranges received)')
        axes[0].legend(fontsize=7, ncol=2)
        axes[1].plot(t, [s['speed_f'] for s in samples], 'k-', lw=1, label='v (m/s)')
        axes[1].plot(t, np.unwrap([s['yaw_f'] for s in samples]), 'r-', lw=1,
                     label=r'$\psi$ follower')
        axes[1].plot(t, np.unwrap([s['yaw_a'] for s in samples]), 'b:', lw=1,
                     label=r'$\psi_2$')
        axes[1].plot(t, np.unwrap([s['yaw_b'] for s in samples]), 'g:', lw=1,
                     label=r'$\psi_3$')
        received = [(e['t'], e['heading']) for e in events
                    if e['event'] == 'range' and math.isfinite(e.get('heading', math.nan))]
        if received:
            rt, rh = zip(*received)
            axes[1].plot(rt, np.unwrap(rh), 'm.', ms=3, label=r'$\psi_f$ received')
        axes[1].set_xlabel('t (s)')
        axes[1].set_ylabel('speed (m/s) / heading (rad)')
        axes[1].set_title('Fig 12.4b-like: follower speed and heading, leader headings')
        axes[1].legend(fontsize=7, ncol=3)
        save(fig, 'fig12_4_estimates.png')
    side = recorded.get('sideways')
    if side:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
        _trajectory_axes(axes[0], side['samples'])
        axes[0].set_title('Fig 13.1-like: follower right of two in-line leaders')
        t = [s['t'] for s in side['samples']]
        axes[1].plot(t, [s['eps'] for s in side['samples']], label=r'$p_\epsilon$')
        axes[1].plot(t, [s['delta'] for s in side['samples']], label=r'$p_\delta$')
        axes[1].axhline(0.0, color='k', lw=0.5)
        axes[1].set_xlabel('t (s)')
        axes[1].set_ylabel('error (m)')
        axes[1].set_title('along- and cross-track errors (13.1-13.2)')
        axes[1].legend()
        save(fig, 'fig13_1_sideways.png')
    sweep = [r for r in rows if r['scenario'] in ('full', 'full_compensated')]
    if sweep:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for label, marker in (('full', 'o-'), ('full_compensated', 's-')):
            rs = sorted((r for r in sweep if r['scenario'] == label),
                        key=lambda r: r['loss_rate'])
            loss = [100 * r['loss_rate'] for r in rs]
            axes[0].plot(loss, [r['in_formation_fraction'] for r in rs], marker, label=label)
            axes[1].plot(loss, [r['delta_straight_p95_m'] for r in rs], marker, label=label)
        axes[0].set_xlabel('per-reception acoustic loss (%)')
        axes[0].set_ylabel('in-formation fraction')
        axes[1].set_xlabel('per-reception acoustic loss (%)')
        axes[1].set_ylabel(r'$|\delta|$ p95 on straight legs (m)')
        axes[0].legend()
        axes[1].legend()
        save(fig, 'loss_sweep.png')
    for label, results in part5.items():
        if not results:
            continue
        fig, axes = plt.subplots(1, len(results), figsize=(5 * len(results), 3.2))
        for ax, result in zip(np.atleast_1d(axes), results):
            field = result['field']
            ax.contourf(field['x'], field['y'], np.array(field['salinity']), levels=20,
                        cmap='Blues_r')
            s = result['samples']
            for key, colour in (('a', 'red'), ('b', 'red'), ('f', 'green')):
                ax.plot([p[f'x_{key}'] for p in s], [p[f'y_{key}'] for p in s], color=colour,
                        lw=1)
            ax.plot(*result['source'][:2], 'k*', ms=8)
            ax.set_title(f"start offset {result['start_offset']:+.0f} m, behind "
                         f"{100 * result['following_fraction']:.0f} %", fontsize=9)
            ax.set_aspect('equal')
            ax.set_xlabel('x (m)')
        np.atleast_1d(axes)[0].set_ylabel('y (m)')
        fig.suptitle(f'Fig 25.3-like ({label}): leaders red, follower green, salinity field')
        save(fig, f'fig25_3_{label}.png')
    return written


# ---------------------------------------------------------------------- main
def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run every row, write the CSVs and plots; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=5, help='seeds per stochastic row')
    parser.add_argument('--jobs', type=int, default=2, help='worker processes')
    parser.add_argument('--out', default='results', help='output directory')
    parser.add_argument('--quick', action='store_true', help='2 runs, fewer rows')
    parser.add_argument('--no-plots', action='store_true')
    parser.add_argument('--no-part5', action='store_true', help='skip the Part V rows')
    args = parser.parse_args(argv)
    runs = 2 if args.quick else args.runs
    if runs < 1 or args.jobs < 1:
        parser.error('--runs and --jobs must be >= 1')
    out = pathlib.Path(args.out)
    jobs = []
    for label, loss, mission in row_specs(args.quick):
        seeds = [0] if label == 'simplified' else list(range(runs))
        for seed in seeds:
            record = seed == 1 and (label in ('full', 'sideways') and loss == 0.0
                                    and 'outlier' not in label
                                    or (label == 'full_compensated' and loss == 0.2))
            record = record or (label == 'simplified')
            jobs.append((label, loss, mission, seed, record))
    part5_labels = [] if args.no_part5 else (['part5'] if args.quick else
                                             list(PART5_VARIANTS))
    for label in part5_labels:
        for offset in PART5_OFFSETS:
            jobs.append((label, 0.0, {'start_offset': offset, **PART5_VARIANTS[label]}, 1,
                         not args.no_plots))
    started = time.monotonic()
    print(f'[experiments] {len(jobs)} missions on {args.jobs} worker(s)', flush=True)
    if args.jobs == 1:
        results = [_run_one(job) for job in jobs]
    else:
        with multiprocessing.get_context('spawn').Pool(args.jobs) as pool:
            results = pool.map(_run_one, jobs, chunksize=1)
    print(f'[experiments] done in {time.monotonic() - started:.0f} s', flush=True)
    rows, per_run, recorded = [], [], {}
    part5: Dict[str, List[Dict[str, Any]]] = {label: [] for label in part5_labels}
    keys = []
    for job, result in zip(jobs, results):
        key = (job[0], job[1])
        if key not in keys:
            keys.append(key)
        if job[0].startswith('part5'):
            part5[job[0]].append(result)
            per_run.append({**result, 'delta_straight_p95_m': result['delta_abs_p95_m'],
                            'in_formation_fraction': result['following_fraction'],
                            'following_throughout': result['following_fraction'] == 1.0})
            continue
        per_run.append(result)
        if 'samples' in result:
            name = {('full', 0.0): 'full', ('full_compensated', 0.2): 'full_loss',
                    ('sideways', 0.0): 'sideways',
                    ('simplified', 0.0): 'simplified'}.get(key)
            if name:
                recorded[name] = result
    for label, loss in keys:
        group = [r for r in per_run if r['scenario'] == label and r['loss_rate'] == loss]
        rows.append(_aggregate(label, loss, group))
    write_csv(out / 'follower.csv', rows, CSV_COLUMNS)
    write_csv(out / 'follower_runs.csv', per_run, RUN_COLUMNS)
    print(f'[experiments] wrote {out / "follower.csv"} and {out / "follower_runs.csv"}')
    if not args.no_plots:
        names = plot_all(out / 'plots', recorded, rows, part5)
        print(f'[experiments] plots: {", ".join(names)}')
    for row in rows:
        print('  ' + ', '.join(f'{c}={_fmt(row[c])}' for c in CSV_COLUMNS))
    return 0


if __name__ == '__main__':
    os.environ.setdefault('MPLBACKEND', 'Agg')
    sys.exit(main())

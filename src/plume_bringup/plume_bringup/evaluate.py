"""Monte Carlo evaluation entry point: ``make eval`` / ``make eval-quick``.

Usage (from the workspace root)::

    nice -n 10 python -m plume_bringup.evaluate --standard [--seeds 100] [--workers 2]
    nice -n 10 python -m plume_bringup.evaluate --quick
    python -m plume_bringup.evaluate --report-only      # regenerate tables from the CSV

``--standard`` writes ``results/eval_runs.csv`` (per run, appended, resumable),
``results/eval_summary.csv``, ``results/eval_summary.md`` and ``results/plots/eval_*.png``;
``--quick`` writes the same files with the ``eval_quick`` prefix. Rerunning with the same
output skips the runs already in the per-run CSV. ``--max-runs N`` stops after N new runs
(the sweep is ordered seed-major, so a partial sweep stays balanced).
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time
from typing import List, Optional

from plume_bringup.evaluation import sweeps as sw
from plume_bringup.evaluation.harness import done_ids, run_sweep
from plume_bringup.evaluation.report import write_report


def main(argv: Optional[List[str]] = None) -> int:
    """Run the selected sweep, then write the summary CSV, markdown and plots."""
    parser = argparse.ArgumentParser(prog='python -m plume_bringup.evaluate',
                                     description=__doc__.split('\n')[0])
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument('--standard', action='store_true', help='the full sweep (make eval)')
    mode.add_argument('--quick', action='store_true', help='a few runs (make eval-quick)')
    parser.add_argument('--report-only', action='store_true',
                        help='do not run anything; regenerate the report from the CSV')
    parser.add_argument('--seeds', type=int, default=100,
                        help='runs per configuration of --standard (default 100)')
    parser.add_argument('--workers', type=int, default=2, help='worker processes (default 2)')
    parser.add_argument('--nice', type=int, default=10, help='worker niceness increment')
    parser.add_argument('--max-runs', type=int, default=None,
                        help='run at most this many new runs, then report')
    parser.add_argument('--out', type=pathlib.Path, default=pathlib.Path('results'),
                        help='output directory (default results/)')
    parser.add_argument('--only', choices=('compare', 'offset', 'table20'), action='append',
                        help='restrict to these experiments (repeatable)')
    args = parser.parse_args(argv)

    if args.quick:
        sweeps, prefix, command = sw.quick(), 'eval_quick', 'make eval-quick'
    else:
        sweeps, prefix, command = sw.standard(args.seeds), 'eval', 'make eval'
    if args.only:
        sweeps = {k: v for k, v in sweeps.items() if k in args.only}
    runs_csv = args.out / f'{prefix}_runs.csv'
    ordered = sw.interleave(list(sweeps.values()))
    started = time.monotonic()
    if not args.report_only:
        if args.max_runs is not None:
            finished = done_ids(runs_csv)
            pending = [s for s in ordered if s.run_id not in finished]
            ordered = pending[:max(args.max_runs, 0)]
        counts = run_sweep(ordered, runs_csv, workers=args.workers, nice=args.nice)
        print(f"runs: {counts['ran']} new, {counts['skipped']} already done, "
              f"{counts['errors']} errors -> {runs_csv}", file=sys.stderr)
    elapsed = time.monotonic() - started
    note = '' if args.report_only else f'last invocation {elapsed:.0f} s wall time'
    written = write_report(sweeps, runs_csv, args.out, prefix, command, note)
    for path in written.values():
        print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())

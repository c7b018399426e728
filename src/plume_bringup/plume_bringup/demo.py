"""``make demo``: the main job.

Runs the default mission (the wind-tunnel rectangle of five, ``config/missions/
tunnel_rectangle5.yaml``) in the ROS graph through the launcher, as fast as the slowest node
allows, records it, analyses the bag and prints the result. The last lines are machine
readable::

    bag: PATH
    plots: PATH
    alpha: X        # distance overhead of the formation centroid, % (18.2.2)
    eps_m: Y        # final crosswind error of the centroid, m (18.2.2)
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys


def main(argv=None) -> int:
    """Launch, record, analyse and print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--mission', default='tunnel_rectangle5')
    parser.add_argument('--seed', type=int, default=None)
    parser.add_argument('--real-time-factor', type=float, default=0.0,
                        help='0 = as fast as possible')
    parser.add_argument('--bag-dir', default='bags')
    args = parser.parse_args(argv)

    from plume_bringup import analyze, launcher
    summary_file = pathlib.Path(args.bag_dir) / 'last_demo_summary.json'
    summary_file.parent.mkdir(parents=True, exist_ok=True)
    launch_args = [args.mission, '--real-time-factor', str(args.real_time_factor),
                   '--bag-dir', args.bag_dir, '--json', str(summary_file)]
    if args.seed is not None:
        launch_args += ['--seed', str(args.seed)]
    code = launcher.main(launch_args)
    if not summary_file.exists():
        print('demo: the launcher wrote no summary', file=sys.stderr)
        return code or 1
    summary = json.loads(summary_file.read_text())
    bag = pathlib.Path(summary['bag'])
    result = analyze.analyse(bag)
    print()
    print(f'mission: {args.mission}  ({summary["reason"]}; {summary["sim_time"]:.1f} s sim in '
          f'{summary["wall_time"]:.1f} s wall, RTF {summary["real_time_factor"]:.1f})')
    print(f'success: {result.get("success")}  time to source: '
          f'{_fmt(result.get("time_to_source_s"))} s  '
          f'team path: {_fmt(result.get("team_path_length_m"))} m')
    print(f'bag: {bag}')
    print(f'plots: {result.get("plots")}')
    print(f'alpha: {_fmt(result.get("alpha_pct"), 3)}')
    print(f'eps_m: {_fmt(result.get("eps_m"), 4)}')
    return code


def _fmt(value, digits: int = 2) -> str:
    if value is None:
        return 'nan'
    try:
        return f'{float(value):.{digits}f}'
    except (TypeError, ValueError):
        return str(value)


if __name__ == '__main__':
    sys.exit(main())

"""``make missions``: run every mission in ``config/missions`` through the launcher, analyse it.

Each mission runs in the ROS graph (world, drivers, controllers, recorder), its bag is opened
with both rosbags' AnyReader and the mcap reader, and one row per mission goes to
``results/missions.csv`` (mission, reason, sim time, wall time, real-time factor, α, ε,
success, topics recorded, messages); naming missions re-runs only those and replaces their
rows. ``--duration S`` caps every mission (quick check).
"""

from __future__ import annotations

import argparse
import csv
import json
import pathlib
import sys
import tempfile
from typing import Dict, List

FIELDS = ['mission', 'exit_code', 'reason', 'sim_time_s', 'wall_time_s', 'real_time_factor',
          'alpha_pct', 'eps_m', 'success', 'follower_eps_mean_m', 'follower_delta_p95_m',
          'topics', 'messages', 'bag']


def bag_counts(bag: pathlib.Path) -> Dict[str, int]:
    """Open all segments with AnyReader and mcap; return topic -> message count."""
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader

    from plume_bringup.recorder import segment_paths
    segments = segment_paths(bag)
    counts: Dict[str, int] = {}
    with AnyReader(segments) as reader:
        for connection, _, _ in reader.messages():
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    via_mcap = 0
    for segment in segments:
        with open(next(segment.glob('*.mcap')), 'rb') as handle:
            via_mcap += sum(1 for _ in make_reader(handle).iter_messages())
    if via_mcap != sum(counts.values()):
        raise RuntimeError(f'{bag}: mcap reader saw {via_mcap} messages, rosbags '
                           f'{sum(counts.values())}')
    return counts


def run(missions: List[pathlib.Path], bag_dir: pathlib.Path, duration=None) -> List[Dict]:
    """Run and analyse each mission; return the rows."""
    from plume_bringup import analyze, launcher
    rows = []
    for path in missions:
        summary_path = bag_dir / f'{path.stem}.summary.json'
        args = [str(path), '--bag-dir', str(bag_dir), '--json', str(summary_path),
                '--progress-period', '10']
        if duration:
            args += ['--duration', str(duration)]
        print(f'=== {path.stem}', flush=True)
        code = launcher.main(args)
        row = {'mission': path.stem, 'exit_code': code}
        if summary_path.exists():
            summary = json.loads(summary_path.read_text())
            row.update(reason=summary['reason'], sim_time_s=round(summary['sim_time'], 1),
                       wall_time_s=round(summary['wall_time'], 1),
                       real_time_factor=round(summary['real_time_factor'], 2),
                       bag=summary['bag'])
            bag = pathlib.Path(summary['bag'])
            counts = bag_counts(bag)
            row.update(topics=len(counts), messages=sum(counts.values()))
            result = analyze.analyse(bag)
            row.update({k: result.get(k) for k in ('alpha_pct', 'eps_m', 'success')})
            followers = result.get('followers', {})
            if followers:
                stats = next(iter(followers.values()))
                row.update(follower_eps_mean_m=stats['eps_mean_m'],
                           follower_delta_p95_m=stats['delta_abs_p95_m'])
        rows.append(row)
        print(json.dumps(row, default=str), flush=True)
    return rows


def main(argv=None) -> int:
    """Run the missions; exit non-zero if any launcher run failed."""
    from plume_bringup.mission import config_root
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('missions', nargs='*', help='mission names (default: all)')
    parser.add_argument('--duration', type=float, help='s, cap every mission')
    parser.add_argument('--bag-dir', help='default: a temporary folder')
    parser.add_argument('--out', default='results/missions.csv')
    args = parser.parse_args(argv)
    folder = config_root() / 'missions'
    missions = [folder / f'{m}.yaml' for m in args.missions] if args.missions else \
        sorted(folder.glob('*.yaml'))
    bag_dir = pathlib.Path(args.bag_dir or tempfile.mkdtemp(prefix='missions_'))
    bag_dir.mkdir(parents=True, exist_ok=True)
    rows = run(missions, bag_dir, args.duration)
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if args.missions and out.exists():      # a subset: replace only those rows
        with open(out, newline='') as handle:
            kept = {r['mission']: r for r in csv.DictReader(handle)}
        kept.update({r['mission']: r for r in rows})
        rows = [kept[name] for name in sorted(kept)]
    with open(out, 'w', newline='') as handle:
        writer = csv.DictWriter(handle, fieldnames=FIELDS, extrasaction='ignore')
        writer.writeheader()
        writer.writerows(rows)
    print(f'missions: {out}')
    return 0 if all(r['exit_code'] == 0 for r in rows) else 1


if __name__ == '__main__':
    sys.exit(main())

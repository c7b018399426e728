"""World benchmarks (``python -m plume_sim.bench``, called by ``make bench``).

Prints and merges into ``results/bench.json``:

* ``world_headless_steps_per_s`` and ``world_headless_rtf``: the 5-robot wind-tunnel world
  alone (plume filled, robots driving, odour and flow queried at every robot every step), no
  DDS; ``world_headless_rtf_per_cpu_s`` divides by the CPU time the process got instead of
  the wall time (the machine is shared: this is the cost of the world itself).
* ``conc_queries_per_s_<n>filaments``: concentration point queries per second (batches of
  ``--batch`` points near the plume) against ``n`` filaments;
  ``conc_calls_per_s_5points_<n>filaments``: calls per second for five points (one robot team).
* ``world_node_rtf_5robots``: the world node in-process with 5 Kheperas at real-time factor 0
  (as fast as possible), sim seconds per wall second, every topic published.
* ``world_node_rtf1_achieved_5robots``: the same at real-time factor 1 (should be ~1.0).

Timings are wall-clock measurements of this machine; they are not tests.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time
from typing import Dict

import numpy as np

from plume_sim.core.plume import FilamentIndex
from plume_sim.core.world import World

FIVE_ROBOTS = [{'name': f'k{i + 1}', 'platform': 'khepera4',
                'start': {'x': 0.7 + 0.3 * (i % 2), 'y': 1.3 + 0.3 * i, 'z': 0.0, 'yaw': 0.0}}
               for i in range(5)]


def bench_headless(seconds: float = 20.0, repeats: int = 3) -> Dict[str, float]:
    """Time the headless 5-robot wind-tunnel world; best of ``repeats`` runs of ``seconds``.

    The best run is reported because the machine is shared: slower runs measure the other
    processes, not the world.
    """
    runs = [_headless_once(seconds) for _ in range(max(1, repeats))]
    return max(runs, key=lambda r: r['world_headless_rtf'])


def _headless_once(seconds: float) -> Dict[str, float]:
    world = World.from_config({'scenario': 'wind_tunnel'}, FIVE_ROBOTS, seed=1)
    for _ in range(int(20.0 / world.dt)):            # fill the plume first
        world.step()
    steps = int(seconds / world.dt)
    points = np.zeros((5, 3))
    start = time.perf_counter()
    cpu_start = time.process_time()
    for k in range(steps):
        for i, name in enumerate(world.robot_names):
            world.command_twist(name, 0.07, 0.05 * np.sin(0.01 * k + i))
            points[i] = world.pose(name)[:3] + (0.0, 0.0, 0.05)
        world.concentration(points)                  # what the odour sensors ask each step
        world.flow(points)
        world.step()
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    return {'world_headless_steps_per_s': steps / wall,
            'world_headless_rtf': steps * world.dt / wall,
            'world_headless_rtf_per_cpu_s': steps * world.dt / cpu,
            'world_headless_filaments': float(world.plume.count)}


def bench_concentration(counts=(500, 2000, 8000), batch: int = 100,
                        seconds: float = 1.0) -> Dict[str, float]:
    """Concentration queries per second for snapshots of ``counts`` filaments."""
    rng = np.random.default_rng(0)
    out = {}
    for n in counts:
        # a plume-like band 14 m long, spreading to +-0.5 m, widths 0.1-0.2 m
        x = rng.uniform(0.0, 14.0, n)
        spread = 0.05 + 0.03 * (14.0 - x)
        pos = np.column_stack([x, 1.9 + rng.normal(size=n) * spread,
                               np.abs(rng.normal(size=n) * spread)])
        widths = rng.uniform(0.1, 0.2, n)
        queries = np.column_stack([rng.uniform(0, 14, batch), 1.9 + rng.normal(size=batch) * 0.4,
                                   np.full(batch, 0.05)])
        calls = 0
        start = time.perf_counter()
        while time.perf_counter() - start < seconds:
            FilamentIndex(pos, widths).kernel_sum(queries)   # index rebuilt, as per snapshot
            calls += 1
        wall = time.perf_counter() - start
        out[f'conc_queries_per_s_{n}filaments'] = calls * batch / wall
        # one call for five robots (what the world answers every step): the dense path
        calls = 0
        start = time.perf_counter()
        while time.perf_counter() - start < seconds / 2:
            FilamentIndex(pos, widths).kernel_sum(queries[:5])
            calls += 1
        out[f'conc_calls_per_s_5points_{n}filaments'] = calls / (time.perf_counter() - start)
    return out


def bench_node(real_time_factor: float, wall_seconds: float = 5.0) -> float:
    """Run the world node in-process; return achieved sim seconds per wall second."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from plume_sim.world_node import WorldNode
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        specs = [f"{r['name']} khepera4 {r['start']['x']} {r['start']['y']} 0 0"
                 for r in FIVE_ROBOTS]
        node = WorldNode(context=context, parameter_overrides=[
            Parameter('robots', value=specs),
            Parameter('real_time_factor', value=float(real_time_factor))])
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        # warm up (plume filling) for 1 s of wall, then measure
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        t0, w0 = node.world.t, time.monotonic()
        while time.monotonic() - w0 < wall_seconds:
            executor.spin_once(timeout_sec=0.01)
        rate = (node.world.t - t0) / (time.monotonic() - w0)
        executor.shutdown()
        node.destroy_node()
        return rate
    finally:
        rclpy.try_shutdown(context=context)


def merge(path: pathlib.Path, results: Dict[str, float]) -> None:
    """Merge ``results`` into the JSON file at ``path`` (created if missing)."""
    data = {}
    if path.exists():
        try:
            data = json.loads(path.read_text())
        except json.JSONDecodeError:
            data = {}
    data.update({k: round(float(v), 3) for k, v in results.items()})
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + '\n')


def main(argv=None) -> None:
    """Run the benchmarks, print them and merge them into the results file."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--output', default='results/bench.json')
    parser.add_argument('--headless-seconds', type=float, default=20.0,
                        help='sim seconds of each headless run (best of 3 is reported)')
    parser.add_argument('--node-seconds', type=float, default=5.0,
                        help='wall seconds of each node run')
    parser.add_argument('--batch', type=int, default=100, help='points per query batch')
    parser.add_argument('--no-node', action='store_true', help='skip the ROS node runs')
    args = parser.parse_args(argv)
    results = {}
    results.update(bench_headless(args.headless_seconds))
    results.update(bench_concentration(batch=args.batch))
    if not args.no_node:
        results['world_node_rtf_5robots'] = bench_node(0.0, args.node_seconds)
        results['world_node_rtf1_achieved_5robots'] = bench_node(1.0, args.node_seconds)
    for key in sorted(results):
        print(f'{key:40s} {results[key]:12.1f}')
    merge(pathlib.Path(args.output), results)
    print(f'merged into {args.output}')


if __name__ == '__main__':
    main()

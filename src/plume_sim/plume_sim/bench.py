"""World benchmarks (``python -m plume_sim.bench``, called by ``make bench``).

Prints and merges into ``results/bench.json``:

* ``world_headless_steps_per_s`` and ``world_headless_rtf``: the 5-robot wind-tunnel world
  alone (plume filled, robots driving, odour and flow queried at every robot every step), no
  DDS; ``world_headless_rtf_per_cpu_s`` divides by the CPU time the process got instead of
  the wall time (the machine is shared: this is the cost of the world itself).
* ``conc_queries_per_s_<n>filaments``: concentration point queries per second (batches of
  ``--batch`` points near the plume) against ``n`` filaments;
  ``conc_calls_per_s_5points_<n>filaments``: calls per second for five points (one robot team).
* ``world_speedup_vs_reference``: the headless 5-robot step (commands, odour and flow at every
  robot, ``World.step``) with the compiled plume kernel against the same world with the
  frozen plain-numpy kernel of :mod:`plume_sim.core.plume_reference`, timed in one run in
  interleaved blocks (median of the block ratios); ``world_step_us_fast`` and
  ``world_step_us_reference`` are the median per-step times of those blocks.
* ``world_step_us_<n>filaments`` (n = 500, 2000, 8000; 5 robots, release rate and storage set
  so the plume holds n filaments) and ``world_step_us_<n>robots`` (n = 3, 5, 10, 20; the
  default plume): the same headless step, median over blocks, in microseconds.
* The per-step times (``world_step_us_*``, and so the speedup) are CPU time of the benchmark's
  thread (``time.thread_time``): on a quiet machine the same as wall time, on a shared one
  not inflated by the other processes. The RTFs are wall time (and per CPU second).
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
from typing import Dict, List, Optional, Sequence

import numpy as np

from plume_sim.core.plume import FilamentIndex
from plume_sim.core.plume_reference import use_reference_plume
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


def robots(n: int) -> List[dict]:
    """Return ``n`` Kheperas in a staggered column ~13 m downwind of the tunnel source."""
    return [{'name': f'k{i + 1}', 'platform': 'khepera4',
             'start': {'x': 0.7 + 0.3 * (i % 2) + 0.6 * (i // 10),
                       'y': 0.3 + (1.0 + 0.3 * (i % 10)) % 3.0, 'z': 0.0, 'yaw': 0.0}}
            for i in range(n)]


def _filled_world(robot_list: Sequence[dict], overrides: Optional[dict] = None,
                  reference: bool = False, fill: float = 20.0) -> World:
    """Build the wind-tunnel world (seed 1) and run ``fill`` s so the plume is established."""
    world = World.from_config({'scenario': 'wind_tunnel', 'overrides': dict(overrides or {})},
                              robot_list, seed=1)
    if reference:
        use_reference_plume(world)
    for _ in range(int(fill / world.dt)):
        world.step()
    return world


def _drive(world: World, steps: int, k0: int = 0) -> None:
    """Run ``steps`` headless steps: twist every robot, ask odour and flow at each, step."""
    names = world.robot_names
    points = np.zeros((len(names), 3))
    for k in range(k0, k0 + steps):
        for i, name in enumerate(names):
            world.command_twist(name, 0.07, 0.05 * np.sin(0.01 * k + i))
            points[i] = world.pose(name)[:3] + (0.0, 0.0, 0.05)
        world.concentration(points)                  # what the odour sensors ask each step
        world.flow(points)
        world.step()


#: clock of the per-step timings: CPU time of this thread (see the module docstring)
step_clock = time.thread_time


def bench_speedup(blocks: int = 15, steps: int = 60) -> Dict[str, float]:
    """Fast against reference plume kernel, same 5-robot world, interleaved blocks."""
    fast = _filled_world(FIVE_ROBOTS)
    ref = _filled_world(FIVE_ROBOTS, reference=True)
    t_fast, t_ref = [], []
    for b in range(blocks):
        for world, times in ((fast, t_fast), (ref, t_ref)) if b % 2 else \
                ((ref, t_ref), (fast, t_fast)):
            start = step_clock()
            _drive(world, steps, b * steps)
            times.append((step_clock() - start) / steps * 1e6)
    ratios = np.array(t_ref) / np.array(t_fast)
    return {'world_speedup_vs_reference': float(np.median(ratios)),
            'world_step_us_fast': float(np.median(t_fast)),
            'world_step_us_reference': float(np.median(t_ref))}


def bench_scaling(filament_counts=(500, 2000, 8000), robot_counts=(3, 5, 10, 20),
                  blocks: int = 9, steps: int = 50) -> Dict[str, float]:
    """Headless step cost against the filament count and the robot count.

    All the worlds are built first and timed in interleaved blocks (median per world), so a
    burst of load on the shared machine does not land on one of them only.
    """
    worlds = {}
    # filaments live ~13.7 s in the tunnel (source 13.7 m from the outlet, 1 m/s): release
    # 20% more than the storage holds, so the ring buffer keeps it at n
    for n in filament_counts:
        worlds[f'world_step_us_{n}filaments'] = _filled_world(
            FIVE_ROBOTS, {'max_filaments': n, 'release_rate': 1.2 * n / 13.7}, fill=16.0)
    for n in robot_counts:
        worlds[f'world_step_us_{n}robots'] = _filled_world(robots(n))
    times = {key: [] for key in worlds}
    for b in range(blocks):
        for key, world in worlds.items():
            start = step_clock()
            _drive(world, steps, b * steps)
            times[key].append((step_clock() - start) / steps * 1e6)
    return {key: float(np.median(t)) for key, t in times.items()}


def _headless_once(seconds: float) -> Dict[str, float]:
    world = _filled_world(FIVE_ROBOTS)
    steps = int(seconds / world.dt)
    start = time.perf_counter()
    cpu_start = time.process_time()
    _drive(world, steps)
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
    results.update(bench_speedup())
    results.update(bench_scaling())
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

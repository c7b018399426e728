"""Stack benchmarks (``python -m plume_bringup.bench``, the second half of ``make bench``).

Prints and merges into ``results/bench.json``:

* ``mission_headless_rtf``: the 5-robot wind-tunnel mission (rectangle of five) in the
  headless runner — world, sensor models and five tracer cores, no DDS — sim s per wall s;
* ``controller_step_us_mean`` / ``controller_step_us_p95``: one ``TracerCore.step`` call;
* ``mission_graph_rtf``: the same mission in the ROS graph through the launcher, world node,
  5 robot hosts (drivers + tracer) and the recorder, real-time factor 0 (lockstep, as fast as
  the slowest node allows);
* ``world_to_driver_latency_ms_p50`` / ``_p95``: at real-time factor 1, the delay between the
  world's clock reaching a sample time and the driver's reading for that time (odour) arriving
  at a subscriber in another process.

Wall-clock numbers of a shared 2-core machine: measurements, not tests.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import tempfile
import time
from typing import Dict

import numpy as np


def bench_headless_mission(duration: float = 120.0) -> Dict[str, float]:
    """Run the rectangle-of-five tunnel mission headless; time it and the controller steps."""
    from formation_control.core import TracerCore
    from plume_bringup.runner import run_mission
    samples = []
    original = TracerCore.step

    def timed(self, *args, **kwargs):
        start = time.perf_counter()
        try:
            return original(self, *args, **kwargs)
        finally:
            samples.append(time.perf_counter() - start)

    TracerCore.step = timed
    try:
        start = time.perf_counter()
        result = run_mission('table18_1_rectangle5', 1, {'duration': duration,
                                                         'end.reach_source_x': False})
        wall = time.perf_counter() - start
    finally:
        TracerCore.step = original
    steps = np.array(samples) * 1e6
    return {'mission_headless_rtf': round(result['sim_time'] / wall, 2),
            'controller_step_us_mean': round(float(steps.mean()), 1),
            'controller_step_us_p95': round(float(np.percentile(steps, 95)), 1)}


def bench_graph_mission() -> Dict[str, float]:
    """Run the default mission through the launcher at real-time factor 0."""
    from plume_bringup import launcher
    work = pathlib.Path(tempfile.mkdtemp(prefix='bench_graph_'))
    summary = work / 'summary.json'
    launcher.main(['tunnel_rectangle5', '--bag-dir', str(work), '--json', str(summary),
                   '--real-time-factor', '0', '--progress-period', '0'])
    data = json.loads(summary.read_text())
    return {'mission_graph_rtf': round(data['real_time_factor'], 2),
            'mission_graph_sim_s': round(data['sim_time'], 1)}


def bench_latency(wall_seconds: float = 20.0) -> Dict[str, float]:
    """Measure world-clock-to-driver-output latency at real-time factor 1."""
    import os
    import subprocess

    import rclpy
    from plume_msgs.msg import OdourReading
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import qos_profile_sensor_data
    from rosgraph_msgs.msg import Clock

    from plume_bringup.domains import ensure_domain
    from plume_bringup.testing import stop_process
    ensure_domain()                  # the probe below and the launched mission share it
    work = pathlib.Path(tempfile.mkdtemp(prefix='bench_latency_'))
    launch = subprocess.Popen(
        [sys.executable, '-m', 'plume_bringup.launcher', 'tunnel_line3', '--bag-dir',
         str(work), '--real-time-factor', '1', '--no-record', '--progress-period', '0'],
        env=dict(os.environ), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True)
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = Node('bench_latency', context=context)
    clock = {'t': None, 'wall': None}
    latencies = []

    def on_clock(msg):
        clock['t'] = msg.clock.sec + 1e-9 * msg.clock.nanosec
        clock['wall'] = time.monotonic()

    def on_odour(msg):
        if clock['t'] is None:
            return
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        # sim time elapsed since the stamp, at RTF 1, plus wall time since the last tick
        latencies.append((clock['t'] - stamp) + (time.monotonic() - clock['wall']))

    node.create_subscription(Clock, '/clock', on_clock, 10)
    node.create_subscription(OdourReading, '/k2/odour', on_odour, qos_profile_sensor_data)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    deadline = time.monotonic() + wall_seconds + 30.0
    try:
        while time.monotonic() < deadline and len(latencies) < 20 * wall_seconds:
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        stop_process(launch, timeout=30.0)
    values = np.array(latencies[10:]) * 1e3 if len(latencies) > 10 else np.array([np.nan])
    return {'world_to_driver_latency_ms_p50': round(float(np.median(values)), 2),
            'world_to_driver_latency_ms_p95': round(float(np.percentile(values, 95)), 2)}


def main(argv=None) -> int:
    """Run the benchmarks, print them and merge them into results/bench.json."""
    from plume_sim.bench import merge
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output', default='results/bench.json')
    parser.add_argument('--skip-graph', action='store_true')
    args = parser.parse_args(argv)
    results: Dict[str, float] = {}
    results.update(bench_headless_mission())
    if not args.skip_graph:
        results.update(bench_graph_mission())
        results.update(bench_latency())
    for key, value in sorted(results.items()):
        print(f'{key}: {value}')
    merge(pathlib.Path(args.output), results)
    return 0


if __name__ == '__main__':
    sys.exit(main())

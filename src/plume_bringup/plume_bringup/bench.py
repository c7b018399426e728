"""Stack benchmarks (``python -m plume_bringup.bench``, the second half of ``make bench``).

Prints and merges into ``results/bench.json``:

* ``mission_headless_rtf``: the 5-robot wind-tunnel mission (rectangle of five) in the
  headless runner — world, sensor models and five tracer cores, no DDS — sim s per wall s,
  set-up and analysis included, in a process whose compiled plume kernels and analysis
  modules are loaded (a sweep worker loads them once); ``mission_headless_rtf_per_cpu_s``
  divides by the CPU time the process got instead (the machine is shared);
* ``controller_step_us_mean`` / ``controller_step_us_p95``: one ``TracerCore.step`` call;
* ``mission_graph_rtf``: the same mission in the ROS graph through the launcher, world node,
  5 robot hosts (drivers + tracer) and the recorder, real-time factor 0 (lockstep, as fast as
  the slowest node allows);
* ``world_to_driver_latency_ms_p50`` / ``_p95``: at real-time factor 1, the delay between the
  world's clock reaching a sample time and the driver's reading for that time (odour) arriving
  at a subscriber in another process;
* ``mission_graph_rtf_without_bridge`` / ``_with_bridge``: the default mission (60 s of sim
  time) in the graph, without the Foxglove bridge and with it and one client subscribed to
  every channel; ``bridge_rtf_ratio`` = with / without; ``bridge_client_messages`` and
  ``bridge_client_mb``: what that client received;
* ``sweep_runs_per_min_1_worker``, ``sweep_runs_per_min_2_workers``: a fixed sweep
  (:data:`SWEEP_RUNS` runs of ``table18_1_line3``) on a local Dask cluster of 1 and 2 workers,
  runs per minute of wall time (cluster start-up excluded);
  ``sweep_runs_per_min_scheduler_2_workers``: the same through a ``dask scheduler`` and two
  ``dask worker`` processes on 127.0.0.1; ``sweep_speedup_2_workers`` = 2 workers / 1;
* ``standard_sweep_wall_min``: the wall time of the full-size standard evaluation
  (``standard_sweep_runs`` runs: every table at its protocol size) here on 2 workers,
  estimated from the committed per-run costs (:func:`standard_sweep_estimate`);
  ``standard_sweep_worker_min``: the same work on one worker (divide by N for N workers).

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

    _load_plume_kernels()
    TracerCore.step = timed
    try:
        start, cpu_start = time.perf_counter(), time.process_time()
        result = run_mission('table18_1_rectangle5', 1, {'duration': duration,
                                                         'end.reach_source_x': False})
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu_start
    finally:
        TracerCore.step = original
    steps = np.array(samples) * 1e6
    return {'mission_headless_rtf': round(result['sim_time'] / wall, 2),
            'mission_headless_rtf_per_cpu_s': round(result['sim_time'] / cpu, 2),
            'controller_step_us_mean': round(float(steps.mean()), 1),
            'controller_step_us_p95': round(float(np.percentile(steps, 95)), 1)}


def _load_plume_kernels() -> None:
    """Load (or compile, on a cold cache) the plume's compiled kernels: one short step.

    Also imports the tracking filter of the metrics (scipy.signal), which the first run's
    analysis would otherwise import inside the timed region: a sweep worker, like the
    compiled kernels, loads it once.
    """
    import scipy.signal  # noqa: F401
    from plume_sim.core.world import World
    world = World.from_config({'scenario': 'wind_tunnel'}, seed=0)
    world.step()
    world.concentration(np.zeros((1, 3)))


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


def _subscribe_everything(port: int, stop, counts: Dict[str, int]) -> None:
    """A Foxglove client (thread body): subscribe to every advertised channel until ``stop``."""
    from websockets.sync.client import connect
    deadline = time.monotonic() + 60.0
    while not stop.is_set():
        try:
            ws = connect(f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'],
                         open_timeout=5)
            break
        except OSError:
            if time.monotonic() > deadline:
                return
            stop.wait(0.2)
    else:
        return
    with ws:
        next_id = 1
        while not stop.is_set():
            try:
                frame = ws.recv(timeout=0.5)
            except TimeoutError:
                continue
            except Exception:  # noqa: BLE001 - the server went away at the end of the run
                return
            if isinstance(frame, str):
                channels = json.loads(frame).get('channels', [])
                if channels:
                    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                        {'id': next_id + i, 'channelId': c['id']}
                        for i, c in enumerate(channels)]}))
                    next_id += len(channels)
            else:
                counts['messages'] = counts.get('messages', 0) + 1
                counts['bytes'] = counts.get('bytes', 0) + len(frame)


def bench_bridge(duration: float = 60.0) -> Dict[str, float]:
    """Graph RTF of the default mission without and with the bridge and one client."""
    import socket
    import threading
    from plume_bringup import launcher
    out: Dict[str, float] = {}
    for label in ('without', 'with'):
        work = pathlib.Path(tempfile.mkdtemp(prefix=f'bench_bridge_{label}_'))
        summary = work / 'summary.json'
        args = ['tunnel_rectangle5', '--bag-dir', str(work), '--json', str(summary),
                '--real-time-factor', '0', '--progress-period', '0', '--duration',
                str(duration)]
        stop, counts, client = threading.Event(), {}, None
        if label == 'with':
            with socket.socket() as sock:
                sock.bind(('127.0.0.1', 0))
                port = sock.getsockname()[1]
            args += ['--foxglove', str(port)]
            client = threading.Thread(target=_subscribe_everything, args=(port, stop, counts),
                                      daemon=True)
            client.start()
        try:
            launcher.main(args)
        finally:
            stop.set()
            if client is not None:
                client.join(timeout=10)
        data = json.loads(summary.read_text())
        out[f'mission_graph_rtf_{label}_bridge'] = round(data['real_time_factor'], 2)
        if label == 'with':
            out['bridge_client_messages'] = float(counts.get('messages', 0))
            out['bridge_client_mb'] = round(counts.get('bytes', 0) / 1e6, 2)
    out['bridge_rtf_ratio'] = round(out['mission_graph_rtf_with_bridge'] /
                                    out['mission_graph_rtf_without_bridge'], 3)
    return out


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


#: runs of the throughput sweep (one cell, full Table 18.1 runs of the line of three)
SWEEP_RUNS = 12
#: the committed per-run CSVs whose ``cpu_s`` give a run's cost per mission
COST_CSVS = ('tracer_table18_1_runs.csv', 'tracer_table20_1_runs.csv', 'follower_runs.csv',
             'follower_part_v_runs.csv', 'scenarios_runs.csv', 'eval_quick_runs.csv')


def standard_sweep_cells():
    """Return the cells of the standard evaluation at full size (every pending table)."""
    from plume_bringup import experiments as ex
    flyer = {'robots.*.params.tracer.scale_centre_includes_flyer': True}
    return (ex.table18_cells(range(30)) + ex.table20_cells(range(100)) +
            ex.table20_cells(range(100), extra=flyer) + ex.follower_cells(range(5)) +
            ex.part_v_cells() + ex.scenario_cells() + ex.eval_cells(seeds=100))


def _timed_sweep(tag: str, work: pathlib.Path, scheduler: str) -> float:
    from plume_bringup.sweep import Cell, run_sweep
    cells = [Cell('bench/line3', 'table18_1_line3', {'start.recipe': 'right'},
                  tuple(range(SWEEP_RUNS)))]
    start = time.perf_counter()
    counts = run_sweep(cells, work / f'{tag}.csv', progress=False, scheduler=scheduler,
                       command='plume_bringup.bench')
    wall = time.perf_counter() - start
    if counts['failed']:
        raise RuntimeError(f'benchmark sweep {tag}: {counts["failed"]} runs failed')
    return 60.0 * counts['ran'] / wall


def _dask_cli_cluster(work: pathlib.Path, workers: int):
    """Start ``dask scheduler`` and ``workers`` ``dask worker`` processes; return both."""
    import subprocess
    from distributed import Client
    scheduler_file = work / 'scheduler.json'
    dask = [sys.executable, '-m', 'dask']
    procs = [subprocess.Popen([*dask, 'scheduler', '--host', '127.0.0.1', '--port', '0',
                               '--no-dashboard', '--scheduler-file', str(scheduler_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    deadline = time.monotonic() + 60
    while not scheduler_file.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    address = json.loads(scheduler_file.read_text())['address']
    for _ in range(workers):
        procs.append(subprocess.Popen(
            [*dask, 'worker', '--scheduler-file', str(scheduler_file), '--nthreads', '1',
             '--no-dashboard', '--host', '127.0.0.1'],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    with Client(address, timeout=30) as client:
        client.wait_for_workers(workers, timeout=60)
    return address, procs


def bench_sweep(results_dir: pathlib.Path = pathlib.Path('results')) -> Dict[str, float]:
    """Sweep throughput on 1 and 2 local workers and through a loopback scheduler."""
    from distributed import LocalCluster
    work = pathlib.Path(tempfile.mkdtemp(prefix='bench_sweep_'))
    out: Dict[str, float] = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, host='127.0.0.1',
                          dashboard_address=None) as cluster:
            rate = _timed_sweep(f'local{workers}', work, cluster.scheduler_address)
        out[f'sweep_runs_per_min_{workers}_worker' + ('s' if workers > 1 else '')] = \
            round(rate, 2)
    address, procs = _dask_cli_cluster(work, 2)
    try:
        out['sweep_runs_per_min_scheduler_2_workers'] = round(
            _timed_sweep('scheduler2', work, address), 2)
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            proc.wait(timeout=30)
    out['sweep_speedup_2_workers'] = round(out['sweep_runs_per_min_2_workers'] /
                                           out['sweep_runs_per_min_1_worker'], 2)
    out.update(standard_sweep_estimate(results_dir, work / 'local1.csv',
                                       out['sweep_speedup_2_workers']))
    return out


def standard_sweep_estimate(results_dir: pathlib.Path, bench_csv: pathlib.Path,
                            speedup_2: float) -> Dict[str, float]:
    """Estimate the standard evaluation's wall time on this machine from the committed CSVs.

    A run's cost is the mean ``cpu_s`` of the committed runs of its mission (all missions'
    mean when none ran), rescaled by this machine's speed: the benchmark sweep's runs
    against the committed runs of the same cell. Worker minutes are the sum over the full-size
    cells (:func:`standard_sweep_cells`); the wall time divides them by the 2-worker speed-up.
    """
    from plume_bringup.sweep import latest_rows
    cost: Dict[str, list] = {}
    for name in COST_CSVS:
        for row in latest_rows(results_dir / name).values():
            if row.get('cpu_s') and not row.get('error'):
                cost.setdefault(row['mission'], []).append(float(row['cpu_s']))
    reference = [float(r['cpu_s']) for r in latest_rows(
        results_dir / 'tracer_table18_1_runs.csv').values()
        if r.get('cell') == 'table18_1/line3/right' and r.get('cpu_s')]
    here = [float(r['cpu_s']) for r in latest_rows(bench_csv).values() if r.get('cpu_s')]
    if not cost or not reference or not here:
        return {}
    scale = float(np.mean(here) / np.mean(reference))
    every = float(np.mean([v for values in cost.values() for v in values]))
    cells = standard_sweep_cells()
    runs = sum(len(c.seeds) for c in cells)
    seconds = sum(len(c.seeds) * float(np.mean(cost.get(c.mission) or [every]))
                  for c in cells)
    worker_min = scale * seconds / 60.0
    return {'standard_sweep_runs': float(runs),
            'standard_sweep_worker_min': round(worker_min, 1),
            'standard_sweep_wall_min': round(worker_min / max(speedup_2, 1e-9), 1)}


def main(argv=None) -> int:
    """Run the benchmarks, print them and merge them into results/bench.json."""
    from plume_sim.bench import merge
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output', default='results/bench.json')
    parser.add_argument('--skip-graph', action='store_true')
    parser.add_argument('--only-sweep', action='store_true',
                        help='only the sweep throughput and the standard sweep estimate')
    parser.add_argument('--only-bridge', action='store_true',
                        help='only the graph RTF without and with the Foxglove bridge')
    parser.add_argument('--only-headless', action='store_true',
                        help='only the headless mission and the controller step')
    args = parser.parse_args(argv)
    results: Dict[str, float] = {}
    if args.only_sweep or args.only_bridge or args.only_headless:
        results.update(bench_sweep() if args.only_sweep else
                       bench_bridge() if args.only_bridge else bench_headless_mission())
        for key, value in sorted(results.items()):
            print(f'{key}: {value}')
        merge(pathlib.Path(args.output), results)
        return 0
    results.update(bench_headless_mission())
    results.update(bench_sweep())
    if not args.skip_graph:
        results.update(bench_graph_mission())
        results.update(bench_bridge())
        results.update(bench_latency())
    for key, value in sorted(results.items()):
        print(f'{key}: {value}')
    merge(pathlib.Path(args.output), results)
    return 0


if __name__ == '__main__':
    sys.exit(main())

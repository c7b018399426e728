"""Recorder benchmark: known-rate probe publishers during a mission, then the bag is counted.

Runs a mission through the launcher (``plume-launch``, recorded) and, from this process,
probe publishers of ``std_msgs/UInt64`` sequence numbers at known rates (default 50, 200 and
1000 Hz, each reliable and best effort, depth 10, ``/probe/<reliability>_<rate>hz``). The
probes start once the recorder has subscribed to all of them and stop after ``--window`` s of
wall time or when the world node leaves the graph (the mission ends), whichever is first, so
every probe message was published while the recorder ran. Then it reads the bag and prints,
per probe: published, recorded, counted lost (the recorder's ``recorder_stats.json``) and
whether the count is exact (counted == published - recorded); and the ``/clock`` steps missing
in the bag. It prints numbers; it is not a test::

    tools/with_env.sh python -m plume_bringup.record_probe [--mission tunnel_rectangle5]
        [--rates 50,200,1000] [--window 60] [--duration S] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import threading
import time
from typing import Dict, List

from plume_bringup.bagfiles import ClockSteps, read_stats, segment_paths


def _probe_topic(reliable: bool, rate: int) -> str:
    return f'/probe/{"reliable" if reliable else "best_effort"}_{rate}hz'


class Probes:
    """The probe publishers and the thread that publishes them on schedule."""

    def __init__(self, rates: List[int]) -> None:
        import rclpy
        from rclpy.node import Node
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from std_msgs.msg import UInt64
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context)
        self.node = Node('record_probe', context=self.context)
        self.message = UInt64
        self.created = time.monotonic()
        self.publishers = {}
        self.rates = {}
        for rate in rates:
            for reliable in (True, False):
                qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                                 reliability=ReliabilityPolicy.RELIABLE if reliable
                                 else ReliabilityPolicy.BEST_EFFORT)
                topic = _probe_topic(reliable, rate)
                self.publishers[topic] = self.node.create_publisher(UInt64, topic, qos)
                self.rates[topic] = rate
        self.sent = {topic: 0 for topic in self.publishers}
        self.matched_after = {}
        self.stopped = threading.Event()
        self.started = self.ended = None

    def wait_matched(self, timeout: float) -> bool:
        """Wait until the recorder has subscribed to every probe; note how long each took."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for topic, publisher in self.publishers.items():
                if topic not in self.matched_after and publisher.get_subscription_count() > 0:
                    self.matched_after[topic] = time.monotonic() - self.created
            if len(self.matched_after) == len(self.publishers):
                return True
            time.sleep(0.01)
        return False

    def world_present(self) -> bool:
        """Return True while the world node is in the graph."""
        return 'world' in self.node.get_node_names()

    def run(self, window: float) -> None:
        """Publish every probe on schedule for ``window`` s or until the world leaves."""
        self.started = time.monotonic()
        next_graph_check = self.started + 0.5
        seen_world = False
        while not self.stopped.is_set():
            now = time.monotonic()
            elapsed = now - self.started
            if elapsed >= window:
                break
            if now >= next_graph_check:
                next_graph_check = now + 0.5
                present = self.world_present()
                seen_world = seen_world or present
                if seen_world and not present:
                    break
            for topic, publisher in self.publishers.items():
                due = int(elapsed * self.rates[topic])
                while self.sent[topic] < due:
                    publisher.publish(self.message(data=self.sent[topic]))
                    self.sent[topic] += 1
            time.sleep(0.001)
        self.ended = time.monotonic()

    def close(self) -> None:
        """Destroy the node and shut its context down."""
        import rclpy
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def read_bag(bag_dir: pathlib.Path, topics: List[str]) -> Dict:
    """Return the probe sequence numbers and the ``/clock`` stamps (ns) recorded in a bag."""
    from rosbags.highlevel import AnyReader
    seqs: Dict[str, List[int]] = {topic: [] for topic in topics}
    clock: List[int] = []
    segments = segment_paths(bag_dir)
    if not segments:
        return {'seqs': seqs, 'clock': clock}
    with AnyReader(list(segments)) as reader:
        wanted = [c for c in reader.connections if c.topic in seqs or c.topic == '/clock']
        for connection, _, raw in reader.messages(connections=wanted):
            message = reader.deserialize(raw, connection.msgtype)
            if connection.topic == '/clock':
                clock.append(message.clock.sec * 1_000_000_000 + message.clock.nanosec)
            else:
                seqs[connection.topic].append(int(message.data))
    return {'seqs': seqs, 'clock': clock}


def main(argv=None) -> int:
    """Run the benchmark and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--mission', default='tunnel_rectangle5')
    parser.add_argument('--rates', default='50,200,1000', help='Hz, comma separated')
    parser.add_argument('--window', type=float, default=60.0,
                        help='s (wall) the probes publish at most')
    parser.add_argument('--duration', type=float, help='s sim time, override the mission')
    parser.add_argument('--time-step', type=float, default=0.032,
                        help='s, the world step (/clock step) of the mission')
    parser.add_argument('--bag-dir', help='folder for the run directory (default: temporary)')
    parser.add_argument('--json', help='also write the numbers to this file')
    args = parser.parse_args(argv)
    rates = [int(r) for r in args.rates.split(',') if r]

    from plume_bringup.domains import ensure_domain
    domain = ensure_domain()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = os.environ.get(
        'ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    base = pathlib.Path(args.bag_dir or tempfile.mkdtemp(prefix='record_probe_'))
    base.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, '-m', 'plume_bringup.launcher', args.mission,
               '--bag-dir', str(base), '--domain-id', str(domain), '--progress-period', '0']
    if args.duration is not None:
        command += ['--duration', str(args.duration)]
    probes = Probes(rates)
    print(f'record_probe: {" ".join(command[1:])}', flush=True)
    launcher = subprocess.Popen(command)
    thread = None
    try:
        if not probes.wait_matched(timeout=120.0):
            print('record_probe: the recorder did not subscribe to every probe within 120 s',
                  file=sys.stderr)
        thread = threading.Thread(target=probes.run, args=(args.window,), daemon=True)
        thread.start()
        thread.join()
        launcher_code = launcher.wait(timeout=1800)
    finally:
        probes.stopped.set()
        if thread is not None:
            thread.join(timeout=5)
        if launcher.poll() is None:
            launcher.terminate()
            launcher.wait(timeout=60)
        probes.close()
    runs = sorted(p for p in base.iterdir() if (p / 'bag').is_dir())
    if not runs:
        print('record_probe: no run directory', file=sys.stderr)
        return 1
    bag = runs[-1] / 'bag'
    stats = read_stats(bag) or {'topics': {}, 'clock': {}}
    recorded = read_bag(bag, list(probes.publishers))
    clock = ClockSteps(args.time_step)
    for stamp in sorted(set(recorded['clock'])):     # the bag's distinct sim times
        clock.add(stamp)
    rows = []
    for topic in probes.publishers:
        seqs = recorded['seqs'][topic]
        published = probes.sent[topic]
        counts = stats['topics'].get(topic, {})
        kept = len(set(seqs))
        rows.append({'probe': topic, 'rate_hz': probes.rates[topic], 'published': published,
                     'recorded': kept, 'duplicates': len(seqs) - kept,
                     'counted_lost': counts.get('lost', 0),
                     'dds_lost': counts.get('dds_lost', 0),
                     'queue_dropped': counts.get('queue_dropped', 0),
                     'exact': counts.get('lost', 0) == published - kept,
                     'subscribed_after_s': round(probes.matched_after.get(topic, -1.0), 3)})
    result = {
        'command': ' '.join(['python', '-m', 'plume_bringup.record_probe', *(argv or
                                                                             sys.argv[1:])]),
        'launcher_exit': launcher_code, 'run_dir': str(runs[-1]),
        'window_s': round((probes.ended or probes.started) - probes.started, 1),
        'probes': rows,
        'clock_in_bag': clock.as_dict(), 'clock_recorder': stats.get('clock', {}),
        'lost_total_all_topics': stats.get('lost_total'),
        'lost_by_topic': {t: c['lost'] for t, c in stats['topics'].items() if c.get('lost')},
        'queue_peak': stats.get('queue_peak'), 'segments': stats.get('segments'),
    }
    print(f'\nmission {args.mission}: probes published for {result["window_s"]} s wall; '
          f'bag {bag}')
    header = f'{"probe":<28}{"published":>10}{"recorded":>10}{"counted":>9}{"exact":>7}' \
        f'{"subscribed after":>18}'
    print(header)
    for row in rows:
        print(f'{row["probe"]:<28}{row["published"]:>10}{row["recorded"]:>10}'
              f'{row["counted_lost"]:>9}{str(row["exact"]):>7}'
              f'{row["subscribed_after_s"]:>16.3f} s')
    print(f'/clock in the bag: {clock.as_dict()["steps"]} steps of {args.time_step} s, '
          f'{clock.as_dict()["missing"]} missing (recorder: {stats.get("clock")})')
    print(f'recorder: {stats.get("lost_total")} counted lost over all topics '
          f'{result["lost_by_topic"]}; queue peak {stats.get("queue_peak")} of '
          f'{stats.get("queue_size")}; {stats.get("segments")} segments')
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""The recorder loses nothing on SIGINT and at most one segment on SIGKILL, and counts every loss.

Also: QoS re-matching, latched history, rollover without loss, and its ROS-free bookkeeping.
"""

import json
import os
import signal
import subprocess
import sys

import pytest

from plume_bringup.recorder import salvage_segment, segment_paths
from plume_bringup.testing import spin_until, start_process, stop_process

pytestmark = pytest.mark.ros

RATE_HZ = 100.0
SEGMENT_S = 1.0


@pytest.fixture
def counter_publisher(rclpy_context):
    """A node publishing std_msgs/String 'n' with n = 0, 1, ... at RATE_HZ."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import String
    node = Node('counter', context=rclpy_context)
    publisher = node.create_publisher(String, '/test/counter', 100)
    state = {'n': 0}

    def tick():
        publisher.publish(String(data=str(state['n'])))
        state['n'] += 1
    node.create_timer(1.0 / RATE_HZ, tick)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    yield executor, state, publisher
    executor.shutdown()
    node.destroy_node()


def recorded_counts(segments):
    """Return the sorted counter values recorded in ``segments`` (AnyReader over all)."""
    from rosbags.highlevel import AnyReader
    if not segments:
        return []
    with AnyReader(list(segments)) as reader:
        conns = [c for c in reader.connections if c.topic == '/test/counter']
        return sorted(int(reader.deserialize(raw, c.msgtype).data)
                      for c, _, raw in reader.messages(connections=conns))


def start_recorder(ros_env, tmp_path):
    """Start the recorder in its own process writing to tmp_path/bag."""
    bag = tmp_path / 'bag'
    proc = start_process(['-m', 'plume_bringup.recorder', '--ros-args',
                          '-p', f'bag_path:={bag}', '-p', f'segment_duration:={SEGMENT_S}'],
                         ros_env, str(tmp_path / 'recorder.log'))
    return proc, bag


def test_sigint_leaves_complete_bag(counter_publisher, ros_env, tmp_path):
    """After SIGINT every segment is complete and the counter has no gap."""
    executor, state, publisher = counter_publisher
    proc, bag = start_recorder(ros_env, tmp_path)
    try:
        assert spin_until(executor, lambda: publisher.get_subscription_count() > 0, 60)
        first = state['n']
        assert spin_until(executor, lambda: len(segment_paths(bag)) >= 2, 60), \
            (tmp_path / 'recorder.log').read_text()
        os.killpg(proc.pid, signal.SIGINT)
        sent_before_interrupt = state['n']
        assert proc.wait(timeout=30) == 0, (tmp_path / 'recorder.log').read_text()
    finally:
        stop_process(proc)
    segments = segment_paths(bag)
    assert len(segments) >= 3            # two rotated + the one closed by SIGINT
    counts = recorded_counts(segments)
    assert counts, 'nothing recorded'
    assert counts == list(range(counts[0], counts[-1] + 1)), 'gap in the recording'
    assert counts[0] <= first + 5
    assert counts[-1] >= sent_before_interrupt - 5   # at most the messages in flight
    from mcap.reader import make_reader
    seen_by_mcap = 0
    for segment in segments:                  # the mcap library reads every segment too
        with open(next(segment.glob('*.mcap')), 'rb') as handle:
            reader = make_reader(handle)
            assert reader.get_header().profile == 'ros2'
            seen_by_mcap += sum(1 for _ in reader.iter_messages(topics=['/test/counter']))
    assert seen_by_mcap == len(counts)


def test_sigkill_loses_at_most_one_segment(counter_publisher, ros_env, tmp_path):
    """After SIGKILL the closed segments are intact and the loss is bounded by one segment."""
    executor, state, publisher = counter_publisher
    proc, bag = start_recorder(ros_env, tmp_path)
    try:
        assert spin_until(executor, lambda: publisher.get_subscription_count() > 0, 60)
        # two closed segments, the counter already in them (on a loaded machine the recorder
        # can close its first segments before it has discovered the topic)
        assert spin_until(executor, lambda: len(segment_paths(bag)) >= 2 and
                          bool(recorded_counts(segment_paths(bag))), 90)
        os.killpg(proc.pid, signal.SIGKILL)
        sent_before_kill = state['n']
        proc.wait(timeout=30)
    finally:
        stop_process(proc)
    closed = segment_paths(bag)
    counts = recorded_counts(closed)
    assert counts == list(range(counts[0], counts[-1] + 1))
    lost = sent_before_kill - counts[-1]
    # At most the open segment (SEGMENT_S) plus one rotation-timer period (1 s) of messages.
    assert lost <= (SEGMENT_S + 1.0) * RATE_HZ + 20, f'lost {lost} messages'
    open_segments = [p for p in bag.glob('segment_*') if p not in closed and p.is_dir()]
    assert len(open_segments) == 1
    salvaged = salvage_segment(open_segments[0])
    if salvaged is not None:                  # complete chunks of the open segment, if any
        extra = recorded_counts([salvaged])
        assert extra and extra[0] > counts[-1]


def test_recorder_rejects_bad_parameter(ros_env, tmp_path):
    """A malformed parameter is named and the recorder exits non-zero."""
    result = subprocess.run(
        [sys.executable, '-m', 'plume_bringup.recorder', '--ros-args',
         '-p', f'bag_path:={tmp_path / "b"}', '-p', 'segment_duration:=-1.0'],
        env=ros_env, capture_output=True, text=True, timeout=60)
    assert result.returncode != 0
    assert 'segment_duration' in result.stderr


@pytest.mark.parametrize('flag', ['--help', '-h'])
def test_help_prints_usage_without_recording(flag, ros_env, tmp_path):
    """``--help``/``-h`` prints the usage and the parameters, exits 0 and records nothing."""
    from plume_bringup.bagfiles import RECORDER_PARAMETERS
    result = subprocess.run([sys.executable, '-m', 'plume_bringup.recorder', flag],
                            env=ros_env, cwd=tmp_path, capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith('usage: plume-record')
    assert all(name in result.stdout for name in RECORDER_PARAMETERS)
    assert '[recorder] recorded' not in result.stderr       # no node was made
    assert list(tmp_path.iterdir()) == []                    # no bag folder (default bags/...)


def test_help_inside_ros_arguments_is_not_a_help_request():
    """Only words outside ``--ros-args`` ... ``--`` are the recorder's own arguments."""
    from plume_bringup.recorder import _user_arguments
    assert _user_arguments(['plume-record', '--ros-args', '-p', 'bag_path:=--help']) == []
    assert _user_arguments(['plume-record', '--ros-args', '-r', 'a:=b', '--', '-h']) == ['-h']
    assert _user_arguments(['plume-record', '--help', '--ros-args', '-p', 'x:=1']) == ['--help']


# -- losses are counted, QoS follows the publishers, latched history is kept ----------------

def start_recorder_with(ros_env, tmp_path, *parameters):
    """Start the recorder with extra ``name:=value`` parameters; return (process, bag dir)."""
    bag = tmp_path / 'bag'
    args = ['-m', 'plume_bringup.recorder', '--ros-args', '-p', f'bag_path:={bag}']
    for parameter in parameters:
        args += ['-p', parameter]
    return start_process(args, ros_env, str(tmp_path / 'recorder.log')), bag


def publish_on_schedule(executor, publisher, make, rate, count, timeout=60.0):
    """Publish ``make(n)`` for n < count at ``rate`` Hz (wall), spinning in between."""
    import time
    start, sent = time.monotonic(), 0

    def publish_due():
        nonlocal sent
        due = min(count, int((time.monotonic() - start) * rate) + 1)
        while sent < due:
            publisher.publish(make(sent))
            sent += 1
        return sent >= count
    assert spin_until(executor, publish_due, timeout, step=0.001)
    return sent


def stop_recorder(proc, tmp_path):
    """SIGINT the recorder and wait for its clean exit."""
    os.killpg(proc.pid, signal.SIGINT)
    assert proc.wait(timeout=60) == 0, (tmp_path / 'recorder.log').read_text()


def recorded_strings(segments, topic):
    """Return the std_msgs/String data recorded on ``topic`` in ``segments``, in bag order."""
    from rosbags.highlevel import AnyReader
    with AnyReader(list(segments)) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return [reader.deserialize(raw, c.msgtype).data
                for c, _, raw in reader.messages(connections=conns)]


@pytest.fixture
def test_node(rclpy_context):
    """A node and an executor of the test process."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    node = Node('recorder_test', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()


def _qos(reliable=True, latched=False, depth=1000):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


def test_counted_losses_equal_the_missing_messages(test_node, ros_env, tmp_path):
    """A writer slower than the topic: every message not in the bag is counted, everywhere.

    A tiny queue and a deliberately slow writer (``writer_delay``) make the recorder drop;
    the counts in recorder_stats.json, in the segments' metadata and on /diagnostics must
    equal published - recorded.
    """
    import yaml
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.duration import Duration
    from std_msgs.msg import String
    from plume_bringup.bagfiles import read_stats, STATS_KEY
    node, executor = test_node
    publisher = node.create_publisher(String, '/test/fast', _qos())
    reports = []
    node.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda m: reports.extend({v.key: v.value for v in s.values}
                                 for s in m.status if s.name == 'recorder'), 10)
    proc, bag = start_recorder_with(ros_env, tmp_path, 'queue_size:=5', 'writer_delay:=0.01',
                                    'segment_duration:=1.0')
    try:
        assert spin_until(executor, lambda: publisher.get_subscription_count() > 0, 60)
        published = publish_on_schedule(executor, publisher, lambda n: String(data=str(n)),
                                        rate=400.0, count=800)
        assert publisher.wait_for_all_acked(Duration(seconds=30))  # all reached the recorder
        assert spin_until(executor, lambda: any(int(r.get('lost /test/fast', 0)) > 0
                                                for r in reports), 30), reports[-1:]
        stop_recorder(proc, tmp_path)
    finally:
        stop_process(proc)
    segments = segment_paths(bag)
    values = recorded_strings(segments, '/test/fast')
    assert len(values) == len(set(values))
    recorded = len(values)
    counts = read_stats(bag)['topics']['/test/fast']
    assert 0 < recorded < published
    assert counts['lost'] == published - recorded, counts
    assert counts['queue_dropped'] + counts['dds_lost'] == counts['lost']
    assert counts['received'] == published
    last = yaml.safe_load((segments[-1] / 'metadata.yaml').read_text())
    custom = json.loads(last['rosbag2_bagfile_information']['custom_data'][STATS_KEY])
    assert custom['lost_by_topic']['/test/fast'] == published - recorded


def test_best_effort_publisher_appearing_later_is_recorded(test_node, ros_env, tmp_path):
    """A best-effort publisher joining a topic first seen reliable: both recorded, no copy twice.

    The recorder re-subscribes best effort; while both subscriptions run, the reliable
    publisher's messages reach it twice and are recorded once.
    """
    from rclpy.duration import Duration
    from std_msgs.msg import String
    from plume_bringup.bagfiles import read_stats
    node, executor = test_node
    reliable = node.create_publisher(String, '/test/mixed', _qos(reliable=True))
    state = {'n': 0}

    def tick():
        reliable.publish(String(data=f'r{state["n"]}'))
        state['n'] += 1
    node.create_timer(0.01, tick)
    proc, bag = start_recorder_with(ros_env, tmp_path)
    try:
        assert spin_until(executor, lambda: reliable.get_subscription_count() > 0, 60)
        best_effort = node.create_publisher(String, '/test/mixed', _qos(reliable=False))
        assert spin_until(executor, lambda: best_effort.get_subscription_count() > 0, 60), \
            (tmp_path / 'recorder.log').read_text()
        publish_on_schedule(executor, best_effort, lambda n: String(data=f'b{n}'),
                            rate=100.0, count=100)
        assert reliable.wait_for_all_acked(Duration(seconds=30))
        stop_recorder(proc, tmp_path)
    finally:
        stop_process(proc)
    values = recorded_strings(segment_paths(bag), '/test/mixed')
    assert len(values) == len(set(values)), 'a message was recorded twice'
    late = sorted(int(v[1:]) for v in values if v.startswith('b'))
    assert len(late) >= 90, f'{len(late)} of 100 best-effort messages recorded'
    assert late == list(range(late[0], 100))              # no gap once it was matched
    counter = sorted(int(v[1:]) for v in values if v.startswith('r'))
    assert counter == list(range(counter[0], counter[-1] + 1)), 'gap while re-subscribing'
    stats = read_stats(bag)
    assert stats['rematches'] >= 1
    assert stats['topics']['/test/mixed']['lost'] == 0


def test_latched_message_published_before_the_recorder_is_kept(test_node, ros_env, tmp_path):
    """A transient-local topic's history, published before the recorder started, is recorded."""
    from rclpy.duration import Duration
    from std_msgs.msg import String
    node, executor = test_node
    latched = node.create_publisher(String, '/test/latched', _qos(latched=True, depth=1))
    latched.publish(String(data='configuration'))
    proc, bag = start_recorder_with(ros_env, tmp_path)
    try:
        assert spin_until(executor, lambda: latched.get_subscription_count() > 0, 60)
        assert latched.wait_for_all_acked(Duration(seconds=30))
        stop_recorder(proc, tmp_path)
    finally:
        stop_process(proc)
    assert recorded_strings(segment_paths(bag), '/test/latched') == ['configuration']


def test_fast_rollover_loses_nothing(test_node, ros_env, tmp_path):
    """1 kHz across segment rollovers every 0.3 s: every message in the bag, none counted lost."""
    from rclpy.duration import Duration
    from std_msgs.msg import String
    from plume_bringup.bagfiles import read_stats
    node, executor = test_node
    publisher = node.create_publisher(String, '/test/counter', _qos())
    proc, bag = start_recorder_with(ros_env, tmp_path, 'segment_duration:=0.3')
    try:
        assert spin_until(executor, lambda: publisher.get_subscription_count() > 0, 60)
        published = publish_on_schedule(executor, publisher, lambda n: String(data=str(n)),
                                        rate=1000.0, count=3000)
        assert publisher.wait_for_all_acked(Duration(seconds=30))
        stop_recorder(proc, tmp_path)
    finally:
        stop_process(proc)
    segments = segment_paths(bag)
    assert len(segments) >= 4
    assert recorded_counts(segments) == list(range(published))
    assert read_stats(bag)['topics']['/test/counter']['lost'] == 0


# -- the ROS-free bookkeeping ------------------------------------------------------------

def test_clock_steps_counts_jumps_not_repeats():
    """A jump of k steps is k - 1 missing; repeats and steps back are none; the step is learnt."""
    from plume_bringup.bagfiles import ClockSteps
    step = 32_000_000
    stamps = [0, 0, 1, 2, 3, 5, 5, 4, 6] + list(range(7, 30)) + [34]
    clock = ClockSteps()
    for k in stamps:
        clock.add(k * step)
    assert clock.as_dict() == {'step': 0.032, 'steps': 34, 'missing': 1 + 4}
    short = ClockSteps()                       # fewer ticks than it learns from: a guess
    for k in (0, 1, 3):
        short.add(k * step)
    assert short.as_dict()['missing'] == 1


def test_clock_stamp_of_serialised_clock():
    """The stamp is read from the CDR bytes of rosgraph_msgs/Clock; short data is rejected."""
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    from plume_bringup.bagfiles import clock_stamp_ns
    message = Clock()
    message.clock.sec, message.clock.nanosec = 12, 345
    assert clock_stamp_ns(serialize_message(message)) == 12_000_000_345
    assert clock_stamp_ns(b'\x00\x01') is None


def test_overlap_filter_keeps_one_copy_of_each_message():
    """Copies seen by both subscriptions are kept once, in either order; repeats stay."""
    from plume_bringup.bagfiles import OverlapFilter
    overlap = OverlapFilter()
    kept = [overlap.keep(side, data) for side, data in [
        ('old', b'a'), ('new', b'a'),          # old first
        ('new', b'b'), ('old', b'b'),          # new first
        ('new', b'only-new'),                  # from a publisher only the new one matches
        ('old', b'x'), ('old', b'x'), ('new', b'x'), ('new', b'x')]]   # same bytes twice
    assert kept == [True, False, True, False, True, True, True, False, False]
    assert overlap.duplicates == 4


def test_recording_qos_only_narrows():
    """Reliable / transient local only while every publisher offers it, and never back."""
    from plume_bringup.bagfiles import narrowed_qos
    assert narrowed_qos(None, [(True, True), (True, True)]) == (True, True)
    assert narrowed_qos(None, [(True, True), (False, True)]) == (False, True)
    assert narrowed_qos(None, [(True, True), (True, False)]) == (True, False)
    assert narrowed_qos((False, False), [(True, True)]) == (False, False)


def test_loss_summary_of_the_run(tmp_path):
    """The launcher's summary entry: totals and the topics with losses, by kind."""
    from plume_bringup.bagfiles import loss_summary, read_stats, TopicCounts, write_stats
    ok, bad = TopicCounts(), TopicCounts()
    ok.received = ok.written = 10
    bad.received, bad.written, bad.queue_dropped, bad.dds_lost = 8, 6, 2, 3
    (tmp_path / 'bag').mkdir()
    write_stats(tmp_path / 'bag', {
        'closed': True, 'clock': {'missing': 2},
        'topics': {'/ok': ok.as_dict(), '/bad': bad.as_dict()}})
    summary = loss_summary(read_stats(tmp_path))        # a run directory holding bag/
    assert summary['lost_total'] == 5 and summary['clock_missing_steps'] == 2
    assert summary['lost_by_topic'] == {'/bad': {'dds_lost': 3, 'queue_dropped': 2}}
    assert summary['complete'] and summary['written_total'] == 16
    assert loss_summary(read_stats(tmp_path / 'missing')) == {'available': False}

"""The recorder loses nothing on SIGINT and at most one segment on SIGKILL."""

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

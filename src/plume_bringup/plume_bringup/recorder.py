"""Mission recorder: every topic to rosbag2 bags written with ``rosbags`` (MCAP + zstd chunks).

The recorder discovers topics as they appear, subscribes with raw CDR (no deserialisation) and
a QoS matched to the publishers (best effort if any publisher is best effort, transient local
if all are), and writes rosbag2 *segments*: ``<bag_dir>/segment_0000``, ``segment_0001``, ...
each a complete rosbag2 bag (metadata.yaml + one ``.mcap``) closed every
``segment_duration`` seconds of steady (wall) time. So:

* SIGINT/SIGTERM stop the spin loop but not ROS: the recorder first drains what has already
  arrived (until no message came for ``DRAIN_QUIET`` s, at most ``DRAIN_LIMIT`` s), so the
  last messages of a mission (e.g. the status that declared the source) reach the bag, then
  closes the open segment (an exception through ``with Writer`` would abort the bag,
  docs/sources.md#bag-recording; we use ``open()`` … ``finally: close()``).
* SIGKILL loses at most the open segment; :func:`salvage_segment` recovers its complete
  chunks afterwards with ``mcap``'s stream reader.

Timestamps are the recorder's ROS clock at reception (sim time under ``use_sim_time``).
All segments are read together with ``rosbags.highlevel.AnyReader([seg0, seg1, ...])``
(see :func:`segment_paths`).
"""

from __future__ import annotations

import pathlib
import signal
import sys
import time
from typing import Any, Dict, Optional, Tuple

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from plume_bringup.bagfiles import RECORDER_PARAMETERS
from plume_bringup.bagfiles import segment_paths  # noqa: F401 - the recorder's layout

SKIPPED_TOPICS = ('/parameter_events',)
DRAIN_QUIET = 0.3     # s of wall time without a message that ends the drain after a stop
DRAIN_LIMIT = 3.0     # s of wall time the drain may take at most


def build_typestore(extra_packages: Tuple[str, ...] = ('plume_msgs',)):
    """Return a Jazzy typestore with our custom packages' ``.msg`` definitions registered."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for package in extra_packages:
        try:
            share = pathlib.Path(get_package_share_directory(package))
        except PackageNotFoundError:
            continue
        for msg_file in sorted((share / 'msg').glob('*.msg')):
            types.update(get_types_from_msg(msg_file.read_text(),
                                            f'{package}/msg/{msg_file.stem}'))
    store.register(types)
    return store


def message_class(type_name: str):
    """Import the rclpy class for ``pkg/msg/Type``."""
    package, _, name = type_name.split('/')
    module = __import__(f'{package}.msg', fromlist=[name])
    return getattr(module, name)


def salvage_segment(segment_dir) -> Optional[pathlib.Path]:
    """Recover the complete chunks of a segment whose recorder was killed.

    Reads the footer-less ``.mcap`` with ``mcap``'s stream reader until the first truncated
    record and rewrites what it read into ``<segment>_salvaged`` as a normal rosbag2 bag.
    Returns the new path, or None if nothing could be recovered.
    """
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader
    segment_dir = pathlib.Path(segment_dir)
    files = sorted(segment_dir.glob('*.mcap'))
    if not files:
        return None
    schemas: Dict[int, Schema] = {}
    channels: Dict[int, Channel] = {}
    messages = []
    try:
        with open(files[0], 'rb') as stream:
            for record in StreamReader(stream, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append((record.channel_id, record.log_time, record.data))
    except (McapError, EOFError, ValueError, OSError):
        pass  # the truncated tail ends the stream; keep what was complete
    if not messages:
        return None
    out = segment_dir.with_name(segment_dir.name + '_salvaged')
    store = build_typestore()
    writer = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        connections = {}
        for channel_id, channel in channels.items():
            schema = schemas[channel.schema_id]
            connections[channel_id] = writer.add_connection(
                channel.topic, schema.name, typestore=store)
        for channel_id, log_time, data in messages:
            writer.write(connections[channel_id], log_time, data)
    finally:
        writer.close()
    return out


def _matched_qos(publishers) -> QoSProfile:
    reliable = all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers)
    latched = publishers and all(
        p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=100,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class Recorder(Node):
    """Records every discovered topic into rosbag2 MCAP segments (see module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('recorder', **kwargs)
        for name, default in RECORDER_PARAMETERS.items():
            self.declare_parameter(name, default)
        self.bag_dir = pathlib.Path(self.get_parameter('bag_path').value)
        self.segment_duration = float(self.get_parameter('segment_duration').value)
        self.storage = self.get_parameter('storage').value
        self.discovery_period = float(self.get_parameter('discovery_period').value)
        # 'topic:period' entries: keep at most one message per period (s, recorder clock) of
        # these topics, e.g. the world's 10 Hz filament snapshots (~45 kB each).
        self.throttle = {}
        for entry in self.get_parameter('throttle_topics').value:
            if not entry:
                continue
            topic, _, period = entry.rpartition(':')
            try:
                self.throttle[topic] = float(period)
            except ValueError:
                raise ValueError(f"parameter throttle_topics: expected 'topic:period_s', "
                                 f'got {entry!r}') from None
        self._last_written = {}
        if self.segment_duration <= 0.0:
            raise ValueError(f'parameter segment_duration must be > 0 s, '
                             f'got {self.segment_duration}')
        if self.storage not in ('mcap', 'sqlite3'):
            raise ValueError(
                f"parameter storage must be 'mcap' or 'sqlite3', got {self.storage!r}")
        self.bag_dir.mkdir(parents=True, exist_ok=True)
        self.typestore = build_typestore()
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._topics: Dict[str, str] = {}
        self._subscriptions_by_topic = {}
        self._writer: Optional[Writer] = None
        self._connections = {}
        self._segment_index = -1
        self._segment_started = None
        self.message_count = 0
        self._open_segment()
        self._discover()
        self.create_timer(self.discovery_period, self._discover,
                          clock=self._steady)
        self.create_timer(1.0, self._maybe_rotate, clock=self._steady)

    # -- segments ----------------------------------------------------------------------------
    def _open_segment(self) -> None:
        self._segment_index += 1
        path = self.bag_dir / f'segment_{self._segment_index:04d}'
        plugin = StoragePlugin.MCAP if self.storage == 'mcap' else StoragePlugin.SQLITE3
        writer = Writer(path, version=9, storage_plugin=plugin)
        if plugin == StoragePlugin.MCAP:
            writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        writer.open()
        self._writer = writer
        self._connections = {}
        for topic, type_name in self._topics.items():
            self._add_connection(topic, type_name)
        self._segment_started = self._steady.now()

    def _close_segment(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def _maybe_rotate(self) -> None:
        elapsed = (self._steady.now() - self._segment_started).nanoseconds * 1e-9
        if elapsed >= self.segment_duration:
            self._close_segment()
            self._open_segment()

    def _add_connection(self, topic: str, type_name: str) -> None:
        try:
            self._connections[topic] = self._writer.add_connection(
                topic, type_name, typestore=self.typestore)
        except Exception as error:  # noqa: BLE001 - unknown types are reported, not fatal
            self.get_logger().warning(f'not recording {topic} ({type_name}): {error}')

    # -- discovery ---------------------------------------------------------------------------
    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._topics or topic in SKIPPED_TOPICS or not types:
                continue
            type_name = types[0]
            try:
                cls = message_class(type_name)
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(f'cannot import {type_name}; not recording {topic}')
                self._topics[topic] = type_name
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue            # known only from a subscriber so far: match QoS later
            qos = _matched_qos(publishers)
            self._topics[topic] = type_name
            self._add_connection(topic, type_name)
            self._subscriptions_by_topic[topic] = self.create_subscription(
                cls, topic, lambda data, t=topic: self._on_message(t, data), qos, raw=True)

    def _on_message(self, topic: str, data: bytes) -> None:
        connection = self._connections.get(topic)
        if connection is None or self._writer is None:
            return
        now = self.get_clock().now().nanoseconds
        period = self.throttle.get(topic)
        if period is not None:
            if now - self._last_written.get(topic, -10**18) < period * 1e9:
                return
            self._last_written[topic] = now
        self._writer.write(connection, now, data)
        self.message_count += 1

    def close(self) -> None:
        """Close the open segment (idempotent)."""
        self._close_segment()


def usage() -> str:
    """Return the ``plume-record --help`` text: how to run it and its ROS parameters."""
    lines = ['usage: plume-record [-h] [--ros-args -p NAME:=VALUE ...]', '',
             'Record every topic of the ROS graph into rosbag2 MCAP segments until SIGINT or',
             'SIGTERM (docs/parameters.md#recorder).', '',
             'options:', '  -h, --help  show this help message and exit', '',
             'ROS parameters (--ros-args -p NAME:=VALUE):']
    lines += [f'  {name} (default {default!r})' for name, default in RECORDER_PARAMETERS.items()]
    return '\n'.join(lines) + '\n'


def _user_arguments(argv) -> list:
    """Return the arguments of ``argv`` (program name first) outside ``--ros-args`` sections."""
    user, in_ros = [], False
    for word in list(argv)[1:]:
        if word == '--ros-args':
            in_ros = True
        elif in_ros and word == '--':
            in_ros = False
        elif not in_ros:
            user.append(word)
    return user


def main(args=None) -> int:
    """Run the recorder until SIGINT/SIGTERM, then close the open segment.

    ``-h`` / ``--help`` (outside ``--ros-args``) prints :func:`usage` and returns 0 without
    starting ROS.
    """
    if {'-h', '--help'} & set(_user_arguments(sys.argv if args is None else args)):
        sys.stdout.write(usage())
        return 0
    # rclpy's own handlers would shut the context down on SIGINT, before the drain.
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    for number in (signal.SIGINT, signal.SIGTERM):
        signal.signal(number, lambda *_: stop.append(True))
    node = None
    try:
        node = Recorder()
        while not stop and rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
        drain(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.close()
            print(f'[recorder] recorded {node.message_count} messages in '
                  f'{node._segment_index + 1} segments to {node.bag_dir}', file=sys.stderr)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def drain(node: Recorder, quiet: float = DRAIN_QUIET, limit: float = DRAIN_LIMIT) -> None:
    """Take what has already arrived after a stop.

    Spins until ``quiet`` s pass without a new message, or ``limit`` s in all.
    """
    start = last = time.monotonic()
    count = node.message_count
    while rclpy.ok():
        now = time.monotonic()
        if now - last >= quiet or now - start >= limit:
            return
        rclpy.spin_once(node, timeout_sec=0.05)
        if node.message_count != count:
            count, last = node.message_count, time.monotonic()


if __name__ == '__main__':
    sys.exit(main())

"""Mission recorder: every topic to rosbag2 bags written with ``rosbags`` (MCAP + zstd chunks).

The recorder discovers topics as they appear (every ``discovery_period``, 10 ms), subscribes
with raw CDR (no deserialisation) and writes rosbag2 *segments*: ``<bag_dir>/segment_0000``,
``segment_0001``, ... each a complete rosbag2 bag (metadata.yaml + one ``.mcap``) closed every
``segment_duration`` seconds of steady (wall) time. Design (docs/recording.md):

* The subscription callbacks only count and enqueue ``(topic, receive time, bytes)`` on a
  bounded queue (``queue_size``); one writer thread writes, rolls segments over (close +
  open) and counts the ``/clock`` steps, off the subscription path. A full queue drops the
  newest message and counts it.
* Subscriptions keep all (no silent keep-last overwrite in DDS); a message DDS reports lost
  (``message_lost``) is counted. QoS follows the publishers: reliable while every publisher
  is, transient local (latched history, including messages published before the recorder
  started) while every publisher is; a publisher with another QoS makes the recorder
  re-subscribe, both subscriptions run together for a while and the second copy of a message
  is dropped (:class:`plume_bringup.bagfiles.OverlapFilter`).
* The counts (:class:`plume_bringup.bagfiles.TopicCounts`) go to ``/diagnostics``, to
  ``<bag_dir>/recorder_stats.json`` (at every rollover and at close) and to each segment's
  ``metadata.yaml`` ``custom_data`` (``plume_recorder_stats``).
* SIGINT/SIGTERM stop the spin loop but not ROS: the recorder first drains what has already
  arrived (until no message came for ``DRAIN_QUIET`` s, at most ``DRAIN_LIMIT`` s), so the
  last messages of a mission (e.g. the status that declared the source) reach the bag, then
  the writer writes what is queued and closes the open segment (an exception through
  ``with Writer`` would abort the bag, docs/sources.md#bag-recording; we use ``open()`` …
  ``close()``).
* SIGKILL loses at most the open segment and what is queued; :func:`salvage_segment`
  recovers the segment's complete chunks afterwards with ``mcap``'s stream reader.

Timestamps are the recorder's ROS clock at reception (sim time under ``use_sim_time``).
All segments are read together with ``rosbags.highlevel.AnyReader([seg0, seg1, ...])``
(see :func:`segment_paths`).
"""

from __future__ import annotations

import json
import os
import pathlib
import queue
import signal
import sys
import threading
import time
from typing import Any, Dict, Optional, Tuple

import rclpy
from plume_common.diagnostics import Diagnostics, OK, WARN
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

from plume_bringup.bagfiles import (ClockSteps, clock_stamp_ns, narrowed_qos, OverlapFilter,
                                    RECORDER_PARAMETERS, STATS_KEY, TopicCounts, write_stats)
from plume_bringup.bagfiles import segment_paths  # noqa: F401 - the recorder's layout
from plume_bringup.topics import (message_class, parse_throttle, publisher_offer,
                                  SKIPPED_TOPICS, typestore)

DRAIN_QUIET = 0.3     # s of wall time without a message that ends the drain after a stop
DRAIN_LIMIT = 5.0     # s of wall time the drain may take at most
OVERLAP_MIN = 1.0     # s both subscriptions of a re-matched topic run, once the new one matched
OVERLAP_MAX = 5.0     # s they run at most
CLOSE_LIMIT = 60.0    # s the writer may take to write what is queued at close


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
    store = typestore()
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


def _subscription_qos(profile: Tuple[bool, bool]) -> QoSProfile:
    """Return the recording QoS for a (reliable, transient_local) profile: keep all.

    Keep-all lets DDS hold a burst the executor has not taken yet instead of overwriting it
    (a keep-last reader history drops silently); beyond DDS's resource limits the samples are
    reported lost (``message_lost``) and counted.
    """
    reliable, latched = profile
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL, depth=1000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class _TopicSubscription:
    """One recording subscription of a topic: its generation, profile and publisher count."""

    def __init__(self, generation: int, profile: Tuple[bool, bool], publishers: int) -> None:
        self.generation = generation
        self.profile = profile
        self.publishers = publishers
        self.handle = None


class _Overlap:
    """A topic's old and new subscription running together while the QoS is re-matched."""

    def __init__(self, old: _TopicSubscription) -> None:
        self.old = old
        self.filter = OverlapFilter()
        self.started = time.monotonic()


_STOP = object()


class Recorder(Node):
    """Records every discovered topic into rosbag2 MCAP segments (see module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('recorder', **kwargs)
        for name, default in RECORDER_PARAMETERS.items():
            self.declare_parameter(name, default)
        g = self.get_parameter
        self.bag_dir = pathlib.Path(g('bag_path').value)
        self.segment_duration = float(g('segment_duration').value)
        self.storage = g('storage').value
        self.discovery_period = float(g('discovery_period').value)
        self.qos_check_period = float(g('qos_check_period').value)
        self.queue_size = int(g('queue_size').value)
        self.writer_delay = float(g('writer_delay').value)
        # 'topic:period' entries: keep at most one message per period (s, recorder clock) of
        # these topics, e.g. the world's 10 Hz filament snapshots (~45 kB each).
        self.throttle = parse_throttle(g('throttle_topics').value)
        self._last_written = {}
        for name, value in (('segment_duration', self.segment_duration),
                            ('discovery_period', self.discovery_period),
                            ('qos_check_period', self.qos_check_period),
                            ('queue_size', self.queue_size)):
            if not value > 0:
                raise ValueError(f'parameter {name} must be > 0, got {value}')
        if self.writer_delay < 0:
            raise ValueError(f'parameter writer_delay must be >= 0 s, got {self.writer_delay}')
        if self.storage not in ('mcap', 'sqlite3'):
            raise ValueError(
                f"parameter storage must be 'mcap' or 'sqlite3', got {self.storage!r}")
        self.bag_dir.mkdir(parents=True, exist_ok=True)
        self.typestore = typestore()
        self._raise_priority(int(g('nice').value))
        # written by the subscription side (this thread): topics, counts but 'written' and
        # 'write_errors'; by the writer thread: the segments, 'written', 'write_errors', clock
        self._types: Dict[str, str] = {}
        self._unrecordable = set()
        self.counts: Dict[str, TopicCounts] = {}
        self._subscriptions_by_topic: Dict[str, _TopicSubscription] = {}
        self._overlaps: Dict[str, _Overlap] = {}
        self._message_classes: Dict[str, Any] = {}
        self._recheck = set()
        self._generation = 0
        self.duplicates = 0
        self.rematches = 0
        self.queue_peak = 0
        self.message_count = 0          # messages taken from DDS (after de-duplication)
        self.clock_steps = ClockSteps(float(g('clock_step').value))
        self._queue: queue.Queue = queue.Queue(maxsize=self.queue_size)
        self._writer: Optional[Writer] = None
        self._connections = {}
        self._definitions: Dict[str, Tuple[str, str]] = {}
        self.rollover_seconds = []      # wall time of each rollover (close + open), writer thread
        self._segment_index = -1
        self._segment_started = 0.0
        self._closed = False
        self._open_segment()
        self._thread = threading.Thread(target=self._write_loop, name='recorder-writer',
                                        daemon=True)
        self._thread.start()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._discover()
        self.create_timer(self.discovery_period, self._discover, clock=steady)
        self.create_timer(self.qos_check_period, self._check_publishers, clock=steady)
        self.diagnostics = Diagnostics(self, 'recorder', str(self.bag_dir), period=0.0)
        self._lost_reported = 0
        self.diagnostics.add(self._loss_task)
        self.create_timer(1.0, self.diagnostics.publish, clock=steady)

    def _raise_priority(self, nice: int) -> None:
        """Ask for the ``nice`` priority: a recorder starved of CPU loses what DDS cannot hold.

        Without the permission (an unprivileged user asking for less than 0) the priority
        stays as it is; that is logged, not an error.
        """
        try:
            current = os.getpriority(os.PRIO_PROCESS, 0)
            if nice < current:
                os.setpriority(os.PRIO_PROCESS, 0, nice)
        except (OSError, AttributeError) as error:
            self.get_logger().info(f'process priority left as it is (nice {nice}: {error})')

    # -- the writer thread: segments and writes, off the subscription path ------------------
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
        self._segment_started = time.monotonic()

    def _close_segment(self, final: bool = False) -> None:
        if self._writer is None:
            return
        stats = self.stats(closed=final)
        try:
            self._writer.set_custom_data(STATS_KEY, json.dumps(
                {'lost_total': stats['lost_total'], 'clock': stats['clock'],
                 'lost_by_topic': {t: c['lost'] for t, c in stats['topics'].items()
                                   if c['lost']}}, sort_keys=True))
        finally:
            self._writer.close()
            self._writer = None
        write_stats(self.bag_dir, self.stats(closed=final))

    def _write_loop(self) -> None:
        while True:
            try:
                item = self._queue.get(timeout=0.05)
            except queue.Empty:
                item = None
            if item is _STOP:
                break
            if time.monotonic() - self._segment_started >= self.segment_duration:
                began = time.monotonic()
                try:
                    self._close_segment()
                    self._open_segment()
                except Exception as error:  # noqa: BLE001 - the thread must keep writing
                    self.get_logger().error(f'segment rollover failed: {error}')
                self.rollover_seconds.append(time.monotonic() - began)
            if item is not None:
                self._write(*item)
        self._close_segment(final=True)

    def _add_connection(self, topic: str):
        """Add ``topic`` to the open segment (definitions generated once per type)."""
        type_name = self._types[topic]
        definition = self._definitions.get(type_name)
        if definition is None:
            connection = self._writer.add_connection(topic, type_name, typestore=self.typestore)
            self._definitions[type_name] = (connection.msgdef.data, connection.digest)
            return connection
        return self._writer.add_connection(topic, type_name, msgdef=definition[0],
                                           rihs01=definition[1])

    def _write(self, topic: str, stamp: int, data: bytes) -> None:
        counts = self.counts[topic]
        if self.writer_delay > 0:
            time.sleep(self.writer_delay)
        try:
            connection = self._connections.get(topic)
            if connection is None:
                connection = self._connections[topic] = self._add_connection(topic)
            self._writer.write(connection, stamp, data)
        except Exception as error:  # noqa: BLE001 - counted, reported, never fatal
            counts.write_errors += 1
            if topic not in self._unrecordable:
                self._unrecordable.add(topic)
                self.get_logger().error(f'cannot write {topic} ({self._types[topic]}): {error}')
            return
        counts.written += 1
        if topic == '/clock':
            stamp_ns = clock_stamp_ns(data)
            if stamp_ns is not None:
                self.clock_steps.add(stamp_ns)

    # -- discovery and QoS matching ----------------------------------------------------------
    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._types or topic in SKIPPED_TOPICS or not types:
                continue
            if self.count_publishers(topic) == 0:
                continue            # known only from a subscriber so far: match QoS later
            type_name = types[0]
            try:
                cls = message_class(type_name)
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(f'cannot import {type_name}; not recording {topic}')
                self._types[topic] = type_name
                self._unrecordable.add(topic)
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            self._types[topic] = type_name
            self.counts[topic] = TopicCounts()
            self._message_classes[topic] = cls
            self._subscribe(topic, narrowed_qos(None, [publisher_offer(p) for p in publishers]),
                            len(publishers))
        for topic in list(self._recheck):
            self._recheck.discard(topic)
            self._match(topic)
        self._end_overlaps()

    def _subscribe(self, topic: str, profile: Tuple[bool, bool], publishers: int) -> None:
        self._generation += 1
        record = _TopicSubscription(self._generation, profile, publishers)
        events = SubscriptionEventCallbacks(
            message_lost=lambda info, t=topic, r=record: self._on_lost(t, r, info),
            incompatible_qos=lambda info, t=topic: self._recheck.add(t))
        record.handle = self.create_subscription(
            self._message_classes[topic], topic,
            lambda data, t=topic, r=record: self._on_message(t, r, data),
            _subscription_qos(profile), raw=True, event_callbacks=events)
        self._subscriptions_by_topic[topic] = record

    def _check_publishers(self) -> None:
        for topic, record in list(self._subscriptions_by_topic.items()):
            if self.count_publishers(topic) != record.publishers:
                self._match(topic)

    def _match(self, topic: str) -> None:
        """Re-match a topic's subscription to its publishers' QoS (replace it if needed)."""
        record = self._subscriptions_by_topic.get(topic)
        if record is None:
            return
        publishers = self.get_publishers_info_by_topic(topic)
        record.publishers = len(publishers)
        if not publishers:
            return
        profile = narrowed_qos(record.profile, [publisher_offer(p) for p in publishers])
        if profile == record.profile:
            return
        if topic in self._overlaps:
            self._end_overlap(topic)
        offers = sorted(set(publisher_offer(p) for p in publishers))
        self.get_logger().info(
            f'{topic}: publishers now offer {offers}; '
            f're-subscribing {"reliable" if profile[0] else "best effort"}, '
            f'{"transient local" if profile[1] else "volatile"}')
        self.rematches += 1
        self._overlaps[topic] = _Overlap(record)
        self._subscribe(topic, profile, len(publishers))

    def _end_overlaps(self) -> None:
        now = time.monotonic()
        for topic, overlap in list(self._overlaps.items()):
            record = self._subscriptions_by_topic[topic]
            matched = record.handle.get_publisher_count() >= record.publishers
            age = now - overlap.started
            if (matched and age >= OVERLAP_MIN) or age >= OVERLAP_MAX:
                self._end_overlap(topic)

    def _end_overlap(self, topic: str) -> None:
        overlap = self._overlaps.pop(topic)
        self.duplicates += overlap.filter.duplicates
        self.destroy_subscription(overlap.old.handle)

    # -- the subscription path: count and enqueue only --------------------------------------
    def _on_message(self, topic: str, record: _TopicSubscription, data: bytes) -> None:
        overlap = self._overlaps.get(topic)
        if overlap is not None:
            side = 'old' if record is overlap.old else 'new'
            if not overlap.filter.keep(side, data):
                return
        counts = self.counts[topic]
        counts.received += 1
        self.message_count += 1
        now = self.get_clock().now().nanoseconds
        period = self.throttle.get(topic)
        if period is not None:
            if now - self._last_written.get(topic, -10**18) < period * 1e9:
                counts.throttled += 1
                return
            self._last_written[topic] = now
        try:
            self._queue.put_nowait((topic, now, data))
        except queue.Full:
            counts.queue_dropped += 1      # the newest is dropped: what is queued stays
            return
        size = self._queue.qsize()
        if size > self.queue_peak:
            self.queue_peak = size

    def _on_lost(self, topic: str, record: _TopicSubscription, info) -> None:
        overlap = self._overlaps.get(topic)
        if overlap is not None and record is overlap.old:
            return        # the new subscription may still have them; it reports its own
        self.counts[topic].dds_lost += int(info.total_count_change)

    # -- reporting ---------------------------------------------------------------------------
    def stats(self, closed: bool = False) -> Dict[str, Any]:
        """Return the recorder's counts: per topic, ``/clock`` steps, totals."""
        topics = {topic: counts.as_dict() for topic, counts in list(self.counts.items())}
        return {
            'bag_dir': str(self.bag_dir),
            'closed': closed,
            'segments': self._segment_index + 1,
            'topics': topics,
            'clock': self.clock_steps.as_dict(),
            'lost_total': sum(c['lost'] for c in topics.values()),
            'received_total': sum(c['received'] for c in topics.values()),
            'written_total': sum(c['written'] for c in topics.values()),
            'queue_size': self.queue_size,
            'queue_peak': self.queue_peak,
            'rollover_max_s': round(max(self.rollover_seconds, default=0.0), 4),
            'rematches': self.rematches,
            'rematch_duplicates': self.duplicates + sum(
                o.filter.duplicates for o in list(self._overlaps.values())),
            'unrecordable': sorted(self._unrecordable),
        }

    def _loss_task(self) -> Tuple[int, str, Dict[str, object]]:
        stats = self.stats()
        values: Dict[str, object] = {
            'lost_total': stats['lost_total'], 'written_total': stats['written_total'],
            'queue_length': self._queue.qsize(), 'queue_peak': self.queue_peak,
            'clock_missing_steps': stats['clock']['missing'], 'segments': stats['segments']}
        for topic, counts in stats['topics'].items():
            if counts['lost']:
                values[f'lost {topic}'] = counts['lost']
        new, self._lost_reported = stats['lost_total'] - self._lost_reported, \
            stats['lost_total']
        if new:
            return WARN, f'{new} messages lost in the last period', values
        return OK, '', values

    def close(self) -> None:
        """Write what is queued, close the open segment and write the counts (idempotent)."""
        if self._closed:
            return
        self._closed = True
        try:
            # behind a full queue (a slow disk) or a dead writer, do not wait for ever
            self._queue.put(_STOP, timeout=CLOSE_LIMIT)
        except queue.Full:
            self.get_logger().error(f'the writer queue stayed full for {CLOSE_LIMIT} s')
        self._thread.join(timeout=CLOSE_LIMIT)
        if self._thread.is_alive():
            self.get_logger().error(f'the writer did not finish within {CLOSE_LIMIT} s')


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
    # the writer thread hands the interpreter back to the subscription path within 1 ms
    # (default 5 ms: a DDS backlog would be taken at ~200 messages/s while the writer works)
    sys.setswitchinterval(0.001)
    stop = []
    for number in (signal.SIGINT, signal.SIGTERM):
        signal.signal(number, lambda *_: stop.append(True))
    node = None
    executor = make_executor()
    try:
        node = Recorder()
        executor.add_node(node)
        while not stop and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
        drain(node, executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.close()
            stats = node.stats(closed=True)
            print(f'[recorder] recorded {stats["written_total"]} of {stats["received_total"]} '
                  f'messages received in {stats["segments"]} segments to {node.bag_dir}; '
                  f'{stats["lost_total"]} counted lost, {stats["clock"]["missing"]} /clock '
                  f'steps missing', file=sys.stderr)
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
    return 0


def make_executor():
    """Return rclpy's events executor (C++ dispatch), or the single-threaded one on request.

    Measured here: the events executor took 10 kHz of small messages without a loss where the
    wait-set executor lost 4 % at 5 kHz (docs/recording.md); ``PLUME_RECORDER_EXECUTOR=single``
    selects the latter.
    """
    if os.environ.get('PLUME_RECORDER_EXECUTOR', 'events') == 'events':
        return EventsExecutor()
    return SingleThreadedExecutor()


def drain(node: Recorder, executor, quiet: float = DRAIN_QUIET,
          limit: float = DRAIN_LIMIT) -> None:
    """Take what has already arrived after a stop.

    Spins until the spins of ``quiet`` s took no new message, or ``limit`` s in all. The quiet
    time is judged after a spin, so a recorder that got no CPU for a while still takes what
    waits in DDS before it stops.
    """
    start = last = time.monotonic()
    count = node.message_count
    while rclpy.ok():
        executor.spin_once(timeout_sec=0.05)
        now = time.monotonic()
        if node.message_count != count:
            count, last = node.message_count, now
        elif now - last >= quiet:
            return
        if now - start >= limit:
            return


if __name__ == '__main__':
    sys.exit(main())

"""Where a recording's rosbag2 segments are, the recorder's parameters and its loss bookkeeping.

ROS-free: the analysis, the runner, the launcher's summary and the mission loader use it, and
the recorder node (:mod:`plume_bringup.recorder`) keeps its counts with these classes.
"""

from __future__ import annotations

import collections
import json
import os
import pathlib
import struct
from typing import Any, Dict, List, Optional, Sequence, Tuple

#: the recorder node's ROS parameters (``plume_bringup.recorder.Recorder`` declares these):
#: name -> default
RECORDER_PARAMETERS: Dict[str, Any] = {
    'bag_path': 'bags/recording',   # directory of the segments
    'segment_duration': 30.0,       # s of steady time per segment
    'storage': 'mcap',              # mcap | sqlite3
    'discovery_period': 0.01,       # s between looks for new topics (~55 us each)
    'qos_check_period': 0.5,        # s between checks of the known topics' publishers
    'throttle_topics': [''],        # 'topic:period_s': at most one message per period
    'queue_size': 20000,            # messages waiting for the writer thread; beyond: dropped
    'writer_delay': 0.0,            # s the writer waits per message (tests: a slow writer)
    'clock_step': 0.0,              # s of sim time per /clock step; 0 = learnt from /clock
    'nice': -5,                     # process priority to ask for (kept if not permitted)
}

#: the recorder's loss counts, in the bag folder beside the segments (rewritten at every
#: rollover and at close) and, per segment, in ``metadata.yaml`` ``custom_data``
STATS_FILE = 'recorder_stats.json'
STATS_KEY = 'plume_recorder_stats'
#: per-topic counts that are losses (the rest are bookkeeping: received, written, throttled)
LOSS_KINDS = ('dds_lost', 'queue_dropped', 'write_errors')


def segment_paths(bag_dir) -> List[pathlib.Path]:
    """Return the complete segments (folders with metadata.yaml) of a recording, in order."""
    bag_dir = pathlib.Path(bag_dir)
    if (bag_dir / 'metadata.yaml').exists():
        return [bag_dir]
    return sorted(p.parent for p in bag_dir.glob('segment_*/metadata.yaml'))


class TopicCounts:
    """Per-topic message counts of a recording (plain ints; see :data:`LOSS_KINDS`).

    ``received``: taken from DDS by the recorder; ``throttled``: skipped on purpose
    (``throttle_topics``); ``dds_lost``: reported lost by DDS before the recorder could take
    them (``message_lost`` events: sequence gaps, full reader history); ``queue_dropped``: the
    writer's queue was full (the newest message is dropped); ``written``: in the bag;
    ``write_errors``: the storage raised on write.
    """

    FIELDS = ('received', 'throttled', 'dds_lost', 'queue_dropped', 'written', 'write_errors')

    def __init__(self) -> None:
        for name in self.FIELDS:
            setattr(self, name, 0)

    def lost(self) -> int:
        """Return the messages counted as lost."""
        return sum(getattr(self, kind) for kind in LOSS_KINDS)

    def as_dict(self) -> Dict[str, int]:
        """Return the counts, with ``lost`` (their loss total)."""
        values = {name: getattr(self, name) for name in self.FIELDS}
        values['lost'] = self.lost()
        return values


class ClockSteps:
    """Counts the missing steps of a regular ``/clock`` (sim time advancing in fixed steps).

    The world publishes one ``/clock`` per step of ``step`` s and repeats the current time
    while it waits; a jump of ``k`` steps between consecutive stamps is ``k - 1`` missing
    steps, a repeat (or a stamp going back) is none. Without a given step the smallest
    forward difference of the first ``learn`` differences is taken as the step, and the
    differences seen while learning are counted once it is known.
    """

    def __init__(self, step: float = 0.0, learn: int = 20) -> None:
        self.step_ns = int(round(step * 1e9)) if step > 0 else 0
        self.learn = learn
        self._pending: List[int] = []
        self.last_ns: Optional[int] = None
        self.steps = 0          # forward steps seen (ticks that advanced the clock)
        self.missing = 0

    def add(self, stamp_ns: int) -> None:
        """Account for one ``/clock`` stamp (ns), in reception order."""
        last = self.last_ns
        if last is not None and stamp_ns <= last:
            return                       # a repeat of the current time (or a step back)
        self.last_ns = stamp_ns
        if last is None:
            return
        diff = stamp_ns - last
        if self.step_ns:
            self._count(diff)
            return
        self._pending.append(diff)
        if len(self._pending) >= self.learn:
            self.step_ns = min(self._pending)
            for value in self._pending:
                self._count(value)
            self._pending = []

    def _jumps(self, diff: int, step_ns: int) -> int:
        return max(1, int(round(diff / step_ns)))

    def _count(self, diff: int) -> None:
        jumps = self._jumps(diff, self.step_ns)
        self.steps += jumps
        self.missing += jumps - 1

    def as_dict(self) -> Dict[str, Any]:
        """Return the step (s), the steps covered and the missing steps."""
        steps, missing, step_ns = self.steps, self.missing, self.step_ns
        if not step_ns and self._pending:           # too short to learn: the best guess
            step_ns = min(self._pending)
            jumps = [self._jumps(diff, step_ns) for diff in self._pending]
            steps, missing = sum(jumps), sum(jumps) - len(jumps)
        return {'step': step_ns * 1e-9, 'steps': steps, 'missing': missing}


def clock_stamp_ns(data: bytes) -> Optional[int]:
    """Return the stamp (ns) of a CDR-serialised ``rosgraph_msgs/Clock``, or None if malformed."""
    if len(data) < 12:
        return None
    order = '<' if data[1] & 1 else '>'
    sec, nanosec = struct.unpack_from(order + 'iI', data, 4)
    return sec * 1_000_000_000 + nanosec


class OverlapFilter:
    """Drops the second copy of a message received by two subscriptions of one topic at once.

    While a topic's subscription is replaced (a publisher with another QoS appeared), the old
    and the new subscription both run for a while and receive the same messages from the
    publishers they share. Each copy is looked up among the other subscription's not yet
    matched messages (a multiset of raw bytes): found, it is the duplicate and dropped;
    otherwise it is recorded and remembered for the other side. Messages only one of them
    receives (from a publisher only the new one matches) are always recorded.
    """

    def __init__(self) -> None:
        self._unmatched = {'old': collections.Counter(), 'new': collections.Counter()}
        self.duplicates = 0

    def keep(self, side: str, data: bytes) -> bool:
        """Return True if the copy of ``data`` that ``side`` ('old' | 'new') got is recorded."""
        other = self._unmatched['new' if side == 'old' else 'old']
        if other[data] > 0:
            other[data] -= 1
            if not other[data]:
                del other[data]
            self.duplicates += 1
            return False
        self._unmatched[side][data] += 1
        return True


def narrowed_qos(current: Optional[Tuple[bool, bool]],
                 publishers: Sequence[Tuple[bool, bool]]) -> Tuple[bool, bool]:
    """Return the (reliable, transient_local) a recording subscription needs.

    ``publishers`` are the (reliable, transient_local) offers of the topic's publishers. A
    reliable subscription does not match a best-effort publisher and a transient-local one
    does not match a volatile publisher, so each holds only while every publisher offers it.
    Starting from ``current`` (the subscription's profile, None for a new topic) the profile
    only ever narrows: a best-effort or volatile subscription still receives from reliable and
    transient-local publishers, and going back would replay latched history (duplicates).
    """
    reliable = all(p[0] for p in publishers)
    latched = bool(publishers) and all(p[1] for p in publishers)
    if current is not None:
        reliable = reliable and current[0]
        latched = latched and current[1]
    return reliable, latched


def write_stats(bag_dir, stats: Dict[str, Any]) -> pathlib.Path:
    """Write the recorder's counts to ``<bag_dir>/recorder_stats.json`` (atomically)."""
    path = pathlib.Path(bag_dir) / STATS_FILE
    tmp = path.with_suffix('.json.tmp')
    tmp.write_text(json.dumps(stats, indent=1, sort_keys=True))
    os.replace(tmp, path)
    return path


def read_stats(bag_dir) -> Optional[Dict[str, Any]]:
    """Return the recorder's counts of a recording (None if it left none or they are unreadable).

    ``bag_dir`` is the folder of the segments, or a run directory holding ``bag/``.
    """
    bag_dir = pathlib.Path(bag_dir)
    for path in (bag_dir / STATS_FILE, bag_dir / 'bag' / STATS_FILE):
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError):
            continue
    return None


def loss_summary(stats: Optional[Dict[str, Any]]) -> Dict[str, Any]:
    """Return the compact loss report of a run's summary from the recorder's counts.

    ``lost_total``, ``clock_missing_steps``, ``lost_by_topic`` (topics with losses only, by
    kind), ``complete`` (whether the recorder closed its bag itself) and the totals.
    """
    if not stats:
        return {'available': False}
    topics = stats.get('topics', {})
    lost = {topic: {kind: counts.get(kind, 0) for kind in LOSS_KINDS if counts.get(kind)}
            for topic, counts in topics.items() if counts.get('lost')}
    return {
        'available': True,
        'complete': bool(stats.get('closed')),
        'lost_total': sum(counts.get('lost', 0) for counts in topics.values()),
        'received_total': sum(counts.get('received', 0) for counts in topics.values()),
        'written_total': sum(counts.get('written', 0) for counts in topics.values()),
        'clock_missing_steps': stats.get('clock', {}).get('missing', 0),
        'lost_by_topic': lost,
    }

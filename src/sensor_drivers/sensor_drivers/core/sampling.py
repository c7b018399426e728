"""Sample instants in sim time and checks of the world's truth (ROS-free).

Why a simulated driver needs its own schedule: a node-clock timer fires at most once per
clock update, and ``/clock`` is taken with depth 1, best effort. When the executor cannot keep
up with the world (a busy host, a high real-time factor), clock updates are skipped, sim time
advances several world steps at once and a 20 Hz timer over 32 ms steps fires every second or
third step: 11-14 Hz. :class:`SampleSchedule` instead lists every sample instant
``t0 + k / rate`` the clock has passed, so a driver publishes its configured rate in sim time
whatever the real-time factor; each reading is stamped with its instant. Instants older than
``max_catch_up`` s are skipped and counted (the reading would be too late to be useful).

:class:`TruthHistory` keeps the last truths received with their stamps, so a reading at an
instant uses the truth in force then, not a later one.

:func:`sample_horizon` holds an instant back until the truths stamped at or after it have
arrived, so a late truth is not replaced by an older one.

The ``*_problem`` functions name why a truth message is unusable (``None`` when it is fine);
the nodes count the reasons (``plume_common.guards.RejectCounter``).
"""

from __future__ import annotations

import collections
import math
from typing import Any, List, Optional, Sequence

from plume_common.guards import finite, finite_sequence, message_stamp_problem, SALINITY_BOUNDS

POSITION_LIMIT = 1.0e7
"""m, largest plausible |coordinate| of a pose in the map frame."""
FLOW_LIMIT = 100.0
"""m/s, largest plausible |flow component|."""
VALUE_LIMIT = 1.0e12
"""Largest plausible |odour concentration| (world units)."""
SALINITY_RANGE = SALINITY_BOUNDS       # ppt (plume_common.guards)
"""ppt, plausible salinity truth."""
TRUTH_FUTURE_TOLERANCE = 1.0
"""s a truth's stamp may lead the node's clock (the world stamps before ``/clock``)."""
TRUTH_EXPIRY = 10.0
"""s, a truth stamped longer ago than this is stale."""
TRUTH_HOLD = 1.0
"""s, a truth stream silent for longer no longer holds sample instants back."""


def sample_horizon(now: float, histories: Sequence['TruthHistory']) -> float:
    """Latest instant (s) a reading can be computed for at ``now``.

    An instant waits until every live truth stream has delivered a truth stamped at or after
    it (the world publishes its truth just before the step's ``/clock``, but the messages
    can arrive after the clock). A stream silent for over :data:`TRUTH_HOLD` s does not hold
    the instants back (its last value is held); nor does anything when a stream carries no
    stamps (its truths cannot be placed in time, so the newest is used at once).
    """
    horizon = now
    for history in histories:
        stamp = history.newest_stamp
        if stamp == 0.0:
            return now
        if stamp is not None and 0.0 <= now - stamp <= TRUTH_HOLD:
            horizon = min(horizon, stamp)
    return horizon


class SampleSchedule:
    """The sample instants ``t0 + k * period`` a clock has passed.

    Parameters
    ----------
    rate : float
        Hz (> 0).
    max_catch_up : float
        s, instants older than this at :meth:`due` are skipped (counted in ``skipped``).
    """

    def __init__(self, rate: float, max_catch_up: float = 2.0) -> None:
        if not (finite(rate) and rate > 0.0):
            raise ValueError(f'rate: must be > 0 Hz, got {rate}')
        self.period = 1.0 / float(rate)
        self.max_catch_up = float(max_catch_up)
        self.t0: Optional[float] = None
        self.k = 0
        self.last_now = -math.inf
        self.skipped = 0

    def reset(self) -> None:
        """Start again at the next :meth:`due` (e.g. while the inputs are missing)."""
        self.t0 = None

    def due(self, now: float) -> List[float]:
        """Return the instants in ``(previous call, now]`` (the first call returns ``[now]``).

        A clock that goes back restarts the schedule at ``now``.
        """
        if not finite(now):
            return []
        if self.t0 is None or now < self.last_now:
            self.t0, self.k = float(now), 0
        self.last_now = now
        out = []
        while True:
            t = self.t0 + self.k * self.period
            if t > now + 1e-9:
                return out
            if now - t > self.max_catch_up:
                missed = int((now - self.max_catch_up - t) / self.period) + 1
                self.k += missed
                self.skipped += missed
                continue
            out.append(t)
            self.k += 1


class TruthHistory:
    """The last ``size`` truths with their stamps (s); :meth:`at` picks the one in force."""

    def __init__(self, size: int = 64) -> None:
        self.items: collections.deque = collections.deque(maxlen=size)

    def add(self, stamp: float, value: Any) -> None:
        """Record ``value`` stamped ``stamp`` (s; unstamped truths: 0)."""
        if self.items and stamp < self.items[-1][0]:
            self.items.clear()   # the world restarted: forget the future
        self.items.append((stamp, value))

    def latest(self) -> Any:
        """The newest truth (None before the first)."""
        return self.items[-1][1] if self.items else None

    @property
    def newest_stamp(self) -> Optional[float]:
        """Stamp (s) of the newest truth (None before the first)."""
        return self.items[-1][0] if self.items else None

    def at(self, t: float) -> Any:
        """The newest truth stamped at or before ``t`` (the oldest held if none is)."""
        if not self.items:
            return None
        for stamp, value in reversed(self.items):
            if stamp <= t + 1e-6:
                return value
        return self.items[0][1]

    def __bool__(self) -> bool:
        """True once a truth arrived."""
        return bool(self.items)


def truth_stamp_problem(stamp: float, now: float) -> Optional[str]:
    """Why a truth stamped ``stamp`` is unusable at ``now`` (0 = unstamped: fine), or None."""
    return message_stamp_problem(stamp, now, TRUTH_FUTURE_TOLERANCE, TRUTH_EXPIRY)


def pose_problem(x: float, y: float, z: float, quaternion: Sequence[float]) -> Optional[str]:
    """Why a ground-truth pose is unusable, or None."""
    if not finite(x, y, z) or not finite_sequence(quaternion):
        return 'pose_not_finite'
    if max(abs(x), abs(y), abs(z)) > POSITION_LIMIT:
        return 'pose_out_of_range'
    if not 1e-6 < math.fsum(q * q for q in quaternion) < 1e6:
        return 'pose_quaternion'
    return None


def flow_problem(x: float, y: float, z: float) -> Optional[str]:
    """Why a flow truth (m/s) is unusable, or None."""
    if not finite(x, y, z):
        return 'flow_not_finite'
    if max(abs(x), abs(y), abs(z)) > FLOW_LIMIT:
        return 'flow_out_of_range'
    return None


def value_problem(value: float, name: str, low: float = -VALUE_LIMIT,
                  high: float = VALUE_LIMIT) -> Optional[str]:
    """Why a scalar truth ``name`` is unusable (``<name>_not_finite`` / ``_out_of_range``)."""
    if not finite(value):
        return f'{name}_not_finite'
    if not low <= float(value) <= high:
        return f'{name}_out_of_range'
    return None

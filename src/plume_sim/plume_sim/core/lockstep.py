"""Lockstep of the world with the controllers (ROS-free): step only when they have caught up.

At real-time factor 0 the world runs as fast as its controllers allow. A controller on a
sim-time timer of period ``P`` ticks on the first world step at or after each multiple of
``P`` and stamps its command (``cmd_vel`` or ``reference``) with that step's time; the world
node applies a command and witnesses its stamp in the same callback, so a witness never
precedes its command. The world may step
from ``t`` to ``t + dt`` only when every controller has published the output of its last tick
at or before ``t``: then every command computed at ``t`` acts from the step after ``t``, as in
the headless runner, whatever the machine's speed.

A controller whose period is not configured is paced by a lead instead: the world stays within
``max(lead, 1.5 P_est + 2 dt)`` of its latest stamp, ``P_est`` the median of its last 21 gaps
between stamps (a controller on a timer longer than ``lead`` is then still released); until a
gap is known the lead doubles every ``grow_after`` s of wall time spent waiting. A controller
that publishes nothing new for ``timeout`` s of wall time is not waited for until it publishes
again (a crashed or stopped node must not freeze the world); every such release is counted.

Only a plausible stamp may witness (:meth:`LockstepGate.stamp_problem`): one that is not
finite, lies in the future of the world beyond a tolerance, or is older than the robot's last
witnessed stamp (a tick already seen, so older than the tick expected next) is rejected by the
world node before it is applied or witnessed. Such a command neither releases a tick (a future
stamp would otherwise exempt the robot from the lockstep for ever) nor blocks one (the gate
keeps waiting for the controller's real output, and a controller that only ever sends bad
stamps is released by the ``timeout`` like a silent one).
"""

from __future__ import annotations

import math
from collections import deque
from typing import Deque, Dict, List, Mapping, Optional, Sequence

EPS = 1e-9


def parse_control_periods(entries: Sequence[str]) -> Dict[str, float]:
    """Parse the world node's ``control_periods`` parameter: ``['robot:seconds', ...]``.

    Empty entries are skipped (ROS cannot type an empty list, the launcher passes ``['']``).

    Raises
    ------
    ValueError
        naming the malformed entry.
    """
    periods: Dict[str, float] = {}
    for entry in entries:
        if not entry.strip():
            continue
        robot, _, value = entry.partition(':')
        try:
            periods[robot.strip()] = float(value)
        except ValueError:
            raise ValueError(f"control_periods: entry {entry!r} must be 'robot:seconds'") \
                from None
    return periods


def next_tick(last_stamp: Optional[float], period: float) -> float:
    """Return the sim time (s) from which a controller's next tick is due.

    With no output yet, the first tick of a timer created at t = 0 is due at ``period``.
    """
    if last_stamp is None:
        return period
    return (math.floor(last_stamp / period + 1e-6) + 1) * period


class LockstepGate:
    """Decide whether the world may take its next step.

    Parameters
    ----------
    periods : mapping of str to float
        Robot -> control period (s) of its controller; robots absent here are paced by
        ``lead``.
    lead : float
        s, maximum lead over a controller of unknown period (0 disables the gate).
    timeout : float
        s of wall time after which a silent controller is no longer waited for.
    dt : float
        s, the world step (for the learnt lead).
    max_lead : float
        s, cap of a learnt or grown lead.
    grow_after : float
        s of wall time waiting after which an unknown lead doubles.
    """

    def __init__(self, periods: Mapping[str, float], lead: float = 0.25,
                 timeout: float = 2.0, dt: float = 0.0, max_lead: float = 5.0,
                 grow_after: float = 0.25) -> None:
        for robot, period in periods.items():
            if not (isinstance(period, (int, float)) and period > 0 and math.isfinite(period)):
                raise ValueError(f'control period of {robot}: must be > 0 s, got {period!r}')
        if not lead >= 0.0:
            raise ValueError(f'lead: must be >= 0 s, got {lead!r}')
        if not timeout > 0.0:
            raise ValueError(f'timeout: must be > 0 s, got {timeout!r}')
        self.periods = {str(r): float(p) for r, p in periods.items()}
        self.lead = float(lead)
        self.timeout = float(timeout)
        self.stamps: Dict[str, Optional[float]] = {}
        self.exempt: set = set()
        self.releases = 0
        self.dt = float(dt)
        self.max_lead = float(max_lead)
        self.grow_after = float(grow_after)
        self.leads: Dict[str, float] = {}
        self._gaps: Dict[str, Deque[float]] = {}
        self._blocked_since: Optional[float] = None
        self._grown_at: Optional[float] = None

    def add(self, robot: str) -> None:
        """Register a robot whose controller may publish stamped outputs."""
        self.stamps.setdefault(robot, None)
        self.leads.setdefault(robot, self.lead)

    def stamp_problem(self, robot: str, stamp: float, now: float,
                      future_tolerance: float) -> Optional[str]:
        """Return why a command stamp (s) of ``robot`` must not witness at ``now``, or None.

        Parameters
        ----------
        robot : str
            The commanded robot.
        stamp : float
            The command's stamp (sim time, s).
        now : float
            The world's time (s): a controller's clock is the world's ``/clock``, never ahead.
        future_tolerance : float
            s a stamp may exceed ``now`` (rounding of the stamp messages; one step is ample).

        Returns
        -------
        str or None
            ``'stamp_not_finite'``, ``'stamp_future'``, ``'stamp_stale'`` (older than the
            robot's last witnessed stamp) or None. Nothing is recorded: the caller counts.
        """
        if not (math.isfinite(stamp) and math.isfinite(now)):
            return 'stamp_not_finite'
        if stamp > now + future_tolerance:
            return 'stamp_future'
        last = self.stamps.get(robot)
        if last is not None and stamp < last - EPS:
            return 'stamp_stale'
        return None

    def witness(self, robot: str, stamp: float) -> bool:
        """Record a stamped output of ``robot`` at sim time ``stamp`` (s).

        Returns
        -------
        bool
            False (ignored) for a stamp that is not finite or older than the last one.
        """
        if not math.isfinite(stamp):
            return False
        self.add(robot)
        last = self.stamps[robot]
        self.exempt.discard(robot)
        if last is not None and stamp < last:
            return False
        if last is not None and stamp > last and robot not in self.periods:
            gaps = self._gaps.setdefault(robot, deque(maxlen=21))
            gaps.append(stamp - last)
            estimate = sorted(gaps)[len(gaps) // 2]
            self.leads[robot] = min(max(self.lead, 1.5 * estimate + 2.0 * self.dt),
                                    self.max_lead)
        self.stamps[robot] = float(stamp)
        return True

    def blocking(self, t: float, present: Optional[Mapping[str, bool]] = None) -> List[str]:
        """Return the robots the world must wait for before stepping from ``t`` (s).

        ``present`` maps robots to whether their controller exists (publishers seen); an
        absent controller is not waited for.
        """
        out = []
        for robot, stamp in self.stamps.items():
            if robot in self.exempt or (present is not None and not present.get(robot, True)):
                continue
            period = self.periods.get(robot)
            if period is not None:
                if t >= next_tick(stamp, period) - EPS:
                    out.append(robot)
            elif self.lead > 0.0 and t - (stamp or 0.0) > self.leads[robot] + EPS:
                out.append(robot)
        return out

    def ready(self, t: float, wall: float, present: Optional[Mapping[str, bool]] = None
              ) -> bool:
        """Return True if the world may step from ``t``; ``wall`` is a monotonic clock (s).

        A wait longer than ``timeout`` releases the robots it waits for (they are exempt
        until they publish again) and counts one release.
        """
        blocking = self.blocking(t, present)
        if not blocking:
            self._blocked_since = None
            return True
        if self._blocked_since is None:
            self._blocked_since = self._grown_at = wall
            return False
        unknown = [r for r in blocking if r not in self.periods and r not in self._gaps]
        if unknown and wall - self._grown_at > self.grow_after:
            self._grown_at = wall
            for robot in unknown:
                self.leads[robot] = min(2.0 * self.leads[robot], self.max_lead)
            return False
        if wall - self._blocked_since < self.timeout:
            return False
        self.exempt.update(blocking)
        self.releases += 1
        self._blocked_since = None
        return True

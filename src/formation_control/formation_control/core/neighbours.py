"""What one tracer knows of its team mates (thesis 17.2.1, 17.2.3, 24.1), ROS-free.

:class:`Neighbourhood` keeps the range-and-bearing measurements of the robot's IR board, the
latest :class:`~formation_control.core.records.Share` of every team mate and the follower's
odour relayed in its ranging requests. From them it answers which neighbours are in the hybrid
graph now (static edges that are not stale plus transient collision links, 17.2.3), where a
neighbour is (with the pairwise mean range of 17.2.1) and the latest odour of every robot.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from formation_control.core import behaviours as bh
from formation_control.core.checks import odour_problem, range_problem, share_problem
from formation_control.core.formation import Formation
from formation_control.core.parameters import TracerParams
from formation_control.core.records import Share


@dataclasses.dataclass
class NeighbourMeasurement:
    """One range-and-bearing (and elevation) observation of a team mate, observer frame."""

    neighbour_id: str
    range: float        #: m
    bearing: float      #: rad, CCW from the observer's x axis
    elevation: float = 0.0  #: rad, above the observer's x-y plane
    t: float = 0.0      #: s, measurement time


def _finite(value: Optional[float]) -> bool:
    return value is not None and math.isfinite(value)


class Neighbourhood:
    """Neighbour bookkeeping of one robot: ranges, shares, relayed follower odour.

    Parameters
    ----------
    params : TracerParams
        Read at every call (``share_expiry``, ``range_period``, ``stale_cycles``,
        ``transient_edge_range``, ``pairwise_mean_ranges``, ``marine_leader``), so run-time
        changes take effect; the owner replaces it.
    robot_id : str
        This robot.
    formation : Formation
        Tracing formation: its members are the only robots measured or heard.
    dims : int
        2, or 3 with a flying robot (20.1).
    members : iterable of str, optional
        Every robot of the team (the tracing formation's by default; the tracer adds its
        finding formation's): only their ranges and shares are accepted.
    """

    def __init__(self, params: TracerParams, robot_id: str, formation: Formation,
                 dims: int, members: Optional[Sequence[str]] = None) -> None:
        self.params = params
        self.robot_id = robot_id
        self.formation = formation
        self.dims = dims
        self.members = frozenset(formation.robot_ids) | frozenset(members or ())
        self.measurements: Dict[str, NeighbourMeasurement] = {}
        self.shares: Dict[str, Tuple[float, Share]] = {}
        #: (reception time s, value) of the follower's relayed odour (24.1)
        self.follower_odour: Optional[Tuple[float, float]] = None

    # ---------------------------------------------------------------- inputs
    def add_range(self, measurement: NeighbourMeasurement) -> Optional[str]:
        """Keep the latest observation of each other formation member.

        Returns the reject reason of a measurement that is not used (not finite, out of the
        bounds of :mod:`formation_control.core.checks`, of this robot or of a robot outside
        the formation), else None.
        """
        if measurement.neighbour_id == self.robot_id:
            return 'range_own_id'
        if measurement.neighbour_id not in self.formation.robot_ids:
            return 'range_foreign_id'
        problem = range_problem(measurement.range, measurement.bearing, measurement.elevation)
        if problem:
            return problem
        self.measurements[measurement.neighbour_id] = measurement
        return None

    def add_share(self, share: Union[Share, Mapping[str, Any]], t: float) -> Optional[str]:
        """Store a team mate's share received at ``t`` (s); a mapping of its fields also does.

        A share relaying the follower's odour (24.1) updates it unless a newer one is held.
        Returns the reject reason of a share that is not stored (:func:`~formation_control.
        core.checks.share_problem`: a sender outside the team, inconsistent lengths,
        non-finite or implausible values), else None. Shares older than ``share_expiry`` are
        evicted, so the memory held is one share per team mate at most.
        """
        if not isinstance(share, Share):
            share = Share.from_mapping(share)
        sender = str(share.robot_id)
        if sender == self.robot_id:
            return 'share_own_id'
        problem = share_problem(share, self.members)
        if problem:
            return problem
        self.evict(t)
        self.shares[sender] = (t, share)
        if _finite(share.relayed_odour) and self.formation.follower_id:
            previous = self.follower_odour
            if previous is None or previous[0] <= t:
                self.follower_odour = (t, float(share.relayed_odour))
        return None

    def add_follower_odour(self, value: float, t: float) -> Optional[str]:
        """Take the follower's odour heard in its ranging request (24.1) at ``t`` (s).

        Returns the reject reason of a value that is not finite or implausible, else None.
        """
        problem = odour_problem(value)
        if problem:
            return problem
        if self.formation.follower_id:
            self.follower_odour = (t, float(value))
        return None

    def evict(self, t: float) -> None:
        """Drop the shares older than ``share_expiry`` at ``t`` (s): bounded memory."""
        expiry = self.params.share_expiry
        for rid in [rid for rid, (ts, _) in self.shares.items() if t - ts > expiry]:
            del self.shares[rid]

    # ---------------------------------------------------------------- queries
    def fresh_shares(self, t: float) -> Dict[str, Share]:
        """Shares received at most ``share_expiry`` before ``t``, by sender."""
        expiry = self.params.share_expiry
        return {rid: share for rid, (ts, share) in self.shares.items() if t - ts <= expiry}

    def _fresh_share(self, robot_id: str, t: float) -> Optional[Share]:
        """The share of ``robot_id`` if :meth:`fresh_shares` holds it at ``t``, else None."""
        entry = self.shares.get(robot_id)
        if entry is None or not t - entry[0] <= self.params.share_expiry:
            return None
        return entry[1]

    def odour_values(self, t: float, own: float) -> Dict[str, float]:
        """Latest non-expired max-filtered odour per robot, ``own`` for this one.

        A robot without a value (its max filter still empty, its share expired or NaN) is left
        out, so it does not count as a zero in the class means (17.1.1).
        """
        values = {}
        if _finite(own):
            values[self.robot_id] = own
        expiry = self.params.share_expiry
        for rid, (ts, share) in self.shares.items():       # the fresh shares
            value = share.max_filtered_odour
            if t - ts <= expiry and _finite(value):
                values[rid] = float(value)
        follower = self.formation.follower_id
        if follower and self.follower_odour is not None:
            ts, value = self.follower_odour
            if t - ts <= max(self.params.share_expiry, 0.0):
                values[follower] = value
        return values

    def stale_after(self) -> float:
        """Return the age (s) at which an edge without a new range drops (17.2.3)."""
        return self.params.stale_cycles * self.params.range_period

    def active(self, t: float, formation: Formation) -> List[str]:
        """Neighbours currently in the hybrid graph (17.2.3).

        Static-graph neighbours of ``formation`` with a range received in the last
        ``stale_cycles`` board cycles, plus any other formation member measured in that time
        closer than ``transient_edge_range`` (transient collision links). In the marine mode
        the positions come from the shares, so a static neighbour is active while its share
        with a position is fresh.
        """
        static = formation.neighbours(self.robot_id)
        if self.params.marine_leader:
            fresh = self.fresh_shares(t)
            return [r for r in static if r in fresh and fresh[r].has_position]
        horizon = self.stale_after()
        active = []
        for rid in formation.robot_ids:
            m = self.measurements.get(rid)
            if m is None or t - m.t >= horizon - 1e-9:
                continue
            if rid in static or m.range < self.params.transient_edge_range:
                active.append(rid)
        return active

    def measured(self, t: float) -> List[Tuple[str, float]]:
        """(id, range m) of the neighbours measured within the stale horizon, by id (17.2.1).

        What the robot broadcasts for the pairwise mean ranges of its team mates.
        """
        horizon = self.stale_after()
        return [(rid, m.range) for rid, m in sorted(self.measurements.items())
                if t - m.t < horizon]

    def relative_position(self, neighbour_id: str, t: float,
                          own_position: Optional[Sequence[float]] = None) -> np.ndarray:
        """Position of a neighbour relative to this robot, robot frame (map frame if marine).

        Uses the pairwise mean of the own and the neighbour's broadcast range (17.2.1). In the
        marine mode it is the difference of the shared and the own GPS positions
        (``own_position``, m, map; the origin while unknown).
        """
        if self.params.marine_leader:
            share = self._fresh_share(neighbour_id, t)
            if share is None:
                raise KeyError(neighbour_id)
            pos = share.position
            own = own_position if own_position is not None else np.zeros(2)
            return np.array([float(pos[0]) - own[0], float(pos[1]) - own[1]])
        m = self.measurements[neighbour_id]
        rng = m.range
        if self.params.pairwise_mean_ranges:
            share = self._fresh_share(neighbour_id, t)
            if share is not None:
                ids = share.neighbour_ids
                if not isinstance(ids, (tuple, list)):
                    ids = list(ids)
                if self.robot_id in ids:
                    theirs = float(share.neighbour_ranges[ids.index(self.robot_id)])
                    if math.isfinite(theirs) and theirs > 0.0:
                        rng = 0.5 * (rng + theirs)  # (17.2.1) pairwise mean range
        return bh.range_bearing_to_position(rng, m.bearing, m.elevation, self.dims)

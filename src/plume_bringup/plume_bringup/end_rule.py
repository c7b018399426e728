"""When a mission ends: the one end rule of the launcher's monitor and the headless runner.

ROS-free. :class:`EndRule` is fed the sim time, the robots' true positions and the tracers'
source declarations, and answers with the reason the mission ends, or None. The ``end:`` block
of a mission (:data:`END_DEFAULTS`, units m) selects the conditions::

    end: {source_declared: true, reach_source_x: true, stop_distance: 0.1,
          arrival_radius: null, success_radius: 0.25}

Members and centroid
    The members are the mission's tracers (roles ``tracer`` and ``marine_leader``, and a
    ``baseline`` single-robot tracer; :func:`member_names`); a mission without them (a follower
    behind lawnmower leaders) uses every robot it is given positions of. A silenced robot is
    dropped (:meth:`EndRule.drop`): it no longer counts in the centroid or the declarations.
    The centroid is the mean of the members' positions and exists only once every member's
    position is known.

Upwind axis
    Against the mean flow, horizontally: ``-v / |v|``. In still air (or water) there is no
    upwind, and +x stands in for it: every scenario has its inlet and source at the high-x end
    (``plume_sim.core.scenarios``), and the analysis tests arrival at ``x >= x_s -
    stop_distance``. The axis is fixed when the rule is made: a scripted flow change (a mission
    event) does not move the arrival line, which belongs to the arena.

The conditions, checked at every :meth:`EndRule.update`, in this order (the first that holds
is the reason):

1. ``source declared`` (``source_declared``, tracers only): any member declared the source
   (19.2). The declaration compares the formation means c_f and c_b, which every tracer
   computes from the same shared max-filtered odours, so the first declaration is the
   formation's; waiting for all would hang on a robot whose shares went stale (radio loss)
   and gain nothing. A tracer stopped by the operator or an event does not end the mission.
2. ``centroid left the arena upwind`` (tracers only, when the arena is given): the centroid's
   upwind coordinate is at or past the arena's upwind edge (the world has no walls, there is
   nothing left to trace). Always on.
3. ``centroid reached the source`` (``reach_source_x``, tracers only): the centroid's upwind
   coordinate relative to the source reaches ``-stop_distance`` -- along +x, ``x >= x_s -
   stop_distance`` (the "final coordinate" of 18.2.2). The first such update sets
   :attr:`EndRule.arrival_time`; the mission ends :data:`END_GRACE` s of sim time later (so a
   recorder holds the crossing), or at the timeout if that comes first, with this reason.
4. ``centroid within the arrival radius`` (``arrival_radius``, any mission, off by default):
   the centroid's horizontal distance to the source is below ``arrival_radius`` (Part V's
   leaders' midpoint within 5 m of the hose). Ends at once.
5. ``timeout`` : sim time ``>= duration``.

``success_radius`` is not an end condition: it is the analysis's tolerance on the final
crosswind error (|y_c - y_s| at the final coordinate, 18.2.2), kept in the same block.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Iterable, Mapping, Optional, Sequence, Tuple

import numpy as np

#: s (sim), recording continues this long after the centroid's arrival
END_GRACE = 1.0
#: s, tolerance on sim-time comparisons (world time is a multiple of the step, in floating point)
TIME_EPSILON = 1e-9
#: upwind axis when the mean flow is zero (scenarios put the inlet at high x)
STILL_AIR_UPWIND = np.array([1.0, 0.0])
#: every key of a mission's ``end:`` block and its default
END_DEFAULTS: Dict[str, Any] = {
    'source_declared': True,     # end when a tracer declares the source (19.2)
    'reach_source_x': True,      # end when the centroid reaches x_s - stop_distance upwind
    'stop_distance': 0.1,        # m, >= 0
    'arrival_radius': None,      # m, > 0: end when the centroid is this close to the source
    'success_radius': 0.25,      # m, > 0: analysis tolerance on the final crosswind error
}

#: roles whose robots are the end rule's members (the tracers and a single baseline tracer)
MEMBER_ROLES = ('tracer', 'marine_leader', 'baseline')

REASON_DECLARED = 'source declared'
REASON_LEFT_ARENA = 'centroid left the arena upwind'
REASON_REACHED = 'centroid reached the source'
REASON_ARRIVAL_RADIUS = 'centroid within the arrival radius of the source'


def member_names(robots: Iterable[Any]) -> list:
    """Return the names of the robots (objects with ``name`` and ``role``) the rule follows."""
    return [r.name for r in robots if r.role in MEMBER_ROLES]


def timeout_reason(duration: float) -> str:
    """Return the timeout reason text, e.g. ``timeout (300 s sim time)``."""
    return f'timeout ({duration:.0f} s sim time)'


def end_problem(end: Any) -> Optional[Tuple[str, str]]:
    """Return ``(field, problem)`` for a malformed ``end:`` block, None when it is valid.

    ``field`` is the key (``''`` for the block itself), for messages such as
    ``mission.end.stop_distance: must be >= 0``.
    """
    if not isinstance(end, Mapping):
        return '', f'expected a mapping, got {type(end).__name__}'
    for key, value in end.items():
        if key not in END_DEFAULTS:
            return str(key), f'unknown field; allowed: {", ".join(sorted(END_DEFAULTS))}'
        if key in ('source_declared', 'reach_source_x'):
            if not isinstance(value, bool):
                return key, f'expected true or false, got {value!r}'
            continue
        if value is None and key == 'arrival_radius':
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(float(value)):
            return key, f'expected a number of m, got {value!r}'
        if key == 'stop_distance' and value < 0:
            return key, f'must be >= 0 m, got {value}'
        if key in ('arrival_radius', 'success_radius') and not value > 0:
            return key, f'must be > 0 m, got {value}'
    return None


def end_config(end: Optional[Mapping]) -> Dict[str, Any]:
    """Return the ``end:`` block with defaults filled in; ValueError naming a bad field."""
    end = {} if end is None else end
    problem = end_problem(end)
    if problem:
        field, text = problem
        raise ValueError(f'mission.end{"." + field if field else ""}: {text}')
    return {**END_DEFAULTS, **dict(end)}


def upwind_axis(mean_flow: Sequence[float]) -> np.ndarray:
    """Return the horizontal unit upwind axis (2,): against ``mean_flow``; +x in still air."""
    flow = np.asarray(mean_flow, float).reshape(-1)[:2]
    norm = float(np.hypot(*flow))
    return -flow / norm if norm > 1e-9 else STILL_AIR_UPWIND.copy()


def centroid(positions: Mapping[str, Sequence[float]],
             members: Optional[Iterable[str]] = None) -> Optional[np.ndarray]:
    """Return the mean position (3,) m of ``members`` (default: all), None if one is unknown."""
    names = list(positions) if members is None else list(members)
    if not names or any(n not in positions for n in names):
        return None
    return np.mean([np.asarray(positions[n], float).reshape(-1)[:3] for n in names], axis=0)


def upwind_coordinate(point: Sequence[float], source: Sequence[float],
                      upwind: Sequence[float]) -> float:
    """Return the signed distance (m) of ``point`` past ``source`` along ``upwind``."""
    delta = np.asarray(point, float)[:2] - np.asarray(source, float)[:2]
    return float(delta @ np.asarray(upwind, float))


def crosswind_error(point: Sequence[float], source: Sequence[float],
                    upwind: Sequence[float] = STILL_AIR_UPWIND) -> float:
    """Return the crosswind distance (m, >= 0) of ``point`` from ``source``.

    The horizontal offset perpendicular to ``upwind`` (|y - y_s| with +x upwind, the epsilon of
    18.2.2 when taken at the final coordinate).
    """
    delta = np.asarray(point, float)[:2] - np.asarray(source, float)[:2]
    u = np.asarray(upwind, float)
    return float(abs(-delta[0] * u[1] + delta[1] * u[0]))


def distance_to_source(point: Sequence[float], source: Sequence[float]) -> float:
    """Return the horizontal distance (m) of ``point`` to ``source``."""
    delta = np.asarray(point, float)[:2] - np.asarray(source, float)[:2]
    return float(np.hypot(*delta))


class EndRule:
    """The mission end rule (see the module docstring for the conditions and their order).

    Parameters
    ----------
    end : mapping
        the mission's ``end:`` block (missing keys take :data:`END_DEFAULTS`).
    duration : float
        s, sim-time timeout (> 0).
    source : array (3,)
        m, source position.
    mean_flow : array (3,)
        m/s, mean flow velocity (direction it blows to) at the start.
    tracers : list of str
        the members (tracer and marine leader robots); empty for follower missions.
    arena : (array (3,), array (3,)), optional
        m, arena ``(min, max)`` corners; enables the "left the arena upwind" condition.

    Raises
    ------
    ValueError
        on a malformed ``end`` block (naming ``mission.end.<field>``) or duration.
    """

    def __init__(self, end: Optional[Mapping], duration: float, source: Sequence[float],
                 mean_flow: Sequence[float], tracers: Sequence[str],
                 arena: Optional[Tuple[Sequence[float], Sequence[float]]] = None) -> None:
        self.config = end_config(end)
        if isinstance(duration, bool) or not float(duration) > 0:
            raise ValueError(f'mission.duration: must be > 0 s, got {duration!r}')
        self.duration = float(duration)
        self.source = np.asarray(source, float).reshape(3)
        self.upwind = upwind_axis(mean_flow)
        self.tracers = list(tracers)
        self.dropped: set = set()
        self.arena_upwind_edge = math.inf
        if arena is not None:
            lo, hi = (np.asarray(c, float).reshape(-1)[:2] for c in arena)
            corners = np.array([[x, y] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
            self.arena_upwind_edge = float(np.max(corners @ self.upwind))
        self.arrival_time: Optional[float] = None
        self.reason: Optional[str] = None
        self.end_time: Optional[float] = None
        self.last_centroid: Optional[np.ndarray] = None

    # -- members -------------------------------------------------------------------------
    def drop(self, name: str) -> None:
        """Stop counting robot ``name`` (silenced) in the centroid and the declarations."""
        self.dropped.add(name)

    def members(self, positions: Mapping[str, Any]) -> list:
        """Return the robots the centroid is taken over (tracers, else all given)."""
        names = self.tracers if self.tracers else list(positions)
        return [n for n in names if n not in self.dropped]

    def centroid(self, positions: Mapping[str, Sequence[float]]) -> Optional[np.ndarray]:
        """Return the members' centroid (3,) m, None until every member's position is known."""
        members = self.members(positions)
        return centroid(positions, members) if members else None

    # -- the rule ------------------------------------------------------------------------
    def update(self, t: float, positions: Mapping[str, Sequence[float]],
               declared: Optional[Mapping[str, bool]] = None) -> Optional[str]:
        """Return why the mission ends at sim time ``t`` (s), or None while it goes on.

        Parameters
        ----------
        t : float
            s, sim time.
        positions : mapping
            robot name -> true position (3,) m (map frame).
        declared : mapping, optional
            tracer name -> has it declared the source (19.2).

        Returns
        -------
        str or None
            the reason (also kept in :attr:`reason`); once ended, the same reason again.
        """
        if self.reason is not None:
            return self.reason
        reason = self._reason(float(t), positions, declared or {})
        if reason is not None:
            self.reason, self.end_time = reason, float(t)
        return reason

    def _reason(self, t: float, positions: Mapping, declared: Mapping) -> Optional[str]:
        cfg = self.config
        tracing = bool(self.tracers)
        members = self.members(positions)
        if tracing and cfg['source_declared'] and any(declared.get(n) for n in members):
            return REASON_DECLARED
        point = self.centroid(positions)
        self.last_centroid = point
        if point is not None and tracing:
            if float(point[:2] @ self.upwind) >= self.arena_upwind_edge:
                return REASON_LEFT_ARENA
            if cfg['reach_source_x'] and self.arrival_time is None and \
                    upwind_coordinate(point, self.source, self.upwind) >= \
                    -float(cfg['stop_distance']):
                self.arrival_time = t
        # END_GRACE s of sim time after the arrival, so a recorder surely holds the crossing
        if self.arrival_time is not None and \
                t >= min(self.arrival_time + END_GRACE, self.duration) - TIME_EPSILON:
            return REASON_REACHED
        if point is not None and cfg['arrival_radius'] is not None and \
                distance_to_source(point, self.source) < float(cfg['arrival_radius']):
            return REASON_ARRIVAL_RADIUS
        if t >= self.duration - TIME_EPSILON:
            return timeout_reason(self.duration)
        return None

    def crosswind_error(self, positions: Mapping[str, Sequence[float]]) -> float:
        """Return the members' centroid crosswind distance (m) from the source, NaN if unknown."""
        point = self.centroid(positions)
        return math.nan if point is None else crosswind_error(point, self.source, self.upwind)

    def distance_to_source(self, positions: Mapping[str, Sequence[float]]) -> float:
        """Return the members' centroid horizontal distance (m) to the source, NaN if unknown."""
        point = self.centroid(positions)
        return math.nan if point is None else distance_to_source(point, self.source)

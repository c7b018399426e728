"""Mission supervisor of the formation tracer (beyond the thesis), ROS-free.

The thesis's modes (19.1-19.7) are entered by hand: a mission sets ``initial_mode`` and the
finding formation's direction, and nothing happens when the plume is lost. The supervisor
chains them on its own, from what every tracer knows of its team (the max-filtered odour of
every robot, 17.1.1, and, with a position fix, the robots' positions)::

    parked --(no contact for search_delay)--> finding --(contact, centred)--> tracing
    parked --(contact)--> finding, centring only --(centred)--> tracing --(19.2)--> declared
    tracing --(max odour < lost_threshold for lost_time)--> reacquire --(contact, centred)-->
    tracing

Contact is the formation's highest max-filtered odour above ``finding_threshold`` (the
threshold of 19.1). On contact the formation first centres: it moves crosswind towards the
stronger side (the sign of c_l - c_r) until the balance turns, then traces, so tracing starts
across the plume rather than at its edge (a parked formation that smells the plume at start
does the same). Finding and re-acquiring use an expanding zig-zag
(:class:`ZigZag`): crosswind legs of alternating direction, leg k lasting ``(k + 1)
sweep_leg_time``, so each pass reaches one leg further to either side and the side of the
plume need not be known. Re-acquiring starts towards the side the plume was last seen on
(the sign of c_l - c_r while in contact); ``reacquire: backtrack`` first backs downwind for
``backtrack_time`` s, then sweeps. When the tracer knows the robots' map positions and the
arena's bounds, a leg ends early when a robot comes within ``arena_margin`` of the wall it is
heading for (the search respects the arena), and a backtrack ends at the downwind wall.

Every robot runs its own supervisor on the same team data, so the team switches together
(to within the radio's one-cycle delay). :class:`Supervisor` holds the phase and returns, per
control cycle, a :class:`Directive`: the tracer mode to run and the search motion.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence, Tuple

import numpy as np

from formation_control.core.modes import (MODE_FINDING, MODE_PARKED, MODE_SOURCE_DECLARED,
                                          MODE_STOPPED, MODE_TRACING, MODE_WINDLESS)

PHASE_PARKED = 'parked'
PHASE_FINDING = 'finding'
PHASE_TRACING = 'tracing'
PHASE_REACQUIRE = 'reacquire'
PHASE_DECLARED = 'declared'
#: the operator switched to a mode the supervisor does not drive (stopped, windless)
PHASE_HELD = 'held'
PHASES = (PHASE_PARKED, PHASE_FINDING, PHASE_TRACING, PHASE_REACQUIRE, PHASE_DECLARED,
          PHASE_HELD)
#: tracer mode run in each phase (TracerStatus MODE_*): re-acquiring is a finding manoeuvre
PHASE_MODES = {PHASE_PARKED: MODE_PARKED, PHASE_FINDING: MODE_FINDING,
               PHASE_TRACING: MODE_TRACING, PHASE_REACQUIRE: MODE_FINDING,
               PHASE_DECLARED: MODE_SOURCE_DECLARED}
#: re-acquisition strategies
REACQUIRE_METHODS = ('sweep', 'backtrack')


@dataclasses.dataclass(frozen=True)
class SupervisorSettings:
    """The supervisor's parameters (TracerParams fields of the same names)."""

    finding_threshold: float = 50.0   #: sensor units, contact (19.1)
    search_delay: float = 5.0         #: s without contact, from start, before finding
    lost_threshold: float = 20.0      #: sensor units, formation max odour below = no plume
    lost_time: float = 5.0            #: s below ``lost_threshold`` in tracing = plume lost
    reacquire: str = 'sweep'          #: 'sweep' or 'backtrack'
    backtrack_time: float = 10.0      #: s downwind before sweeping (backtrack)
    sweep_leg_time: float = 5.0       #: s, first zig-zag leg; leg k lasts (k + 1) x this
    search_upwind: float = 0.0        #: upwind part of the search urge (crosswind part 1)
    first_direction: float = 1.0      #: +1: first finding leg to the left (+cw), -1 right
    #: m, map frame (min_x, min_y, max_x, max_y); all 0: unknown
    arena: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    arena_margin: float = 0.3         #: m, a leg ends this far from the wall ahead

    @property
    def has_arena(self) -> bool:
        """True when the arena's bounds are given (max > min on both axes)."""
        x0, y0, x1, y1 = self.arena
        return x1 > x0 and y1 > y0

    def validate(self) -> None:
        """Raise ValueError naming the first inconsistent field."""
        for name in ('search_delay', 'lost_time', 'backtrack_time', 'arena_margin',
                     'lost_threshold'):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f'{name}: must be >= 0, got {getattr(self, name)}')
        if not self.sweep_leg_time > 0.0:
            raise ValueError(f'sweep_leg_time: must be > 0, got {self.sweep_leg_time}')
        if self.reacquire not in REACQUIRE_METHODS:
            raise ValueError(f'reacquire: must be one of {REACQUIRE_METHODS}, '
                             f'got {self.reacquire!r}')
        if not math.isfinite(self.search_upwind):
            raise ValueError(f'search_upwind: must be finite, got {self.search_upwind}')
        if self.lost_threshold > self.finding_threshold:
            raise ValueError('lost_threshold: must be <= finding_threshold (hysteresis), got '
                             f'{self.lost_threshold} > {self.finding_threshold}')
        x0, y0, x1, y1 = self.arena
        if any(not math.isfinite(v) for v in self.arena) or (
                any(self.arena) and not (x1 > x0 and y1 > y0)):
            raise ValueError(f'arena_min/max: need min < max on x and y (or all 0), got '
                             f'{self.arena}')


@dataclasses.dataclass(frozen=True)
class Directive:
    """What the supervisor asks of the tracer for one control cycle."""

    phase: str            #: one of PHASES
    mode: int             #: tracer mode (TracerStatus MODE_*)
    #: search motion in the wind frame (upwind, crosswind) for the finding mode; (0, 0) else
    motion: Tuple[float, float] = (0.0, 0.0)
    #: True: search with the finding arrangement (finding); False: the tracing formation
    finding_arrangement: bool = False


class ZigZag:
    """Expanding crosswind zig-zag: leg k lasts ``(k + 1) leg_time`` s, alternating sides.

    From the start point the excursions are +1, -1, +2, -2, ... leg units: each pass widens
    by one leg to either side. :meth:`reverse` ends the current leg early (a wall ahead).
    """

    def __init__(self, t: float, direction: float, leg_time: float) -> None:
        self.leg_time = float(leg_time)
        self.direction = 1.0 if direction >= 0.0 else -1.0
        self.leg = 0
        self.leg_start = float(t)

    def update(self, t: float) -> float:
        """Return the crosswind direction (+1 left, -1 right) at ``t`` (s)."""
        while t - self.leg_start >= (self.leg + 1) * self.leg_time:
            self.leg_start += (self.leg + 1) * self.leg_time
            self._next()
        return self.direction

    def reverse(self, t: float) -> None:
        """End the current leg at ``t`` and start the next one, the other way."""
        self.leg_start = float(t)
        self._next()

    def _next(self) -> None:
        self.leg += 1
        self.direction = -self.direction


def wall_ahead(positions: Sequence[Sequence[float]], heading: float,
               arena: Tuple[float, float, float, float], margin: float) -> bool:
    """Return True when a robot is within ``margin`` of a wall it is moving towards.

    Parameters
    ----------
    positions : sequence of (x, y)
        Robots' map positions, m.
    heading : float
        Direction of the motion in the map frame, rad.
    arena : tuple of float
        (min_x, min_y, max_x, max_y), m.
    margin : float
        m.

    Returns
    -------
    bool
    """
    dx, dy = math.cos(heading), math.sin(heading)
    x0, y0, x1, y1 = arena
    for x, y in ((float(p[0]), float(p[1])) for p in positions):
        if (dx > 1e-6 and x >= x1 - margin) or (dx < -1e-6 and x <= x0 + margin):
            return True
        if (dy > 1e-6 and y >= y1 - margin) or (dy < -1e-6 and y <= y0 + margin):
            return True
    return False


class Supervisor:
    """Phase of one robot's mission and the rules that change it (module docstring).

    Parameters
    ----------
    settings : SupervisorSettings
        Thresholds, times and the arena (validated here).
    """

    def __init__(self, settings: SupervisorSettings) -> None:
        settings.validate()
        self.settings = settings
        self.phase = PHASE_PARKED
        #: (t, from phase, to phase) of every change, oldest first
        self.transitions: list = []
        self._t0: Optional[float] = None
        self._below_since: Optional[float] = None
        self._last_side = 1.0
        self._zigzag: Optional[ZigZag] = None
        self._backtrack_until: Optional[float] = None
        #: crosswind side (+1 left) the formation centres towards after contact, or None
        self._centring: Optional[float] = None

    # ---------------------------------------------------------------- transitions
    def _enter(self, t: float, phase: str, direction: float = 1.0) -> None:
        if phase == self.phase:
            return
        self.transitions.append((float(t), self.phase, phase))
        self.phase = phase
        self._below_since = None
        self._zigzag = None
        self._backtrack_until = None
        self._centring = None
        s = self.settings
        if phase == PHASE_FINDING:
            self._zigzag = ZigZag(t, direction, s.sweep_leg_time)
        elif phase == PHASE_REACQUIRE:
            if s.reacquire == 'backtrack':
                self._backtrack_until = t + s.backtrack_time
            self._zigzag = ZigZag(t, direction, s.sweep_leg_time)

    def declare(self, t: float) -> None:
        """The tracer's source declaration test (19.2) held: the mission is done."""
        self._enter(t, PHASE_DECLARED)

    def request(self, t: float, mode: int) -> None:
        """Follow an operator's mode switch (SetMode): parked, finding and tracing resume."""
        if mode == MODE_PARKED:
            self._enter(t, PHASE_PARKED)
            self._t0 = float(t)
        elif mode == MODE_FINDING:
            self._enter(t, PHASE_FINDING, self.settings.first_direction)
        elif mode == MODE_TRACING:
            self._enter(t, PHASE_TRACING)
        elif mode in (MODE_STOPPED, MODE_WINDLESS):
            self._enter(t, PHASE_HELD)

    # ---------------------------------------------------------------- control cycle
    def update(self, t: float, peak: float, balance: float = math.nan,
               positions: Sequence[Sequence[float]] = (),
               upwind_map: float = math.nan) -> Directive:
        """Apply the rules at ``t`` and return the :class:`Directive` of this cycle.

        Parameters
        ----------
        t : float
            s, control cycle time.
        peak : float
            Highest max-filtered odour of the team (sensor units; -inf or NaN: none yet).
        balance : float
            c_l - c_r of the tracing formation (sensor units), remembered while in contact
            as the side the plume was last seen on.
        positions : sequence of (x, y)
            Map positions of the robots known now (own and shared), m; empty if unknown.
        upwind_map : float
            Upwind direction in the map frame (rad); NaN if unknown (no wall checks).

        Returns
        -------
        Directive
        """
        s = self.settings
        if self._t0 is None:
            self._t0 = float(t)
        contact = math.isfinite(peak) and peak > s.finding_threshold
        below = not (math.isfinite(peak) and peak >= s.lost_threshold)
        if self.phase == PHASE_PARKED:
            if contact:     # centre on the plume first (below), then trace
                self._enter(t, PHASE_FINDING, s.first_direction)
            elif t - self._t0 >= s.search_delay:
                self._enter(t, PHASE_FINDING, s.first_direction)
        if self.phase in (PHASE_FINDING, PHASE_REACQUIRE):
            self._centre(t, contact, below, balance, positions, upwind_map)
        elif self.phase == PHASE_TRACING:
            if not below and math.isfinite(balance) and balance != 0.0:
                self._last_side = 1.0 if balance > 0.0 else -1.0
            if below:
                if self._below_since is None:
                    self._below_since = float(t)
                if t - self._below_since >= s.lost_time:
                    self._enter(t, PHASE_REACQUIRE, self._last_side)
            else:
                self._below_since = None
        if self.phase == PHASE_HELD:
            return Directive(PHASE_HELD, -1)
        motion = (0.0, 0.0)
        if self.phase in (PHASE_FINDING, PHASE_REACQUIRE):
            motion = self._search_motion(t, positions, upwind_map)
        return Directive(self.phase, PHASE_MODES[self.phase], motion,
                         self.phase == PHASE_FINDING)

    def _centre(self, t: float, contact: bool, below: bool, balance: float,
                positions: Sequence[Sequence[float]], upwind_map: float) -> None:
        """On contact, move crosswind towards the stronger side until the balance turns.

        The plume is then between the left and the right robots and tracing starts with the
        formation across it, not at its edge; with no side to tell (no left or right
        reading, or an even balance) tracing starts at once. Contact lost on the way (odour
        below ``lost_threshold``): back to the zig-zag. A wall ahead also ends the centring.
        """
        side = (0.0 if not math.isfinite(balance) or balance == 0.0 else
                1.0 if balance > 0.0 else -1.0)
        if self._centring is None:
            if not contact:
                return
            if side == 0.0:
                self._enter(t, PHASE_TRACING)
                return
            self._centring = side
            self._backtrack_until = None
        if side != self._centring:
            self._enter(t, PHASE_TRACING)
        elif below:
            self._centring = None
            self._zigzag = ZigZag(t, side, self.settings.sweep_leg_time)
        elif (self.settings.has_arena and positions and math.isfinite(upwind_map)
              and wall_ahead(positions, upwind_map + side * math.pi / 2,
                             self.settings.arena, self.settings.arena_margin)):
            self._enter(t, PHASE_TRACING)

    def _search_motion(self, t: float, positions: Sequence[Sequence[float]],
                       upwind_map: float) -> Tuple[float, float]:
        s = self.settings
        if self._centring is not None:
            return (0.0, self._centring)
        walls = s.has_arena and len(positions) > 0 and math.isfinite(upwind_map)
        if self._backtrack_until is not None:
            if t < self._backtrack_until and not (walls and wall_ahead(
                    positions, upwind_map + math.pi, s.arena, s.arena_margin)):
                return (-1.0, 0.0)                  # back downwind
            self._backtrack_until = None
            self._zigzag = ZigZag(t, self._zigzag.direction, s.sweep_leg_time)
        direction = self._zigzag.update(t)
        upwind = s.search_upwind
        if walls:
            if wall_ahead(positions, upwind_map + direction * math.pi / 2, s.arena,
                          s.arena_margin):
                if wall_ahead(positions, upwind_map - direction * math.pi / 2, s.arena,
                              s.arena_margin):
                    direction = 0.0       # walls both ways (a team across the arena): no
                else:                     # crosswind leg, and no reversal every cycle
                    self._zigzag.reverse(t)
                    direction = self._zigzag.direction
            if upwind and wall_ahead(positions, upwind_map + (0.0 if upwind > 0 else math.pi),
                                     s.arena, s.arena_margin):
                upwind = 0.0
        return (upwind, direction)


def team_positions(own: Optional[np.ndarray], shared: Sequence[Sequence[float]]
                   ) -> list:
    """Return the known map positions, own first (helper of the tracer), m."""
    out = [] if own is None else [(float(own[0]), float(own[1]))]
    out.extend((float(p[0]), float(p[1])) for p in shared)
    return out

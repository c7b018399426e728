"""The distributed formation plume tracer of one robot (thesis Part IV and 24.2), ROS-free.

:class:`TracerCore` composes the tracer of one robot from its parts: the wind Kalman filter
(17.1-17.2) and the odour max filter, the :class:`~formation_control.core.neighbours.
Neighbourhood` (ranges, shares and the hybrid graph of 17.2.3), the
:class:`~formation_control.core.modes.ModeMachine` (19.1-19.7), the scale factors (17.6, 17.14,
20.6) and the behaviours of :mod:`formation_control.core.behaviours`. Sensor events are fed as
they arrive (``add_*``); :meth:`TracerCore.step` runs one control cycle at time ``t`` and
returns the command, the :class:`~formation_control.core.records.Share` to broadcast and the
:class:`~formation_control.core.records.Status`. Time is always an argument.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from plume_common.filters import SlidingMaxFilter

from formation_control.core import behaviours as bh
from formation_control.core.checks import (heading_problem, odour_problem, position_problem,
                                           salinity_problem, wheels_problem, wind_problem)
from formation_control.core.filters import WindKalmanFilter
from formation_control.core.formation import Formation
from formation_control.core.modes import MODE_FINDING, MODE_TRACING, MODE_WINDLESS, ModeMachine
from formation_control.core.neighbours import NeighbourMeasurement, Neighbourhood
from formation_control.core.parameters import TracerParams
from formation_control.core.records import Share, Status
from formation_control.core.supervisor import Directive, PHASE_HELD, Supervisor, team_positions


@dataclasses.dataclass
class TracerOutput:
    """Result of one control cycle."""

    mode: int
    linear_velocity: float      #: m/s, v of (17.12) (0 when marine)
    angular_velocity: float     #: rad/s, omega of (17.13)
    vertical_velocity: float    #: m/s, flying robot only (20.3)
    speed: float                #: m/s, (24.12) marine reference (NaN otherwise)
    heading: float              #: rad, (24.13) marine heading reference (NaN otherwise)
    share: Share                #: to broadcast (plume_msgs/FormationShare)
    status: Status              #: to publish (plume_msgs/TracerStatus)


def _finite(value: Optional[float]) -> bool:
    return value is not None and math.isfinite(value)


class TracerCore:
    """Formation plume tracer of one robot.

    Parameters
    ----------
    params : TracerParams
        Gains and options (validated here).
    robot_id : str
        This robot's id; must be in ``formation``.
    formation : Formation
        Tracing formation (biases and static graph).
    finding_formation : Formation, optional
        Diagonal formation for plume finding (19.1); required for the finding mode.
    """

    def __init__(self, params: TracerParams, robot_id: str, formation: Formation,
                 finding_formation: Optional[Formation] = None) -> None:
        params.validate()
        formation.index(robot_id)
        if finding_formation is not None:
            finding_formation.index(robot_id)
        self.robot_id = robot_id
        self.formation = formation
        self.finding_formation = finding_formation
        self.dims = 3 if formation.is_3d else 2
        members = finding_formation.robot_ids if finding_formation is not None else ()
        self.neighbours = Neighbourhood(params, robot_id, formation, self.dims, members)
        self.params = params
        # beyond the thesis: the mission supervisor (core.supervisor) and robot-loss re-forming
        self.supervisor: Optional[Supervisor] = None
        self._search_formation: Optional[Formation] = None
        if params.supervisor == 'on':
            self.supervisor = Supervisor(params.supervisor_settings())
            # the finding file's diagonal, or (None) one derived from the formation
            self._search_formation = finding_formation
        self.modes = ModeMachine(params.initial_mode, params.park_until_odour,
                                 finding_formation is not None or self.supervisor is not None)
        #: team mates heard at least once: control cycles since last heard (loss_cycles)
        self._missed: Dict[str, int] = {}
        self._heard: set = set()
        #: robots dropped as lost (not heard for loss_cycles cycles); re-formed around
        self.lost: frozenset = frozenset()
        #: (t s, robot id) each time a team mate is dropped as lost (the loss sweep's delay)
        self.loss_log: List[Tuple[float, str]] = []
        self._reformed_cache: Dict[Tuple[str, int, frozenset], Formation] = {}
        self._bias_differences: Tuple[Optional[Formation], Dict[str, np.ndarray]] = (None, {})
        self.wind_filter = WindKalmanFilter(params.axle_length, params.wind_process_variance,
                                            params.wind_measurement_variance)
        self.max_filter = SlidingMaxFilter(params.max_filter_samples, params.max_filter_window)
        self.wind_speed = math.nan
        self._wind_speed_t: Optional[float] = None
        self._odometry_t: Optional[float] = None
        self.position: Optional[np.ndarray] = None
        self.heading: Optional[float] = None
        self.altitude: Optional[float] = None
        # taken from the parameters once, here: a later ``params`` assignment does not
        # change them (nor the filters above or the s_cw bound below)
        self.current_direction = params.current_direction
        self.current_speed = params.current_speed
        self.upwind_scale = params.upwind_scale
        self.windless_heading = params.windless_heading
        self.crosswind_scale = params.crosswind_scale_initial
        self.vertical_scale = params.vertical_scale_initial
        #: u_z of the last vertical centring urge (beyond the thesis; 0 while off)
        self.vertical_urge = 0.0
        self.last_t: Optional[float] = None
        self._pid_integral = 0.0
        self._pid_previous: Optional[float] = None
        self._psi_f = math.nan
        if params.marine_leader:
            bound = bh.marine_scale_bound(params.follower_depth, params.base_distance)
            # (24.16) strict bound: keep a 0.1 % margin below it
            self._crosswind_upper = min(params.crosswind_scale_max, bound * 0.999)
        else:
            self._crosswind_upper = params.crosswind_scale_max
        self.crosswind_scale = min(self.crosswind_scale, self._crosswind_upper)

    @property
    def params(self) -> TracerParams:
        """The gains and options; assigning new ones (validated) takes effect next cycle."""
        return self._params

    @params.setter
    def params(self, params: TracerParams) -> None:
        self._params = params
        self.neighbours.params = params
        if getattr(self, 'supervisor', None) is not None:
            settings = params.supervisor_settings()
            settings.validate()
            self.supervisor.settings = settings

    @property
    def mode(self) -> int:
        """The current mode (TracerStatus MODE_*)."""
        return self.modes.mode

    @property
    def source_declared(self) -> bool:
        """True once the source is declared (19.2), until tracing is requested again."""
        return self.modes.source_declared

    # ---------------------------------------------------------------- sensor events
    # Every ``add_*`` returns the reason (snake_case) why the input was not used -- not
    # finite, outside the bounds of :mod:`formation_control.core.checks`, refused by a filter
    # -- or None; the owner counts it (plume_common.guards.RejectCounter). Nothing that is
    # not finite reaches a filter or the state.
    def add_wind(self, direction: float, speed: float = math.nan, t: float = 0.0,
                 variance: float = 0.0) -> Optional[str]:
        """Feed one anemometer reading (direction the wind comes from, robot frame, rad)."""
        problem = wind_problem(direction, speed, variance)
        if problem:
            return problem
        failed = self.wind_filter.rejected
        self.wind_filter.update(direction, variance if variance > 0.0 else None)  # (17.2)
        if self.wind_filter.rejected > failed:
            return 'filter_not_finite'
        if _finite(speed):
            if not _finite(self.wind_speed) or self._wind_speed_t is None:
                self.wind_speed = float(speed)
            else:
                alpha = 1.0 - math.exp(-max(t - self._wind_speed_t, 0.0)
                                       / self.params.wind_speed_time_constant)
                self.wind_speed += alpha * (float(speed) - self.wind_speed)
            self._wind_speed_t = t
        return None

    def add_odour(self, value: float, t: float) -> Optional[str]:
        """Feed one baseline-subtracted odour sample (sensor units) taken at ``t`` (s)."""
        problem = odour_problem(value)
        if problem is None:
            self.max_filter.update(value, t)
        return problem

    def add_salinity(self, salinity: float, t: float) -> Optional[str]:
        """Feed one salinity sample (ppt); converted to freshness (24.1) and max-filtered."""
        problem = salinity_problem(salinity)
        if problem is None:
            self.max_filter.update(bh.freshness(salinity, self.params.salinity_bound), t)
        return problem

    def add_follower_odour(self, value: float, t: float) -> Optional[str]:
        """Feed the follower's max-filtered odour relayed in its ranging request (24.1)."""
        return self.neighbours.add_follower_odour(value, t)

    def add_odometry(self, left_increment: float, right_increment: float,
                     t: float) -> Optional[str]:
        """Feed wheel travel since the previous call (m); predicts the wind filter (17.1)."""
        problem = wheels_problem(left_increment, right_increment)
        if problem:
            return problem
        dt = 0.0 if self._odometry_t is None else max(t - self._odometry_t, 0.0)
        if not self.wind_filter.predict(right_increment, left_increment, dt):
            return 'filter_not_finite'
        self._odometry_t = t
        return None

    def add_range(self, measurement: NeighbourMeasurement) -> Optional[str]:
        """Feed one range/bearing/elevation observation of a team mate."""
        problem = self.neighbours.add_range(measurement)
        if problem is None:
            self._heard.add(measurement.neighbour_id)
        return problem

    def add_share(self, share: Union[Share, Mapping[str, Any]], t: float) -> Optional[str]:
        """Store a team mate's :class:`Share` (or a mapping of its fields) received at t (s).

        Only the robots of the formations are team mates: any other sender is rejected
        (``share_foreign_id``), so it can neither wake a parked tracer nor bias a class mean.
        """
        problem = self.neighbours.add_share(share, t)
        if problem is None:
            self._heard.add(share.robot_id if isinstance(share, Share)
                            else str(share.get('robot_id', '')))
        return problem

    def add_pose(self, position: Optional[Sequence[float]] = None,
                 heading: Optional[float] = None,
                 altitude: Optional[float] = None) -> Optional[str]:
        """Feed the own GPS position (m, map), compass heading (rad, map) or altitude (m)."""
        problem = None
        if position is not None:
            xy = tuple(position)[:2]
            problem = position_problem(*xy) if len(xy) == 2 else 'position_not_finite'
            if problem is None:
                self.position = np.asarray(xy, dtype=float).copy()
        if heading is not None:
            heading_issue = heading_problem(heading)
            if heading_issue is None:
                self.heading = float(heading)
            problem = problem or heading_issue
        if altitude is not None:
            altitude_issue = position_problem(altitude)
            if altitude_issue is None:
                self.altitude = float(altitude)
            problem = problem or altitude_issue
        return problem

    # ---------------------------------------------------------------- mode switching
    def set_mode(self, mode: int) -> Tuple[bool, str]:
        """Switch the behaviour online (SetMode service); return (accepted, message)."""
        previous = self.mode
        accepted, message = self.modes.request(mode, not self.params.marine_leader)
        if accepted and mode == MODE_WINDLESS and previous != MODE_WINDLESS:
            self._pid_integral, self._pid_previous = 0.0, None
        if accepted and self.supervisor is not None:
            self.supervisor.request(self.last_t or 0.0, mode)
        return accepted, message

    # ---------------------------------------------------------------- team data
    def odour_values(self, t: float) -> Dict[str, float]:
        """Latest non-expired max-filtered odour per robot (own, shared, relayed; 17.1.1)."""
        return self.neighbours.odour_values(t, self.max_filter.value(t))

    def class_means(self, t: float, formation: Optional[Formation] = None,
                    values: Optional[Mapping[str, float]] = None) -> Dict[str, float]:
        """c_l, c_c, c_r, c_f, c_b, c_t, c_b(ottom) of 17.1.1, 19.2, 20.6 (NaN when empty).

        ``values``: :meth:`odour_values` at ``t`` when the caller has them already.
        """
        formation = formation or self.formation
        if values is None:
            values = self.odour_values(t)
        means = {}
        for key, members in formation.classes().items():
            vals = [values[r] for r in members if r in values]
            means[key] = sum(vals) / len(vals) if vals else math.nan
        classes = formation.classes()
        if self.params.scale_centre_includes_flyer and classes['top_centre']:
            vals = [values[r] for r in classes['centre'] + classes['top_centre'] if r in values]
            means['centre_with_flyer'] = sum(vals) / len(vals) if vals else math.nan
        if self.params.vertical_centring_gain > 0.0 and formation.is_3d:
            # beyond the thesis (full-3D centring): c_l, c_c, c_r over every layer, and the
            # c_t, c_b about the vertical centre of the vertical centring urge
            for key, members in formation.full_3d_classes().items():
                vals = [values[r] for r in members if r in values]
                means[key] = sum(vals) / len(vals) if vals else math.nan
        return means

    def active_neighbours(self, t: float, formation: Optional[Formation] = None) -> List[str]:
        """Neighbours currently in the hybrid graph (17.2.3); see Neighbourhood.active."""
        return self.neighbours.active(t, formation or self.formation)

    def relative_position(self, neighbour_id: str, t: float) -> np.ndarray:
        """Position of a neighbour relative to this robot, robot frame (map frame if marine).

        Uses the pairwise mean of the own and the neighbour's broadcast range (17.2.1).
        """
        return self.neighbours.relative_position(neighbour_id, t, self.position)

    # ---------------------------------------------------------------- robot loss
    def _update_lost(self, t: float) -> None:
        """Count the cycles each team mate went unheard; drop those at ``loss_cycles``.

        Beyond the thesis (whose stale-edge rule of 17.2.3 drops an edge after
        ``stale_cycles`` IR board cycles, but keeps the robot in the formation): a team mate
        heard before (a share or a range) and then not heard for ``loss_cycles`` control
        cycles is lost; the tracer re-forms without it (:meth:`Formation.without`) until it is
        heard again.
        """
        cycles = self.params.loss_cycles
        if cycles <= 0:
            return
        for rid in self._heard:
            if rid != self.robot_id:
                self._missed[rid] = 0
        for rid in self._missed:
            if rid not in self._heard:
                self._missed[rid] += 1
        self._heard = set()
        lost = frozenset(r for r, n in self._missed.items() if n >= cycles)
        self.loss_log.extend((t, r) for r in sorted(lost - self.lost))
        self.lost = lost

    def reformed(self, formation: Formation, kind: str = 'file') -> Formation:
        """Return ``formation`` re-formed without the lost robots (cached per lost set).

        ``kind`` 'diagonal' derives the finding diagonal of the re-formed formation.
        """
        key = (kind, id(formation), self.lost)
        cached = self._reformed_cache.get(key)
        if cached is None:
            full_3d = self.params.vertical_centring_gain > 0.0 and formation.is_3d
            cached = formation.without(self.lost, all_layers=full_3d) if self.lost \
                else formation
            if kind == 'diagonal':
                cached = cached.diagonal()
            self._reformed_cache = {k: v for k, v in self._reformed_cache.items()
                                    if k[2] == self.lost}
            self._reformed_cache[key] = cached
        return cached

    # ---------------------------------------------------------------- supervisor
    def _supervise(self, t: float, peak: float, tracing: Formation) -> Optional[Directive]:
        """Run the supervisor (beyond the thesis) and set the mode it directs; None if held."""
        means = self.class_means(t, tracing)
        c_l, c_r = means['left'], means['right']
        balance = ((c_l if _finite(c_l) else 0.0) - (c_r if _finite(c_r) else 0.0)
                   if _finite(c_l) or _finite(c_r) else math.nan)
        shared = [share.position for rid, share in self.neighbours.fresh_shares(t).items()
                  if share.has_position and rid not in self.lost and rid in tracing.robot_ids]
        positions = team_positions(self.position, shared)
        theta = self._theta()
        if theta is None:
            upwind_map = math.nan
        elif self.params.marine_leader:              # _theta is already in the map frame
            upwind_map = theta
        else:
            upwind_map = (bh.wrap_angle(theta + self.heading) if self.heading is not None
                          else math.nan)
        directive = self.supervisor.update(t, peak, balance, positions, upwind_map)
        if directive.phase == PHASE_HELD:
            return None
        if directive.mode != MODE_TRACING:
            self.modes.declaration.clear()      # a new tracing phase starts a new window
        self.modes.mode = directive.mode
        if self.params.finding_arrangement == 'formation' and directive.finding_arrangement:
            directive = dataclasses.replace(directive, finding_arrangement=False)
        return directive

    # ---------------------------------------------------------------- control cycle
    def _theta(self) -> Optional[float]:
        """Upwind direction in the control frame (robot frame; map frame if marine)."""
        if self.params.marine_leader:
            return self.current_direction
        return self.wind_filter.estimate

    def _formation_urge(self, t: float, theta: float, formation: Formation,
                        scales: Tuple[float, float, float], active: List[str],
                        rotation: Optional[np.ndarray] = None) -> np.ndarray:
        # p_j - p_i of (17.6)/(20.4) per neighbour: fixed for a (frozen) formation, so kept
        # for the last formation used
        if self._bias_differences[0] is not formation:
            self._bias_differences = (formation, {})
        differences = self._bias_differences[1]
        positions, biases = [], []
        if rotation is None and active:
            rotation = bh.rotation(theta, self.dims)    # R(theta), once for every neighbour
        for rid in active:
            diff = differences.get(rid)
            if diff is None:
                diff = differences[rid] = (formation.bias(rid)[:self.dims]
                                           - formation.bias(self.robot_id)[:self.dims])
            positions.append(self.relative_position(rid, t))
            biases.append(bh.dynamic_bias(theta, diff, *scales[:self.dims],  # (17.6)/(20.4)
                                          rotation_matrix=rotation))
        return bh.laplacian_feedback(positions, biases, self.dims)  # (17.5)/(20.3)/(24.6)

    def _update_scales(self, means: Dict[str, float], dt: float,
                       has_centre: bool = True) -> None:
        p = self.params
        c_l = means['left'] if _finite(means['left']) else 0.0
        c_c = means['centre'] if _finite(means['centre']) else 0.0
        c_r = means['right'] if _finite(means['right']) else 0.0
        if p.scale_centre_includes_flyer and _finite(means.get('centre_with_flyer', math.nan)):
            # Deviation (option, default off): the thesis's text under (20.6) takes c_c of
            # (20.5) as the bottom centre robot; this counts the centred flyer in c_c too (a
            # literal "same form as 2D" reading), so a raised plume, which the flyer reads more
            # strongly than the ground robots, narrows the formation. Measured on Table 20.1:
            # formation_control README, results/tracer_table20_1_flyer_centre*.csv.
            c_c = means['centre_with_flyer']
        if not has_centre:
            # beyond the thesis: a formation re-formed without its centre robots (robot
            # loss) has no c_c to balance c_l + c_r against in (17.7)/(17.14), which would
            # read c_c = 0 and widen s_cw to its bound until the sides leave the plume; s_cw
            # is held instead (every formation file has a centre robot, so the thesis's
            # runs are unchanged)
            pass
        elif p.crosswind_scaling == 'integral':
            self.crosswind_scale = bh.integral_crosswind_scale(  # (17.14)/(20.5)/(24.8)
                self.crosswind_scale, c_l, c_c, c_r, p.crosswind_gain, dt,
                p.crosswind_scale_min, self._crosswind_upper)
        elif p.crosswind_scaling == 'proportional':
            raw = bh.proportional_crosswind_scale(c_l, c_c, c_r, p.crosswind_gain)  # (17.7)
            self.crosswind_scale = min(max(raw, p.crosswind_scale_min), self._crosswind_upper)
        if self.dims == 3 and _finite(means['top']) and _finite(means['bottom']):
            self.vertical_scale = bh.integral_vertical_scale(  # (20.6)
                self.vertical_scale, means['top'], means['bottom'], p.vertical_gain, dt,
                p.vertical_scale_min, p.vertical_scale_max)
        if p.marine_leader and p.vertical_gain > 0.0 and _finite(means['centre']):
            # 26.2 outlines variable depth without a law (beyond the thesis): (20.6) with the
            # follower, the one vehicle off the surface (c_c here), as the displaced robot and
            # the leaders' mean as the base layer; the AUV's depth is s_v D (its replies)
            surface = [means[k] for k in ('left', 'right') if _finite(means[k])]
            if surface:
                self.vertical_scale = bh.integral_vertical_scale(
                    self.vertical_scale, means['centre'], sum(surface) / len(surface),
                    p.vertical_gain, dt, p.vertical_scale_min, p.vertical_scale_max)

    def step(self, t: float) -> TracerOutput:
        """Run one control cycle at time ``t`` (s) and return command, share and status."""
        p = self.params
        dt = 0.0 if self.last_t is None else max(t - self.last_t, 0.0)
        self.last_t = t
        self.vertical_urge = 0.0
        self._update_lost(t)
        values = self.odour_values(t)
        peak = max((v for r, v in values.items() if r not in self.lost),
                   default=-math.inf)   # -inf: no value yet
        tracing = self.reformed(self.formation)
        directive = None
        if self.supervisor is not None:
            directive = self._supervise(t, peak, tracing)
        if directive is None:
            self.modes.update(peak, p.parked_threshold, p.finding_threshold)  # 19.1
        formation = tracing
        if self.mode == MODE_FINDING and directive is not None:
            if not directive.finding_arrangement:
                formation = tracing
            elif self._search_formation is not None:
                formation = self.reformed(self._search_formation)
            else:
                formation = self.reformed(self.formation, 'diagonal')
        elif self.mode == MODE_FINDING and self.finding_formation is not None:
            formation = self.reformed(self.finding_formation)
        means = self.class_means(t, formation, values)
        active = self.active_neighbours(t, formation)
        theta = self._theta()
        u = np.zeros(self.dims)
        moving = self.modes.moving
        if self.mode == MODE_TRACING:
            centre = (formation.full_3d_classes() if p.vertical_centring_gain > 0.0  # full 3D
                      and formation.is_3d else formation.classes())['centre']
            self._update_scales(means, dt, has_centre=bool(centre))
            if p.source_declaration:  # 19.2
                if self.modes.check_declaration(t, means['front'], means['back'],
                                                p.declaration_window, p.declaration_ratio,
                                                p.declaration_min_back) and \
                        self.supervisor is not None:
                    self.supervisor.declare(t)
                moving = self.modes.moving
        if moving and self.mode == MODE_WINDLESS and self.heading is not None:
            u = self._windless_urge(t, dt, means, active, formation)
        elif moving and self.mode != MODE_WINDLESS and theta is not None:
            rotation = bh.rotation(theta, self.dims)      # R(theta) of (17.6)-(17.9), (19.1)
            if self.mode == MODE_FINDING and directive is not None:
                # beyond the thesis: the supervisor's search (zig-zag, backtrack), no centring
                if directive.finding_arrangement:
                    scales = (*bh.finding_scales(self.wind_speed if _finite(self.wind_speed)
                                                 else 1.0), self.vertical_scale)
                else:
                    scales = (self.upwind_scale, self.crosswind_scale, self.vertical_scale)
                u_w = rotation @ np.r_[directive.motion, [0.0] * (self.dims - 2)]
                u_c = np.zeros(self.dims)
            elif self.mode == MODE_FINDING:
                upwind_scale, crosswind_scale = bh.finding_scales(
                    self.wind_speed if _finite(self.wind_speed) else 1.0)  # (19.2)-(19.3)
                scales = (upwind_scale, crosswind_scale, self.vertical_scale)
                # 19.1: crosswind motion u_w = R(theta) [0, 1], no centring
                u_w = rotation @ np.r_[0.0, p.finding_direction, [0.0] * (self.dims - 2)]
                u_c = np.zeros(self.dims)
            else:
                scales = (self.upwind_scale, self.crosswind_scale, self.vertical_scale)
                u_w = bh.upwind_urge(theta, self.dims, self.current_speed if p.marine_leader
                                     else 0.0, max(p.upwind_weight, 1e-12),
                                     rotation_matrix=rotation)  # (17.8)/(24.9)
                c_l = means['left'] if _finite(means['left']) else 0.0
                c_r = means['right'] if _finite(means['right']) else 0.0
                u_c = bh.centring_urge(theta, c_l, c_r, p.centring_gain, p.centring_max,
                                       self.dims, rotation_matrix=rotation)  # (17.9)
                if p.vertical_centring_gain > 0.0 and self.dims == 3:
                    # beyond the thesis: (17.9) on the vertical axis from c_t - c_b
                    c_t, c_b = means.get('upper', math.nan), means.get('lower', math.nan)
                    u_v = bh.vertical_centring_urge(
                        c_t if _finite(c_t) else 0.0, c_b if _finite(c_b) else 0.0,
                        p.centring_gain, p.centring_max, p.vertical_centring_gain)
                    self.vertical_urge = float(u_v[2])
                    u_c = u_c + u_v
            if p.marine_leader:
                scales = (1.0, scales[1], 1.0)  # (24.7): no up-flow scaling
            u_f = self._formation_urge(t, theta, formation, scales, active, rotation)
            u = bh.aggregate(u_w, u_c, u_f, p.upwind_weight, p.centring_weight,
                             p.formation_weight)  # (17.10)/(24.11)
        return self._output(t, u, moving, means, active)

    def _windless_urge(self, t: float, dt: float, means: Dict[str, float],
                       active: List[str], formation: Formation) -> np.ndarray:
        """Windless tracing (19.4)-(19.7) with the compass heading psi."""
        p = self.params
        c_l = means['left'] if _finite(means['left']) else 0.0
        c_r = means['right'] if _finite(means['right']) else 0.0
        delta_c = bh.centring_error(c_l, c_r, p.centring_gain, p.centring_max)  # (19.4)
        self._pid_integral += delta_c * dt
        derivative = 0.0
        if self._pid_previous is not None and dt > 0.0:
            derivative = (delta_c - self._pid_previous) / dt
        self._pid_previous = delta_c
        # PID on delta_c -> desired formation heading psi_f (map frame)
        psi_f = bh.wrap_angle(self.windless_heading + p.windless_kp * delta_c
                              + p.windless_ki * self._pid_integral
                              + p.windless_kd * derivative)
        self._psi_f = psi_f
        relative = bh.wrap_angle(psi_f - self.heading)
        u_w = bh.rotation(relative, self.dims) @ np.r_[1.0, [0.0] * (self.dims - 1)]  # (19.5)
        # (19.6) beta_j = R(psi_f - psi) (p_j - p_i), no scaling factors
        u_f = self._formation_urge(t, relative, formation, (1.0, 1.0, 1.0), active)
        return p.upwind_weight * u_w + p.formation_weight * u_f  # (19.7)

    def _output(self, t: float, u: np.ndarray, moving: bool, means: Dict[str, float],
                active: List[str]) -> TracerOutput:
        p = self.params
        v = omega = vz = 0.0
        speed = heading = math.nan
        if p.marine_leader:
            speed, heading = 0.0, (self.heading if self.heading is not None else math.nan)
            if moving and np.any(u):
                speed, heading = bh.speed_heading_command(  # (24.12)-(24.13)
                    u, p.speed_gain, p.max_speed)
        elif moving:
            v, omega = bh.unicycle_command(u, p.linear_gain, p.angular_gain,  # (17.12)-(17.13)
                                           p.max_linear_speed, p.max_angular_speed)
            if self.dims == 3:
                vz = min(max(p.vertical_speed_gain * float(u[2]), -p.max_vertical_speed),
                         p.max_vertical_speed)
                if self.altitude is not None:  # vertical limits of the flying robot
                    if self.altitude >= p.altitude_max and vz > 0.0:
                        vz = 0.0
                    if self.altitude <= p.altitude_min and vz < 0.0:
                        vz = 0.0
        measured = self.neighbours.measured(t)
        own_odour = self.max_filter.value(t)
        share = Share(
            robot_id=self.robot_id,
            max_filtered_odour=own_odour,
            neighbour_ids=tuple(rid for rid, _ in measured),
            neighbour_ranges=tuple(r for _, r in measured),
            has_position=self.position is not None,
            position=((float(self.position[0]), float(self.position[1]), 0.0)
                      if self.position is not None else (0.0, 0.0, 0.0)),
            heading=self.heading if self.heading is not None else 0.0,
            crosswind_scale=self.crosswind_scale,
            relayed_odour=(self.neighbours.follower_odour[1]
                           if self.neighbours.follower_odour is not None else math.nan),
        )
        theta = self._theta()
        wind_map = math.nan
        if not p.marine_leader and theta is not None and self.heading is not None:
            wind_map = bh.wrap_angle(theta + self.heading)
        elif p.marine_leader:
            wind_map = self.current_direction
        status = Status(
            robot_id=self.robot_id,
            mode=self.mode,
            upwind_scale=self.upwind_scale,
            crosswind_scale=self.crosswind_scale,
            vertical_scale=(self.vertical_scale if self.dims == 3 or
                            (p.marine_leader and p.vertical_gain > 0.0) else 1.0),
            mean_left=means['left'], mean_centre=means['centre'],
            mean_right=means['right'], mean_front=means['front'],
            mean_back=means['back'], mean_top=means['top'],
            mean_bottom=means['bottom'],
            wind_direction=(theta if (theta is not None and not p.marine_leader)
                            else math.nan),
            wind_direction_map=wind_map,
            wind_speed=self.wind_speed if not p.marine_leader else self.current_speed,
            max_filtered_odour=own_odour,
            linear_velocity=v if not p.marine_leader else speed,
            angular_velocity=omega,
            # marine: (24.13) heading; windless Kheperas: the formation heading psi_f (19.5)
            heading_reference=(heading if p.marine_leader else
                               self._psi_f if self.mode == MODE_WINDLESS else math.nan),
            active_neighbours=tuple(active),
            source_declared=self.source_declared,
        )
        return TracerOutput(mode=self.mode, linear_velocity=v, angular_velocity=omega,
                            vertical_velocity=vz, speed=speed, heading=heading, share=share,
                            status=status)

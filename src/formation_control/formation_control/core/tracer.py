"""The distributed formation plume tracer of one robot (thesis Part IV and 24.2), ROS-free.

:class:`TracerCore` holds the state of one robot's tracer: the wind Kalman filter (17.1-17.2),
the odour max filter, the latest shares of its team mates, its neighbour measurements (the
hybrid graph of 17.2.3) and the scale factors (17.6, 17.14, 20.6). Sensor events are fed as
they arrive (``add_*``); :meth:`TracerCore.step` runs one control cycle at time ``t`` and
returns the command, the share to broadcast and the status. Time is always an argument.
"""

from __future__ import annotations

import collections
import dataclasses
import math
from typing import Deque, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from plume_common.filters import SlidingMaxFilter

from formation_control.core import behaviours as bh
from formation_control.core.filters import WindKalmanFilter
from formation_control.core.formation import Formation

# Modes, identical to plume_msgs/TracerStatus MODE_* (kept numeric so the core stays ROS-free).
MODE_PARKED = 0
MODE_FINDING = 1
MODE_TRACING = 2
MODE_WINDLESS = 3
MODE_SOURCE_DECLARED = 4
MODE_STOPPED = 5
MODE_NAMES = {MODE_PARKED: 'parked', MODE_FINDING: 'finding', MODE_TRACING: 'tracing',
              MODE_WINDLESS: 'windless', MODE_SOURCE_DECLARED: 'source_declared',
              MODE_STOPPED: 'stopped'}
MODE_BY_NAME = {name: mode for mode, name in MODE_NAMES.items()}

SCALING_LAWS = ('integral', 'proportional', 'fixed')


@dataclasses.dataclass
class TracerParams:
    """Parameters of the tracer; every field is a declared node parameter of the same name.

    Defaults are the wind-tunnel values of 18.2 where the thesis gives them; the per-scenario
    values live in ``config/params/tracer_*.yaml``. Units are SI; odour in sensor units.
    """

    # --- sensing (17.1.1)
    axle_length: float = 0.0841                 #: m, l of (17.1) (Khepera III wheel base)
    wind_process_variance: float = 0.02         #: rad^2/s, w_k of (17.1)
    wind_measurement_variance: float = 0.1      #: rad^2, n_k of (17.2) if a reading has none
    wind_speed_time_constant: float = 2.0       #: s, smoothing of the wind speed estimate
    max_filter_samples: int = 5                 #: N, odour max filter length (tunnel 5)
    max_filter_window: float = 0.0              #: s, time window instead of N (marine 4 s)
    share_expiry: float = 1.0                   #: s, shares older than this are ignored
    # --- graph (17.2.1, 17.2.3)
    range_period: float = 0.2                   #: s, IR board cycle (5 Hz in the tunnel)
    stale_cycles: int = 3                       #: edges without a range in this many cycles drop
    transient_edge_range: float = 0.25          #: m, non-graph robots closer than this link
    pairwise_mean_ranges: bool = True           #: average own and broadcast ranges (17.2.1)
    # --- behaviour weights and gains (17.8-17.13)
    upwind_weight: float = 1.0                  #: k_w
    centring_weight: float = 1.0                #: k_c
    formation_weight: float = 1.0               #: k_f
    centring_gain: float = 4000.0               #: k_l, sensor units
    centring_max: float = 0.5                   #: u_c^max
    linear_gain: float = 0.07                   #: k_v, m/s per unit urge (|u_w|=1 -> 0.07 m/s)
    angular_gain: float = 0.5                   #: k_omega, rad/s per unit urge
    max_linear_speed: float = 0.1               #: v_max, m/s
    max_angular_speed: float = 1.0              #: omega_max, rad/s
    # --- scaling (17.6, 17.7, 17.14)
    crosswind_scaling: str = 'integral'         #: 'integral' (17.14), 'proportional' (17.7)
    #: or 'fixed'
    crosswind_gain: float = 1.5e-6              #: k_cw (per s for the integral law)
    crosswind_scale_initial: float = 1.0        #: s_cw at start
    crosswind_scale_min: float = 0.3            #: lower bound (minimum safe distance)
    crosswind_scale_max: float = 3.0            #: upper bound (arena width)
    upwind_scale: float = 1.0                   #: s_uw, constant (17.6)
    # --- 3D (20.1-20.6)
    vertical_gain: float = 0.0                  #: k_v of (20.6), per sensor unit per s
    #: c_c of (20.5) also averages the flying robot(s) centred crosswind (deviation, see
    #: _update_scales); false is the thesis's bottom-centre c_c
    scale_centre_includes_flyer: bool = False
    vertical_scale_initial: float = 0.15        #: s_v at start
    vertical_scale_min: float = 0.15            #: lower bound of s_v
    vertical_scale_max: float = 0.6             #: upper bound of s_v
    vertical_speed_gain: float = 0.07           #: m/s per unit of u_z (flying robot)
    max_vertical_speed: float = 0.1             #: m/s
    altitude_min: float = 0.0                   #: m, lowest altitude of the flying robot
    altitude_max: float = 1.0                   #: m, highest altitude (traversing system)
    # --- modes (19.1-19.7)
    initial_mode: str = 'tracing'               #: 'tracing', 'finding' or 'windless'
    park_until_odour: bool = True               #: parked until the first non-zero odour
    parked_threshold: float = 0.0               #: odour above which the robots start
    finding_threshold: float = 50.0             #: odour that switches finding -> tracing
    finding_direction: float = 1.0              #: +1 moves left (+cw), -1 right, in finding
    source_declaration: bool = False            #: enable source declaration (19.2)
    declaration_window: float = 10.0            #: s, minimum window of c_f << c_b
    declaration_ratio: float = 0.3              #: declare when mean c_f < ratio * mean c_b
    declaration_min_back: float = 1.0           #: mean c_b must exceed this (sensor units)
    windless_heading: float = 0.0               #: rad, initial formation heading (map frame)
    windless_kp: float = 1.0                    #: PID on delta_c (19.4) -> psi_f, rad per unit
    windless_ki: float = 0.0                    #: integral gain, rad per (unit s)
    windless_kd: float = 0.0                    #: derivative gain, rad s per unit
    # --- marine leader mode (24.1-24.16)
    marine_leader: bool = False                 #: absolute positions, (v, psi) output
    salinity_bound: float = 50.0                #: S_max of (24.1), ppt
    current_direction: float = 0.0              #: rad, up-flow direction (flow comes from), map
    current_speed: float = 0.0                  #: |w| of (24.9), m/s (0 = unknown)
    speed_gain: float = 1.0                     #: m/s per unit urge in (24.12)
    max_speed: float = 1.0                      #: v_max of (24.12), m/s
    base_distance: float = 10.0                 #: d of (24.5)/(24.16), m
    follower_depth: float = 0.0                 #: D of (24.16), m

    def validate(self) -> None:
        """Raise ValueError naming the first inconsistent field."""
        positive = ('axle_length', 'wind_measurement_variance', 'share_expiry', 'range_period',
                    'centring_gain', 'wind_speed_time_constant', 'declaration_window',
                    'salinity_bound')
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ValueError(f'{name}: must be > 0, got {getattr(self, name)}')
        nonneg = ('wind_process_variance', 'transient_edge_range', 'centring_max',
                  'linear_gain', 'angular_gain', 'max_linear_speed', 'max_angular_speed',
                  'crosswind_gain', 'max_filter_window', 'vertical_gain', 'max_vertical_speed',
                  'vertical_speed_gain', 'current_speed', 'speed_gain', 'max_speed',
                  'follower_depth', 'upwind_weight', 'centring_weight', 'formation_weight')
        for name in nonneg:
            if not getattr(self, name) >= 0.0:
                raise ValueError(f'{name}: must be >= 0, got {getattr(self, name)}')
        if self.max_filter_samples < 1:
            raise ValueError(f'max_filter_samples: must be >= 1, got {self.max_filter_samples}')
        if self.stale_cycles < 1:
            raise ValueError(f'stale_cycles: must be >= 1, got {self.stale_cycles}')
        if self.crosswind_scaling not in SCALING_LAWS:
            raise ValueError(f'crosswind_scaling: must be one of {SCALING_LAWS}, '
                             f'got {self.crosswind_scaling!r}')
        if self.initial_mode not in ('tracing', 'finding', 'windless'):
            raise ValueError("initial_mode: must be 'tracing', 'finding' or 'windless', "
                             f'got {self.initial_mode!r}')
        if not 0.0 < self.crosswind_scale_min <= self.crosswind_scale_max:
            raise ValueError('crosswind_scale_min: must satisfy 0 < min <= '
                             f'crosswind_scale_max, got {self.crosswind_scale_min} / '
                             f'{self.crosswind_scale_max}')
        if not self.vertical_scale_min <= self.vertical_scale_max:
            raise ValueError('vertical_scale_min: must be <= vertical_scale_max')
        if not self.altitude_min <= self.altitude_max:
            raise ValueError('altitude_min: must be <= altitude_max')
        if not 0.0 < self.declaration_ratio < 1.0:
            raise ValueError(f'declaration_ratio: must be in (0, 1), got '
                             f'{self.declaration_ratio}')
        if self.finding_direction not in (-1.0, 1.0):
            raise ValueError(f'finding_direction: must be +1 or -1, got '
                             f'{self.finding_direction}')
        if self.marine_leader:
            bh.marine_scale_bound(self.follower_depth, self.base_distance)

    @classmethod
    def field_names(cls) -> List[str]:
        """Names of all parameters, in declaration order."""
        return [f.name for f in dataclasses.fields(cls)]


@dataclasses.dataclass
class NeighbourMeasurement:
    """One range-and-bearing (and elevation) observation of a team mate, observer frame."""

    neighbour_id: str
    range: float        #: m
    bearing: float      #: rad, CCW from the observer's x axis
    elevation: float = 0.0  #: rad, above the observer's x-y plane
    t: float = 0.0      #: s, measurement time


@dataclasses.dataclass
class TracerOutput:
    """Result of one control cycle."""

    mode: int
    linear_velocity: float      #: m/s, v of (17.12) (0 when marine)
    angular_velocity: float     #: rad/s, omega of (17.13)
    vertical_velocity: float    #: m/s, flying robot only (20.3)
    speed: float                #: m/s, (24.12) marine reference (NaN otherwise)
    heading: float              #: rad, (24.13) marine heading reference (NaN otherwise)
    share: Dict                 #: fields of plume_msgs/FormationShare
    status: Dict                #: fields of plume_msgs/TracerStatus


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
        self.params = params
        self.robot_id = robot_id
        self.formation = formation
        self.finding_formation = finding_formation
        self.dims = 3 if formation.is_3d else 2
        self.wind_filter = WindKalmanFilter(params.axle_length, params.wind_process_variance,
                                            params.wind_measurement_variance)
        self.max_filter = SlidingMaxFilter(params.max_filter_samples, params.max_filter_window)
        self.wind_speed = math.nan
        self._wind_speed_t: Optional[float] = None
        self._odometry_t: Optional[float] = None
        self.shares: Dict[str, Tuple[float, Mapping]] = {}
        self.measurements: Dict[str, NeighbourMeasurement] = {}
        self.follower_odour: Optional[Tuple[float, float]] = None
        self.position: Optional[np.ndarray] = None
        self.heading: Optional[float] = None
        self.altitude: Optional[float] = None
        self.current_direction = params.current_direction
        self.current_speed = params.current_speed
        self.crosswind_scale = params.crosswind_scale_initial
        self.vertical_scale = params.vertical_scale_initial
        self.upwind_scale = params.upwind_scale
        self.last_t: Optional[float] = None
        self.source_declared = False
        self._declaration: Deque[Tuple[float, float, float]] = collections.deque()
        self._pid_integral = 0.0
        self._pid_previous: Optional[float] = None
        self.windless_heading = params.windless_heading
        self._psi_f = math.nan
        self.mode = MODE_PARKED
        self._requested = MODE_BY_NAME[params.initial_mode]
        if not params.park_until_odour or self._requested == MODE_FINDING:
            self.mode = self._requested
        if self.mode == MODE_FINDING and finding_formation is None:
            raise ValueError('initial_mode: finding needs a finding formation '
                             '(parameter finding_formation_file)')
        if params.marine_leader:
            bound = bh.marine_scale_bound(params.follower_depth, params.base_distance)
            # (24.16) strict bound: keep a 0.1 % margin below it
            self._crosswind_upper = min(params.crosswind_scale_max, bound * 0.999)
        else:
            self._crosswind_upper = params.crosswind_scale_max
        self.crosswind_scale = min(self.crosswind_scale, self._crosswind_upper)

    # ---------------------------------------------------------------- sensor events
    def add_wind(self, direction: float, speed: float = math.nan, t: float = 0.0,
                 variance: float = 0.0) -> None:
        """Feed one anemometer reading (direction the wind comes from, robot frame, rad)."""
        if _finite(direction):
            self.wind_filter.update(direction, variance if variance > 0.0 else None)
        if _finite(speed):
            if not _finite(self.wind_speed) or self._wind_speed_t is None:
                self.wind_speed = float(speed)
            else:
                alpha = 1.0 - math.exp(-max(t - self._wind_speed_t, 0.0)
                                       / self.params.wind_speed_time_constant)
                self.wind_speed += alpha * (float(speed) - self.wind_speed)
            self._wind_speed_t = t

    def add_odour(self, value: float, t: float) -> None:
        """Feed one baseline-subtracted odour sample (sensor units) taken at ``t`` (s)."""
        if _finite(value):
            self.max_filter.update(value, t)

    def add_salinity(self, salinity: float, t: float) -> None:
        """Feed one salinity sample (ppt); converted to freshness (24.1) and max-filtered."""
        if _finite(salinity):
            self.max_filter.update(bh.freshness(salinity, self.params.salinity_bound), t)

    def add_follower_odour(self, value: float, t: float) -> None:
        """Feed the follower's max-filtered odour relayed in its ranging request (24.1)."""
        if _finite(value) and self.formation.follower_id:
            self.follower_odour = (t, float(value))

    def add_odometry(self, left_increment: float, right_increment: float, t: float) -> None:
        """Feed wheel travel since the previous call (m); predicts the wind filter (17.1)."""
        dt = 0.0 if self._odometry_t is None else max(t - self._odometry_t, 0.0)
        self._odometry_t = t
        self.wind_filter.predict(right_increment, left_increment, dt)

    def add_range(self, measurement: NeighbourMeasurement) -> None:
        """Feed one range/bearing/elevation observation of a team mate."""
        if measurement.neighbour_id == self.robot_id:
            return
        if measurement.neighbour_id not in self.formation.robot_ids:
            return
        if not (_finite(measurement.range) and _finite(measurement.bearing)):
            return
        self.measurements[measurement.neighbour_id] = measurement

    def add_share(self, share: Mapping, t: float) -> None:
        """Store a team mate's broadcast (fields of plume_msgs/FormationShare), received at t."""
        sender = str(share.get('robot_id', ''))
        if not sender or sender == self.robot_id:
            return
        self.shares[sender] = (t, share)
        relayed = share.get('relayed_odour', math.nan)
        if _finite(relayed) and self.formation.follower_id:
            previous = self.follower_odour
            if previous is None or previous[0] <= t:
                self.follower_odour = (t, float(relayed))

    def add_pose(self, position: Optional[Sequence[float]] = None,
                 heading: Optional[float] = None, altitude: Optional[float] = None) -> None:
        """Feed the own GPS position (m, map), compass heading (rad, map) or altitude (m)."""
        if position is not None:
            self.position = np.asarray(position, dtype=float)[:2].copy()
        if _finite(heading):
            self.heading = float(heading)
        if _finite(altitude):
            self.altitude = float(altitude)

    def set_current(self, direction: float, speed: float = math.nan) -> None:
        """Update the up-flow direction (rad, map, flow comes from) and speed (m/s), 24.1."""
        if _finite(direction):
            self.current_direction = float(direction)
        if _finite(speed):
            self.current_speed = float(speed)

    # ---------------------------------------------------------------- mode switching
    def set_mode(self, mode: int) -> Tuple[bool, str]:
        """Switch the behaviour online (SetMode service); return (accepted, message)."""
        if mode not in MODE_NAMES:
            return False, f'unknown mode {mode}'
        if mode == MODE_SOURCE_DECLARED:
            return False, 'source_declared is a result of the tracer, not a request'
        if mode == MODE_FINDING and self.finding_formation is None:
            return False, 'finding needs a finding formation (finding_formation_file)'
        if mode == MODE_WINDLESS and self.params.marine_leader:
            return False, 'windless tracing is not defined for the marine leader'
        if mode in (MODE_TRACING, MODE_WINDLESS):
            self._declaration.clear()
            self.source_declared = False
        if mode == MODE_WINDLESS and self.mode != MODE_WINDLESS:
            self._pid_integral, self._pid_previous = 0.0, None
        if mode == MODE_PARKED:
            self._requested = MODE_TRACING if self.mode == MODE_PARKED else self.mode
        self.mode = mode
        return True, f'mode set to {MODE_NAMES[mode]}'

    # ---------------------------------------------------------------- shared data
    def _fresh_shares(self, t: float) -> Dict[str, Mapping]:
        expiry = self.params.share_expiry
        return {rid: share for rid, (ts, share) in self.shares.items() if t - ts <= expiry}

    def odour_values(self, t: float) -> Dict[str, float]:
        """Latest non-expired max-filtered odour per robot.

        A robot without a value (its own max filter still empty, its share expired or NaN) is
        left out, so it does not count as a zero in the class means (17.1.1).
        """
        values = {}
        own = self.max_filter.value(t)
        if _finite(own):
            values[self.robot_id] = own
        for rid, share in self._fresh_shares(t).items():
            value = share.get('max_filtered_odour', math.nan)
            if _finite(value):
                values[rid] = float(value)
        follower = self.formation.follower_id
        if follower and self.follower_odour is not None:
            ts, value = self.follower_odour
            if t - ts <= max(self.params.share_expiry, 0.0):
                values[follower] = value
        return values

    def class_means(self, t: float, formation: Optional[Formation] = None) -> Dict[str, float]:
        """c_l, c_c, c_r, c_f, c_b, c_t, c_b(ottom) of 17.1.1, 19.2, 20.6 (NaN when empty)."""
        formation = formation or self.formation
        values = self.odour_values(t)
        means = {}
        for key, members in formation.classes().items():
            vals = [values[r] for r in members if r in values]
            means[key] = sum(vals) / len(vals) if vals else math.nan
        classes = formation.classes()
        if self.params.scale_centre_includes_flyer and classes['top_centre']:
            vals = [values[r] for r in classes['centre'] + classes['top_centre'] if r in values]
            means['centre_with_flyer'] = sum(vals) / len(vals) if vals else math.nan
        return means

    def _stale_after(self) -> float:
        return self.params.stale_cycles * self.params.range_period

    def active_neighbours(self, t: float, formation: Optional[Formation] = None) -> List[str]:
        """Neighbours currently in the hybrid graph (17.2.3).

        Static-graph neighbours with a range received in the last ``stale_cycles`` board
        cycles, plus any other formation member measured in that time closer than
        ``transient_edge_range`` (transient collision links). In the marine mode the
        positions come from the shares, so a static neighbour is active while its share with
        a position is fresh.
        """
        formation = formation or self.formation
        static = formation.neighbours(self.robot_id)
        if self.params.marine_leader:
            fresh = self._fresh_shares(t)
            return [r for r in static if r in fresh and fresh[r].get('has_position')]
        horizon = self._stale_after()
        active = []
        for rid in formation.robot_ids:
            m = self.measurements.get(rid)
            if m is None or t - m.t >= horizon - 1e-9:
                continue
            if rid in static or m.range < self.params.transient_edge_range:
                active.append(rid)
        return active

    def relative_position(self, neighbour_id: str, t: float) -> np.ndarray:
        """Position of a neighbour relative to this robot, robot frame (map frame if marine).

        Uses the pairwise mean of the own and the neighbour's broadcast range (17.2.1).
        """
        if self.params.marine_leader:
            share = self._fresh_shares(t)[neighbour_id]
            pos = share.get('position', (0.0, 0.0, 0.0))
            own = self.position if self.position is not None else np.zeros(2)
            return np.array([float(pos[0]) - own[0], float(pos[1]) - own[1]])
        m = self.measurements[neighbour_id]
        rng = m.range
        if self.params.pairwise_mean_ranges:
            share = self._fresh_shares(t).get(neighbour_id)
            if share is not None:
                ids = list(share.get('neighbour_ids', []))
                if self.robot_id in ids:
                    theirs = float(list(share.get('neighbour_ranges', []))[ids.index(
                        self.robot_id)])
                    if math.isfinite(theirs) and theirs > 0.0:
                        rng = 0.5 * (rng + theirs)  # 17.2.1 pairwise mean range
        return bh.range_bearing_to_position(rng, m.bearing, m.elevation, self.dims)

    # ---------------------------------------------------------------- control cycle
    def _theta(self) -> Optional[float]:
        """Upwind direction in the control frame (robot frame; map frame if marine)."""
        if self.params.marine_leader:
            return self.current_direction
        return self.wind_filter.estimate

    def _formation_urge(self, t: float, theta: float, formation: Formation,
                        scales: Tuple[float, float, float], active: List[str]) -> np.ndarray:
        own_bias = formation.bias(self.robot_id)[:self.dims]
        positions, biases = [], []
        for rid in active:
            diff = formation.bias(rid)[:self.dims] - own_bias
            positions.append(self.relative_position(rid, t))
            biases.append(bh.dynamic_bias(theta, diff, *scales[:self.dims]))  # (17.6)/(20.4)
        return bh.laplacian_feedback(positions, biases, self.dims)  # (17.5)/(20.3)/(24.6)

    def _update_scales(self, means: Dict[str, float], dt: float) -> None:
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
        if p.crosswind_scaling == 'integral':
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

    def _check_declaration(self, t: float, means: Dict[str, float]) -> None:
        """Source declaration (19.2): c_f << c_b persistently over the window."""
        p = self.params
        if not (_finite(means['front']) and _finite(means['back'])):
            self._declaration.clear()
            return
        self._declaration.append((t, means['front'], means['back']))
        # keep one sample at or before the window start, so the window is fully covered
        while (len(self._declaration) >= 2
               and self._declaration[1][0] <= t - p.declaration_window):
            self._declaration.popleft()
        if t - self._declaration[0][0] < p.declaration_window:
            return
        front = float(np.mean([f for _, f, _ in self._declaration]))
        back = float(np.mean([b for _, _, b in self._declaration]))
        if back >= p.declaration_min_back and front < p.declaration_ratio * back:
            self.source_declared = True
            self.mode = MODE_SOURCE_DECLARED

    def step(self, t: float) -> TracerOutput:
        """Run one control cycle at time ``t`` (s) and return command, share and status."""
        p = self.params
        dt = 0.0 if self.last_t is None else max(t - self.last_t, 0.0)
        self.last_t = t
        peak = max(self.odour_values(t).values(), default=-math.inf)   # -inf: no value yet
        if self.mode == MODE_PARKED:
            if peak > p.parked_threshold:
                self.mode = self._requested
        if self.mode == MODE_FINDING and peak > p.finding_threshold:
            self.mode = MODE_TRACING  # 19.1: plume found, switch to tracing
        formation = self.formation
        if self.mode == MODE_FINDING and self.finding_formation is not None:
            formation = self.finding_formation
        means = self.class_means(t, formation)
        active = self.active_neighbours(t, formation)
        theta = self._theta()
        u = np.zeros(self.dims)
        moving = self.mode in (MODE_FINDING, MODE_TRACING, MODE_WINDLESS)
        if moving and self.mode == MODE_TRACING:
            self._update_scales(means, dt)
            if p.source_declaration:
                self._check_declaration(t, means)
                moving = self.mode == MODE_TRACING
        if moving and self.mode == MODE_WINDLESS and self.heading is not None:
            u = self._windless_urge(t, dt, means, active, formation)
        elif moving and self.mode != MODE_WINDLESS and theta is not None:
            if self.mode == MODE_FINDING:
                upwind_scale, crosswind_scale = bh.finding_scales(
                    self.wind_speed if _finite(self.wind_speed) else 1.0)  # (19.2)-(19.3)
                scales = (upwind_scale, crosswind_scale, self.vertical_scale)
                # 19.1: crosswind motion u_w = R(theta) [0, 1], no centring
                u_w = bh.rotation(theta, self.dims) @ np.r_[0.0, p.finding_direction,
                                                            [0.0] * (self.dims - 2)]
                u_c = np.zeros(self.dims)
            else:
                scales = (self.upwind_scale, self.crosswind_scale, self.vertical_scale)
                u_w = bh.upwind_urge(theta, self.dims, self.current_speed if p.marine_leader
                                     else 0.0, max(p.upwind_weight, 1e-12))
                c_l = means['left'] if _finite(means['left']) else 0.0
                c_r = means['right'] if _finite(means['right']) else 0.0
                u_c = bh.centring_urge(theta, c_l, c_r, p.centring_gain, p.centring_max,
                                       self.dims)
            if p.marine_leader:
                scales = (1.0, scales[1], 1.0)  # (24.7): no up-flow scaling
            u_f = self._formation_urge(t, theta, formation, scales, active)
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
                speed, heading = bh.speed_heading_command(u, p.speed_gain, p.max_speed)
        elif moving:
            v, omega = bh.unicycle_command(u, p.linear_gain, p.angular_gain,
                                           p.max_linear_speed, p.max_angular_speed)
            if self.dims == 3:
                vz = min(max(p.vertical_speed_gain * float(u[2]), -p.max_vertical_speed),
                         p.max_vertical_speed)
                if self.altitude is not None:  # vertical limits of the flying robot
                    if self.altitude >= p.altitude_max and vz > 0.0:
                        vz = 0.0
                    if self.altitude <= p.altitude_min and vz < 0.0:
                        vz = 0.0
        horizon = self._stale_after()
        measured = [(rid, m.range) for rid, m in sorted(self.measurements.items())
                    if t - m.t < horizon]
        position = (tuple(self.position) + (0.0,)) if self.position is not None else None
        share = {
            'robot_id': self.robot_id,
            'max_filtered_odour': self.max_filter.value(t),
            'neighbour_ids': [rid for rid, _ in measured],
            'neighbour_ranges': [r for _, r in measured],
            'has_position': position is not None,
            'position': position if position is not None else (0.0, 0.0, 0.0),
            'heading': self.heading if self.heading is not None else 0.0,
            'crosswind_scale': self.crosswind_scale,
            'relayed_odour': (self.follower_odour[1] if self.follower_odour is not None
                              else math.nan),
        }
        theta = self._theta()
        wind_map = math.nan
        if not p.marine_leader and theta is not None and self.heading is not None:
            wind_map = bh.wrap_angle(theta + self.heading)
        elif p.marine_leader:
            wind_map = self.current_direction
        status = {
            'robot_id': self.robot_id,
            'mode': self.mode,
            'upwind_scale': self.upwind_scale,
            'crosswind_scale': self.crosswind_scale,
            'vertical_scale': self.vertical_scale if self.dims == 3 else 1.0,
            'mean_left': means['left'], 'mean_centre': means['centre'],
            'mean_right': means['right'], 'mean_front': means['front'],
            'mean_back': means['back'], 'mean_top': means['top'],
            'mean_bottom': means['bottom'],
            'wind_direction': theta if (theta is not None and not p.marine_leader)
            else math.nan,
            'wind_direction_map': wind_map,
            'wind_speed': self.wind_speed if not p.marine_leader else self.current_speed,
            'max_filtered_odour': self.max_filter.value(t),
            'linear_velocity': v if not p.marine_leader else speed,
            'angular_velocity': omega,
            # marine: (24.13) heading; windless Kheperas: the formation heading psi_f (19.5)
            'heading_reference': (heading if p.marine_leader else
                                  self._psi_f if self.mode == MODE_WINDLESS else math.nan),
            'active_neighbours': list(active),
            'source_declared': self.source_declared,
        }
        return TracerOutput(mode=self.mode, linear_velocity=v, angular_velocity=omega,
                            vertical_velocity=vz, speed=speed, heading=heading, share=share,
                            status=status)

"""Parameters of the formation plume tracer (thesis Part IV, 19, 20 and 24.2), ROS-free.

Every field of :class:`TracerParams` is a declared parameter of the tracer node with the same
name, type and default (``formation_control.tracer_node``); ``config/params/tracer_*.yaml``
hold the per-scenario values.
"""

from __future__ import annotations

import dataclasses
from typing import List

from formation_control.core import behaviours as bh
from formation_control.core.supervisor import SupervisorSettings

#: laws of the crosswind scale s_cw: (17.14), (17.7), constant
SCALING_LAWS = ('integral', 'proportional', 'fixed')
#: modes a tracer can start in (``initial_mode``), names of formation_control.core.modes
INITIAL_MODES = ('tracing', 'finding', 'windless')
#: values of ``supervisor`` (beyond the thesis: core.supervisor)
SUPERVISOR_MODES = ('off', 'on')
#: what the supervisor searches with: the diagonal of 19.1, or the tracing formation itself
FINDING_ARRANGEMENTS = ('diagonal', 'formation')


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
    #: k_z, vertical plume centring (beyond the thesis): > 0 adds the (17.9)-like urge on the
    #: vertical axis from c_t - c_b and takes c_l, c_c, c_r over every layer; 0 = thesis
    vertical_centring_gain: float = 0.0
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
    # --- mission supervisor and robot loss (beyond the thesis; core.supervisor)
    supervisor: str = 'off'                     #: 'on': find, trace, re-acquire, declare
    search_delay: float = 5.0                   #: s without contact before finding
    lost_threshold: float = 20.0                #: formation max odour below this = no plume
    lost_time: float = 5.0                      #: s below lost_threshold = plume lost
    reacquire: str = 'sweep'                    #: 'sweep' or 'backtrack' (then sweep)
    backtrack_time: float = 10.0                #: s downwind before sweeping (backtrack)
    sweep_leg_time: float = 5.0                 #: s, first zig-zag leg; leg k: (k+1) x this
    search_upwind: float = 0.0                  #: upwind part of the search urge
    finding_arrangement: str = 'diagonal'       #: 'diagonal' (derived or file), 'formation'
    arena_min_x: float = 0.0                    #: m, map; arena bounds (all 0 = unknown)
    arena_min_y: float = 0.0                    #: m
    arena_max_x: float = 0.0                    #: m
    arena_max_y: float = 0.0                    #: m
    arena_margin: float = 0.3                   #: m, a search leg ends this far from a wall
    loss_cycles: int = 0                        #: cycles unheard = robot lost, re-form; 0 off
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
                  'follower_depth', 'upwind_weight', 'centring_weight', 'formation_weight',
                  'vertical_centring_gain')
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
        if self.initial_mode not in INITIAL_MODES:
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
        if self.supervisor not in SUPERVISOR_MODES:
            raise ValueError(f"supervisor: must be 'on' or 'off', got {self.supervisor!r}")
        if self.finding_arrangement not in FINDING_ARRANGEMENTS:
            raise ValueError(f'finding_arrangement: must be one of {FINDING_ARRANGEMENTS}, '
                             f'got {self.finding_arrangement!r}')
        if self.loss_cycles < 0:
            raise ValueError(f'loss_cycles: must be >= 0, got {self.loss_cycles}')
        if self.supervisor == 'on':
            self.supervisor_settings().validate()
        if self.marine_leader:
            bh.marine_scale_bound(self.follower_depth, self.base_distance)

    def supervisor_settings(self) -> SupervisorSettings:
        """Return the supervisor's settings (core.supervisor) from these parameters."""
        return SupervisorSettings(
            finding_threshold=self.finding_threshold, search_delay=self.search_delay,
            lost_threshold=self.lost_threshold, lost_time=self.lost_time,
            reacquire=self.reacquire, backtrack_time=self.backtrack_time,
            sweep_leg_time=self.sweep_leg_time, search_upwind=self.search_upwind,
            first_direction=self.finding_direction,
            arena=(self.arena_min_x, self.arena_min_y, self.arena_max_x, self.arena_max_y),
            arena_margin=self.arena_margin)

    @classmethod
    def field_names(cls) -> List[str]:
        """Names of all parameters, in declaration order."""
        return [f.name for f in dataclasses.fields(cls)]

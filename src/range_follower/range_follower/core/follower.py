"""The range-based follower: chapter 11 laws on top of the 11.2 practical layer.

:class:`FollowerCore` is what the node and the headless runner drive::

    core = FollowerCore(FollowerParams(...))
    request = core.poll_request(t)          # -> (leader_id, payload bytes) or None
    core.on_range('leader_a', 13.2, t, payload=reply_bytes)
    core.on_odour(value, t)
    command = core.step(t, own_heading=psi, own_speed=v)   # -> FollowerCommand
    core.status()                           # FollowerStatus fields

Data flow (Fig 11.2): ranges -> outlier gate (11.42-11.43) -> hybrid Kalman filter per leader
(11.39-11.41) -> epsilon, delta (11.1-11.2) with d or d_f (26.1-26.2) -> PI speed (11.15) and
heading (11.20) laws with psi_f from the circular heading filter (11.2.3) or from range rates
(11.37-11.38). The along/cross-track variant (13.1-13.4) replaces the last stage.

Beyond the thesis (README "Link robustness"): ``estimator='robust'`` (the default) puts
:class:`~range_follower.core.filters.RobustRangeEstimator` between the gate and the filter and
compensates the follower's own motion and the formation's turn (the turn rate of psi_f in
the range KFs' input and as a heading feed-forward beside 11.20); ``estimator='thesis'`` is
the 11.2 practical layer as printed. ``leader_timeout`` makes the follower hold on the
leader it still hears when the other falls silent, and stop (and surface) when both do.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional, Tuple, Union

from plume_common import payload as payload_codec
from plume_common.angles import wrap_angle
from plume_common.filters import SlidingMaxFilter

from range_follower.core.along_cross import AlongCrossTrackController, along_cross_errors
from range_follower.core.filters import (CircularKalmanFilter, GateDecision, OutlierGate,
                                         RangeKalmanFilter, RobustRangeEstimator)
from range_follower.core.laws import (PISpeedController, common_mode_error,
                                      differential_mode_error,
                                      formation_heading_from_range_rates, heading_law,
                                      interior_angles)
from range_follower.core.scale import (crosswind_scale_bound, default_upflow_offset,
                                       desired_range)
from range_follower.core.tdma import POLICIES, RangingScheduler

FORMATIONS = ('triangle', 'along_cross')
HEADING_SOURCES = ('piggyback', 'range_rates')
ESTIMATORS = ('robust', 'thesis')
#: link states of :attr:`FollowerCore.link_state`
LINK_BOTH, LINK_ONE, LINK_NONE = 'both', 'one_leader', 'no_leader'


#: unit and meaning of every FollowerParams field (node parameter docs and README table)
PARAMETER_DOCS: Dict[str, Tuple[str, str]] = {
    'leader_ids': ('-', 'ids of leader A (vehicle 2, on the right) and B (3, left); in-line '
                   'formation: front, back'),
    'formation': ('-', "'triangle' (11.1-11.20) or 'along_cross' (13.1-13.4)"),
    'heading_source': ('-', "'piggyback' (circular KF on reply headings, 11.2.3) or "
                       "'range_rates' (11.37-11.38)"),
    'leader_separation': ('m', 'd, base distance between the leaders (in-line: L)'),
    'desired_range': ('m', 'd of (11.1) when scale_adjustment is off (24.3)'),
    'kp_speed': ('1/s', 'K_p^s of (11.15) / (13.3)'),
    'ki_speed': ('1/s^2', 'K_i^s of (11.15) / (13.3)'),
    'kp_heading': ('rad/m', 'K_p^h of (11.20) / (13.4)'),
    'gamma_limit': ('rad', 'gamma(y) = gamma_limit sat(y) in (11.20); thesis pi/2'),
    'speed_min': ('m/s', 'lower saturation of the speed law'),
    'speed_max': ('m/s', 'upper saturation of the speed law'),
    'integral_initial': ('m/s', 'initial integral state xi (leader speed guess)'),
    'continuous_ranges': ('-', 'ranges arrive continuously (12.1); no TDMA requests'),
    'ranging_period': ('s', 'TDMA slot: one request every period, alternating (11.2.1)'),
    'reply_timeout': ('s', 'a request without reply after this is counted missing'),
    'ranging_policy': ('-', "'alternate' (thesis) or 'stalest' (retry a lost leader once)"),
    'range_sigma': ('m', 'measurement noise of the range KFs (11.41); thesis 0.22'),
    'range_process_noise': ('m^2/s^3', 'spectral density of w in (11.40)'),
    'heading_sigma': ('rad', 'measurement noise of the heading KF (1-byte quantisation + '
                      'compass)'),
    'heading_process_noise': ('rad^2/s^3', 'spectral density of the heading KF'),
    'outlier_gate': ('-', 'enable the gate of (11.42)-(11.43)'),
    'own_motion_compensation': ('-', 'feed -v cos(alpha_i - psi) (11.5) to the range KFs '
                                '(deviation, off = thesis; always on with estimator robust in the '
                                'triangle formation)'),
    'estimator': ('-', "'robust' (innovation gate, re-acquisition, own-motion compensation, "
                  "turn terms; beyond the thesis) or 'thesis' (11.39-11.43 as printed)"),
    'robust_process_noise': ('m^2/s^3', 'robust: spectral density of w in (11.40) (the '
                             'compensated model leaves only the leaders\' part)'),
    'innovation_gate_sigmas': ('-', 'robust: k of the gate |m - z_hat| <= k sqrt(P + R)'),
    'innovation_gate_max': ('m', 'robust: upper bound of the innovation gate'),
    'reinit_gap': ('s', 'robust: no accepted range for this long -> re-acquire the range'),
    'reinit_consistent': ('-', 'robust: consecutive rejected ranges on one line that '
                          're-acquire the range'),
    'reinit_tolerance': ('m', 'robust: largest distance of those ranges from their line'),
    'leader_timeout': ('s', 'a leader not heard for this long is silent: hold on the other, '
                       'stop when both are (0 = off, thesis)'),
    'surface_when_lost': ('-', 'with both leaders silent, depth reference 0 (surface)'),
    'relative_speed_bound': ('m/s', 'v_sup of (11.42)'),
    'gate_accept_gain': ('-', 'k_a of (11.42); thesis 0.5'),
    'gate_relax_gain': ('-', 'k_r of (11.43); thesis 0.25'),
    'min_speed_for_heading_estimate': ('m/s', 'below this (11.37)-(11.38) hold the last '
                                       'estimate'),
    'odour_window': ('s', 'sliding max filter of the relayed odour (24.1); thesis 4'),
    'depth': ('m', 'D, nominal follower depth (positive down)'),
    'scale_adjustment': ('-', 'use d_f of (26.1)/(26.2) with s_cw from the replies'),
    'variable_depth': ('-', 'depth reference s_v D with s_v from the replies (26.2)'),
    'upflow_offset': ('m', 'd_x of (26.1); NaN derives sqrt(3/4 d^2 - D^2)'),
    'side': ('-', 'along_cross: -1 follower on the right, +1 left'),
    'desired_along': ('m', 'along_cross: a_d of p_d in the front leader frame; NaN = -L/2'),
    'desired_cross': ('m', 'along_cross: c_d of p_d (negative = right)'),
    'ki_heading': ('rad/(m s)', 'along_cross: K_i^h of (13.4)'),
    'nominal_speed': ('m/s', 'along_cross: v_nom of (13.3)'),
    'heading_correction_limit': ('rad', 'along_cross: saturation of the PI term of (13.4)'),
}


@dataclass
class FollowerParams:
    """Follower parameters; defaults are the thesis's full-simulation values (12.2).

    Distances in m, speeds in m/s, angles in rad, times in s. See the README table of the
    follower node for one line per field.
    """

    leader_ids: Tuple[str, str] = ('leader_a', 'leader_b')
    formation: str = 'triangle'
    heading_source: str = 'piggyback'
    leader_separation: float = 13.0
    desired_range: float = 13.0
    kp_speed: float = 0.2
    ki_speed: float = 0.005
    kp_heading: float = 0.1
    gamma_limit: float = 0.5 * math.pi
    speed_min: float = 0.0
    speed_max: float = 1.0
    integral_initial: float = 0.0
    continuous_ranges: bool = False
    ranging_period: float = 2.0
    reply_timeout: float = 1.5
    ranging_policy: str = 'alternate'
    range_sigma: float = 0.2
    range_process_noise: float = 0.01
    heading_sigma: float = 0.05
    heading_process_noise: float = 0.002
    outlier_gate: bool = True
    own_motion_compensation: bool = False
    estimator: str = 'robust'
    robust_process_noise: float = 0.001
    innovation_gate_sigmas: float = 3.0
    innovation_gate_max: float = 3.0
    reinit_gap: float = 60.0
    reinit_consistent: int = 4
    reinit_tolerance: float = 0.75
    leader_timeout: float = 40.0
    surface_when_lost: bool = True
    relative_speed_bound: float = 1.5
    gate_accept_gain: float = 0.5
    gate_relax_gain: float = 0.25
    min_speed_for_heading_estimate: float = 0.05
    odour_window: float = 4.0
    depth: float = 0.0
    scale_adjustment: bool = False
    variable_depth: bool = False
    upflow_offset: float = math.nan
    side: int = -1
    desired_along: float = math.nan
    desired_cross: float = -10.0
    ki_heading: float = 0.0
    nominal_speed: float = 0.0
    heading_correction_limit: float = math.pi / 3.0

    def __post_init__(self) -> None:
        """Validate every field; raise ValueError naming the first bad one."""
        self.leader_ids = tuple(self.leader_ids)
        if len(self.leader_ids) != 2 or len(set(self.leader_ids)) != 2 or not all(
                isinstance(i, str) and i for i in self.leader_ids):
            raise ValueError(f'leader_ids: need two distinct non-empty names, got '
                             f'{self.leader_ids!r}')
        choices = (('formation', FORMATIONS), ('heading_source', HEADING_SOURCES),
                   ('ranging_policy', POLICIES), ('estimator', ESTIMATORS))
        for name, allowed in choices:
            if getattr(self, name) not in allowed:
                raise ValueError(f'{name}: must be one of {allowed}, got '
                                 f'{getattr(self, name)!r}')
        positive = ('leader_separation', 'desired_range', 'kp_speed', 'kp_heading',
                    'gamma_limit', 'speed_max', 'ranging_period', 'reply_timeout',
                    'range_sigma', 'range_process_noise', 'heading_sigma',
                    'heading_process_noise', 'relative_speed_bound', 'odour_window',
                    'heading_correction_limit', 'min_speed_for_heading_estimate',
                    'innovation_gate_sigmas', 'innovation_gate_max', 'reinit_gap',
                    'robust_process_noise',
                    'reinit_tolerance')
        for name in positive:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not value > 0.0:
                raise ValueError(f'{name}: must be a number > 0, got {value!r}')
        if isinstance(self.reinit_consistent, bool) or not isinstance(
                self.reinit_consistent, int) or self.reinit_consistent < 2:
            raise ValueError(f'reinit_consistent: must be an integer >= 2, got '
                             f'{self.reinit_consistent!r}')
        for name in ('own_motion_compensation', 'surface_when_lost'):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f'{name}: must be true or false, got {getattr(self, name)!r}')
        for name in ('ki_speed', 'ki_heading', 'depth', 'speed_min', 'leader_timeout'):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not value >= 0.0:
                raise ValueError(f'{name}: must be a number >= 0, got {value!r}')
        if self.speed_min >= self.speed_max:
            raise ValueError('speed_min: must be < speed_max')
        if self.reply_timeout > self.ranging_period:
            raise ValueError('reply_timeout: must be <= ranging_period')
        if 0.0 < self.leader_timeout < 2.0 * self.ranging_period:
            raise ValueError('leader_timeout: must be 0 (off) or >= 2 ranging periods (each '
                             'leader is asked every second slot)')
        if self.gamma_limit > 0.5 * math.pi:
            raise ValueError('gamma_limit: must be <= pi/2 so that sin(gamma(a y)) y > 0')
        if self.heading_correction_limit >= 0.5 * math.pi:
            raise ValueError('heading_correction_limit: must be < pi/2 (13.4)')
        for name in ('gate_accept_gain', 'gate_relax_gain'):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ValueError(f'{name}: must be in (0, 1]')
        if self.side not in (-1, 1):
            raise ValueError(f'side: must be -1 (right) or +1 (left), got {self.side!r}')
        if math.isnan(self.upflow_offset):
            self.upflow_offset = default_upflow_offset(self.leader_separation, self.depth)
        elif self.upflow_offset < 0.0:
            raise ValueError('upflow_offset: must be >= 0 (or NaN to derive it)')
        if math.isnan(self.desired_along):
            self.desired_along = -0.5 * self.leader_separation

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> 'FollowerParams':
        """Build from a mapping (YAML, node parameters); unknown keys raise ValueError."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ValueError(f'{unknown[0]}: unknown follower parameter')
        return cls(**dict(values))


@dataclass(frozen=True)
class FollowerCommand:
    """References for the MEDUSA inner loops (or (v, psi) for a unicycle).

    Attributes
    ----------
    speed : float
        Surge speed reference (m/s).
    heading : float
        Heading reference (rad, map frame).
    depth : float
        Depth reference (m, positive down).
    ready : bool
        False while the filters are not initialised (speed is then 0).
    """

    speed: float
    heading: float
    depth: float
    ready: bool


class FollowerCore:
    """ROS-free follower controller; see the module docstring for the call sequence.

    Parameters
    ----------
    params : FollowerParams
        Validated parameters.
    """

    def __init__(self, params: FollowerParams) -> None:
        self.params = p = params
        # the robust estimator's compensated model needs less process noise (README)
        noise = p.robust_process_noise if p.estimator == 'robust' else p.range_process_noise
        self.range_filters = [RangeKalmanFilter(p.range_sigma, noise,
                                                initial_rate_sigma=p.relative_speed_bound)
                              for _ in range(2)]
        self.gates = [OutlierGate(p.relative_speed_bound, p.gate_accept_gain,
                                  p.gate_relax_gain) for _ in range(2)]
        self.estimators = [RobustRangeEstimator(
            kf, gate, p.innovation_gate_sigmas, p.innovation_gate_max, p.reinit_gap,
            p.reinit_consistent, p.reinit_tolerance)
            for kf, gate in zip(self.range_filters, self.gates)]
        # (11.5)-(11.7) are the triangle's geometry: robust compensates only in that formation
        robust_triangle = p.estimator == 'robust' and p.formation == 'triangle'
        self.compensate = p.own_motion_compensation or robust_triangle
        #: robust, triangle, piggybacked psi_f: the formation's turn rate omega (heading filter)
        #: enters the compensation and the heading reference (README "Turns")
        self.turn_terms = robust_triangle and p.heading_source == 'piggyback'
        #: s, when each leader's last accepted range arrived (a leader whose ranges are all
        #: rejected is as silent as one not heard: its estimate is not steered on)
        self.t_heard = [math.nan, math.nan]
        #: 'both', 'one_leader' (one silent: hold on the other) or 'no_leader' (stopped)
        self.link_state = LINK_BOTH
        self.heading_filter = CircularKalmanFilter(p.heading_sigma, p.heading_process_noise,
                                                   initial_rate_sigma=0.1)
        self.scheduler = RangingScheduler(p.ranging_period, p.reply_timeout, p.ranging_policy)
        self.speed_law = PISpeedController(p.kp_speed, p.ki_speed, p.speed_min, p.speed_max,
                                           p.integral_initial)
        self.along_cross_law = AlongCrossTrackController(
            p.kp_speed, p.ki_speed, p.kp_heading, p.ki_heading, p.nominal_speed,
            p.speed_min, p.speed_max, p.heading_correction_limit)
        self.odour_filter = SlidingMaxFilter(window=p.odour_window)   # (24.1)
        self.crosswind_scale = 1.0
        self.vertical_scale = 1.0
        self.crosswind_scale_received = False
        self.vertical_scale_received = False
        self.outliers_rejected = 0
        self.ranges_received = 0
        self.last_decision: Optional[GateDecision] = None
        self._t_last_step: Optional[float] = None
        self._formation_heading = math.nan
        self._command = FollowerCommand(0.0, 0.0, p.depth, False)
        self._errors = (math.nan, math.nan)
        self._desired = p.desired_range
        self._t = math.nan

    # ----------------------------------------------------------------- inputs
    def leader_index(self, leader: Union[str, int]) -> int:
        """Return 0 (A) or 1 (B) for a leader id or index; ValueError otherwise."""
        if isinstance(leader, int) and leader in (0, 1):
            return leader
        if leader in self.params.leader_ids:
            return self.params.leader_ids.index(leader)
        raise ValueError(f'leader: {leader!r} is not one of {self.params.leader_ids}')

    def poll_request(self, t: float) -> Optional[Tuple[str, bytes]]:
        """Return (leader_id, request payload) when a TDMA slot starts at ``t`` (s).

        The payload carries the follower's max-filtered odour (24.1) and, at depth, its depth.
        Returns None between slots and always in continuous-range mode.
        """
        if self.params.continuous_ranges:
            return None
        request = self.scheduler.poll(t)
        if request is None:
            return None
        odour = self.odour_filter.value(t)
        depth = self._command.depth if self._command.depth > 0.0 else None
        block = payload_codec.encode_request(
            request.leader_index, None if math.isnan(odour) else odour,
            None if depth is None else min(depth, 25.5))
        return self.params.leader_ids[request.leader_index], block

    def on_odour(self, value: float, t: float) -> float:
        """Feed an odour (or freshness, 24.1) sample; return the max-filtered value."""
        return self.odour_filter.update(value, t)

    def on_range(self, leader: Union[str, int], range_m: float, t: float,
                 payload: Optional[bytes] = None, heading: Optional[float] = None,
                 crosswind_scale: Optional[float] = None,
                 vertical_scale: Optional[float] = None) -> GateDecision:
        """Absorb one completed ranging exchange with ``leader`` received at ``t`` (s).

        Parameters
        ----------
        leader : str or int
            Leader id or index (0 = A, 1 = B).
        range_m : float
            Measured range (m).
        t : float
            Reception time (s). Like the thesis (11.2.1), no back-dating of the ~0.5 s latency.
        payload : bytes, optional
            Raw 4-byte reply (decoded here when the fields below are not given). A corrupted
            payload is ignored; the range is still used.
        heading, crosswind_scale, vertical_scale : float, optional
            Already decoded piggybacked fields (e.g. from plume_msgs/AcousticRange).

        Returns
        -------
        GateDecision
            What the outlier gate did with the range.
        """
        index = self.leader_index(leader)
        if not self.params.continuous_ranges:
            self.scheduler.on_reply(index, t)
        if payload is not None and heading is None:
            self.on_reply_payload(index, payload, t)
        else:
            self._absorb_piggyback(t, heading, crosswind_scale, vertical_scale)
        if not math.isfinite(range_m) or range_m <= 0.0:
            self.outliers_rejected += 1
            self.last_decision = GateDecision.DISCARDED
            return GateDecision.DISCARDED
        if self.params.estimator == 'robust':
            decision = self.estimators[index].offer(range_m, t)
            self.last_decision = decision
            if decision.accepted:
                self.ranges_received += 1
                self.t_heard[index] = float(t)
            else:
                self.outliers_rejected += 1
            return decision
        if self.params.outlier_gate:
            decision = self.gates[index].test(range_m, t)
        else:
            decision = GateDecision.ACCEPTED
        self.last_decision = decision
        if decision.accepted:
            self.range_filters[index].update(range_m, t)
            self.ranges_received += 1
            self.t_heard[index] = float(t)
        else:
            self.outliers_rejected += 1
        return decision

    def on_reply_payload(self, leader: Union[str, int], payload: bytes, t: float) -> bool:
        """Absorb the piggybacked fields of a raw 4-byte reply from ``leader`` at ``t`` (s).

        Returns False (and changes nothing) if the block is corrupted (CRC-4) or malformed.
        """
        self.leader_index(leader)
        try:
            reply = payload_codec.decode_reply(bytes(payload))
        except payload_codec.PayloadError:
            return False
        self._absorb_piggyback(t, reply.heading, reply.crosswind_scale, reply.vertical_scale)
        return True

    def _absorb_piggyback(self, t: float, heading: Optional[float],
                          crosswind_scale: Optional[float],
                          vertical_scale: Optional[float]) -> None:
        if heading is not None and math.isfinite(heading):
            # (11.2.3) both leaders' headings are samples of the same variable psi_f
            self.heading_filter.update(heading, t)
        # a scale that is not finite is no value (the controller counts it as a reject)
        if crosswind_scale is not None and math.isfinite(crosswind_scale):
            self.crosswind_scale = float(crosswind_scale)
            self.crosswind_scale_received = True
        if vertical_scale is not None and math.isfinite(vertical_scale):
            self.vertical_scale = float(vertical_scale)
            self.vertical_scale_received = True

    # ----------------------------------------------------------------- control
    @property
    def ready(self) -> bool:
        """Return True once both ranges and (if piggybacked) the heading are initialised."""
        ranges = all(f.initialised for f in self.range_filters)
        if self.params.heading_source == 'piggyback':
            return ranges and self.heading_filter.initialised
        return ranges

    def current_desired_range(self) -> float:
        """Return d or d_f (m): (26.1)/(26.2) with scale adjustment, else the fixed d (24.3)."""
        p = self.params
        if not p.scale_adjustment:
            return p.desired_range
        s_v = self.vertical_scale if p.variable_depth else 1.0
        return desired_range(p.upflow_offset, p.leader_separation, self.crosswind_scale,
                             p.depth, s_v)

    def depth_reference(self) -> float:
        """Return the depth reference (m): s_v D with variable depth (26.2), else D."""
        p = self.params
        return p.depth * (self.vertical_scale if p.variable_depth else 1.0)

    def step(self, t: float, own_heading: Optional[float] = None,
             own_speed: Optional[float] = None) -> FollowerCommand:
        """Compute the references at time ``t`` (s).

        Parameters
        ----------
        t : float
            Control time (s).
        own_heading : float, optional
            Follower heading from its compass (rad); needed by the range-rate estimator
            (11.37-11.38) and used as the hold heading before the filters are ready.
        own_speed : float, optional
            Follower speed (m/s) for (11.37-11.38); the last commanded speed if omitted.
        """
        p = self.params
        dt = 0.0 if self._t_last_step is None else max(0.0, t - self._t_last_step)
        self._t_last_step = t
        self._t = t
        depth = self.depth_reference()
        if not self.ready:
            hold = own_heading if own_heading is not None else self._command.heading
            self._command = FollowerCommand(0.0, wrap_angle(hold), depth, False)
            return self._command
        for f in self.range_filters:
            f.predict(t)
        if self.compensate:
            self._update_rate_inputs(own_heading, own_speed)
        self.link_state = self._link_state(t)
        range_a, rate_a = self.range_filters[0].estimate(t)
        range_b, rate_b = self.range_filters[1].estimate(t)
        psi_f = self._estimate_formation_heading(t, range_a, range_b, rate_a, rate_b,
                                                 own_heading, own_speed)
        if p.formation == 'along_cross':
            along, cross = along_cross_errors(range_a, range_b, p.leader_separation, p.side,
                                              p.desired_along, p.desired_cross)
            self._errors = (along, cross)
            self._desired = math.nan
            speed, heading = self.along_cross_law.step(along, cross, psi_f, dt)
        else:
            self._desired = self.current_desired_range()
            epsilon = common_mode_error(range_a, range_b, self._desired)
            delta = differential_mode_error(range_a, range_b)
            self._errors = (epsilon, delta)      # what the follower believes (status)
            if self.link_state != LINK_BOTH:
                return self._silent_leader_step(t, dt, depth, psi_f)
            speed = self.speed_law.step(epsilon, dt)
            heading = heading_law(psi_f, delta, p.kp_heading, p.gamma_limit)
            if self.turn_terms:
                heading = wrap_angle(heading + self._turn_heading_offset())
        self._command = FollowerCommand(speed, heading, depth, True)
        return self._command

    def _link_state(self, t: float) -> str:
        """Return 'both', 'one_leader' or 'no_leader' from each leader's last accepted range."""
        timeout = self.params.leader_timeout
        if timeout <= 0.0:
            return LINK_BOTH
        heard = sum(1 for t_i in self.t_heard if math.isfinite(t_i) and t - t_i <= timeout)
        return (LINK_NONE, LINK_ONE, LINK_BOTH)[heard]

    def _silent_leader_step(self, t: float, dt: float, depth: float,
                            psi_f: float) -> FollowerCommand:
        """References with one or both leaders silent (beyond the thesis; README).

        One leader silent: hold the formation by dead reckoning, moving with the formation
        centre's velocity: heading psi_f (the heading filter still hears the other leader's
        replies) and speed xi, the speed law's integral state, which is the leader speed
        estimate of (11.15) (frozen meanwhile). delta (11.2) needs both ranges, and with one
        range the direction to close a gap is not known: a speed law on that one range drove
        the follower away in a turn (it sped up along psi_f while the gap was sideways). Both
        silent: speed 0 on the last heading, at the surface if ``surface_when_lost``. The
        status keeps the (extrapolated) epsilon and delta the filters give.
        """
        p = self.params
        if self.link_state == LINK_NONE:
            depth = 0.0 if p.surface_when_lost else depth
            self._command = FollowerCommand(0.0, self._command.heading, depth, True)
            return self._command
        speed = min(max(self.speed_law.leader_speed_estimate, p.speed_min), p.speed_max)
        if not math.isfinite(psi_f):
            heading = self._command.heading
        elif self.turn_terms:
            heading = wrap_angle(psi_f + self._turn_heading_offset())
        else:
            heading = wrap_angle(psi_f)
        self._command = FollowerCommand(speed, heading, depth, True)
        return self._command

    def _update_rate_inputs(self, own_heading: Optional[float],
                            own_speed: Optional[float]) -> None:
        """Set each range filter's known input u_i = -v cos(alpha_i - psi) from (11.5)-(11.7).

        Deviation from 11.2.1 (option ``own_motion_compensation``, off by default): the thesis
        filters model the range as a double integrator only. Between the sparse updates,
        though, the follower's own speed changes move the ranges in a way the follower knows:
        (11.5) splits z_i_dot into the leaders' part v_f cos(alpha_i - psi_f), left to the
        filter's zeta_2, and the follower's part -v cos(alpha_i - psi), with alpha_i from the
        interior angles (11.6)-(11.9), psi_f from the heading filter and psi from the compass.
        """
        psi_f = self._formation_heading
        if own_heading is None or math.isnan(psi_f):
            return
        speed = self._command.speed if own_speed is None else own_speed
        range_a = self.range_filters[0].estimate()[0]
        range_b = self.range_filters[1].estimate()[0]
        theta_a, theta_b = interior_angles(range_a, range_b,
                                           self.params.leader_separation * self.crosswind_scale)
        alpha_a = theta_a + psi_f - 0.5 * math.pi      # (11.6)
        alpha_b = -theta_b + psi_f + 0.5 * math.pi     # (11.7)
        input_a = -speed * math.cos(alpha_a - own_heading)
        input_b = -speed * math.cos(alpha_b - own_heading)
        if self.turn_terms:
            # beyond (11.5): in a turn at rate omega = dpsi_f/dt the formation rotates rigidly,
            # leader A (right) moves at v_f + omega d/2 and B at v_f - omega d/2 along psi_f;
            # the difference from v_f is known, and left to zeta_2 it drifts in a gap
            half = 0.5 * self.params.leader_separation * self.crosswind_scale
            omega = self._formation_rate()
            input_a += omega * half * math.cos(alpha_a - psi_f)
            input_b -= omega * half * math.cos(alpha_b - psi_f)
        self.range_filters[0].rate_input = input_a
        self.range_filters[1].rate_input = input_b

    def _formation_rate(self) -> float:
        """Return omega (rad/s), the heading filter's rate of psi_f (0 if not finite)."""
        omega = self.heading_filter.estimate()[1]
        return float(omega) if math.isfinite(omega) else 0.0

    def _turn_heading_offset(self) -> float:
        """Return the heading feed-forward (rad) of the follower behind a turning formation.

        Beyond (11.20): the formation turning at omega about a centre at distance h ahead of
        the follower (h = sqrt(d^2 - (d_l/2)^2), the triangle's height) moves the follower's
        place at v_f along psi_f plus omega h sideways, outwards. Without this term (11.20)
        needs delta = -atan(omega h / v_f) / (gamma_limit K_p^h) to steer there (~3.3 m in
        the lawnmower's 20 m turns at 0.5 m/s), on top of the transient. v_f is the leader
        speed estimate xi of (11.15), floored at a tenth of speed_max (xi starts at
        ``integral_initial``, 0 by default). Weighted by 1 / (1 + (epsilon / h)^2): 1 in
        formation, fading out far from the place (a follower rejoining after an outage).
        """
        half = 0.5 * self.params.leader_separation * self.crosswind_scale
        height = math.sqrt(max(self._desired ** 2 - half ** 2, 0.0))
        speed = max(self.speed_law.leader_speed_estimate, 0.1 * self.params.speed_max)
        # the term is the velocity of the follower's place: far from it (|epsilon| ~ h and
        # more, e.g. rejoining after an outage) it would only steer the chase sideways
        epsilon = self._errors[0]
        weight = 1.0 / (1.0 + (epsilon / height) ** 2) if math.isfinite(epsilon) \
            and height > 0.0 else 0.0
        return -weight * math.atan2(self._formation_rate() * height, speed)

    def _estimate_formation_heading(self, t: float, range_a: float, range_b: float,
                                    rate_a: float, rate_b: float,
                                    own_heading: Optional[float],
                                    own_speed: Optional[float]) -> float:
        p = self.params
        if p.heading_source == 'piggyback':
            self.heading_filter.predict(t)
            self._formation_heading = self.heading_filter.estimate(t)[0]
            return self._formation_heading
        if own_heading is None:
            raise ValueError('own_heading: required with heading_source=range_rates')
        speed = self._command.speed if own_speed is None else own_speed
        if math.isnan(self._formation_heading):
            self._formation_heading = own_heading
        if speed >= p.min_speed_for_heading_estimate:
            separation = p.leader_separation * self.crosswind_scale
            self._formation_heading = formation_heading_from_range_rates(
                range_a, range_b, rate_a, rate_b, separation,
                max(self.speed_law.leader_speed_estimate, 0.0), speed, own_heading)
        return self._formation_heading

    # ----------------------------------------------------------------- status
    def status(self) -> Dict[str, Any]:
        """Return the plume_msgs/FollowerStatus fields (except header and robot_id)."""
        estimates = [f.estimate(self._t if math.isfinite(self._t) else None)
                     for f in self.range_filters]
        bound = crosswind_scale_bound(self.params.leader_separation, self.params.depth)
        return {
            'common_mode_error': float(self._errors[0]),
            'differential_mode_error': float(self._errors[1]),
            'range_a': estimates[0][0], 'range_b': estimates[1][0],
            'range_rate_a': estimates[0][1], 'range_rate_b': estimates[1][1],
            'desired_range': float(self._desired),
            'formation_heading': float(self._formation_heading),
            'commanded_speed': self._command.speed,
            'commanded_heading': self._command.heading,
            'commanded_depth': self._command.depth,
            'outliers_rejected': self.outliers_rejected,
            'ranges_received': self.ranges_received,
            'replies_missing': self.scheduler.replies_missing,
            'max_filtered_odour': self.odour_filter.value(self._t)
            if math.isfinite(self._t) else math.nan,
            # not in FollowerStatus: (24.16) check when the follower does not rescale d
            'crosswind_scale_bound_violated': (not self.params.scale_adjustment
                                               and self.crosswind_scale >= bound),
        }


#: the follower node's parameters beyond FollowerParams: name -> (unit, description)
NODE_PARAMETER_DOCS: Dict[str, tuple] = {
    'robot_id': ('-', "this vehicle's id (source_id of the requests); '' = namespace"),
    'control_period': ('s', 'period of the control loop, TDMA polling and status'),
    'odour_source': ('-', "'salinity' (freshness S_max - S, 24.1), 'odour' or 'none'"),
    'salinity_bound': ('ppt', 'S_max of (24.1)'),
}
NODE_DEFAULTS: Dict[str, Any] = {'robot_id': '', 'control_period': 0.1,
                                 'odour_source': 'salinity', 'salinity_bound': 50.0}

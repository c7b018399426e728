"""Leaders for the Part III missions: lawnmower path following with along-path coordination.

The thesis's leaders "describe a predefined lawn mowing (scanning) manoeuvre over a 600 s time
span, at an average speed v_f = 0.5 m/s ... the centre path extends for approximately 300 m,
with turns of radius r = 20 m" (12.1), move "at a distance d from each other" with "the total
velocity vector of each leading vehicle ... always perpendicular to the line segment that
joins them" (11.1), and in the trials run coordinated path following ([29], 12.3).

Interpretation ("approximately 300 m" could also be taken per leg): 600 s at 0.5 m/s is
300 m in total, so the default path is three legs of 60 m joined by two semicircular turns of
radius 20 m (3 x 60 + 2 x 20 pi = 305.7 m), the "three-legged lawn mowing manoeuvre" of 12.3.
``leg_length`` changes it.

Each leader follows the centre path shifted by ``lateral_offset`` along its left normal
(leader A, on the right, at -d/2; leader B at +d/2) and ``along_offset`` along the path (used
for the in-line leaders of chapter 13). Guidance is line-of-sight on the offset path. Along-path
coordination keeps both leaders on the same centre-path parameter: the coordination state is
gamma_i = s_i - along_offset_i, exchanged over the radio, and the speed is

    v_i = v_f (1 - o_i kappa(s_i)) - k_coord tanh(gamma_i - gamma_j)

so in a turn the inner leader slows and the outer one speeds up, keeping their baseline
perpendicular to the motion (the farol CPF uses the same tanh synchronisation term).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from plume_common import payload as payload_codec
from plume_common.angles import wrap_angle


@dataclass(frozen=True)
class _Segment:
    s0: float            # arc length at the segment start (m)
    length: float        # m
    start: np.ndarray    # start point (m)
    heading0: float      # tangent heading at the start (rad)
    curvature: float     # 1/m, + left turn, 0 line


class LawnmowerPath:
    """Centre path of a lawnmower manoeuvre: straight legs joined by semicircles.

    Parameters
    ----------
    start : sequence of 2 floats
        Start point (m, map frame).
    heading : float
        Heading of the first leg (rad).
    leg_length : float
        Length of each straight leg (m).
    legs : int
        Number of legs (>= 1).
    turn_radius : float
        Radius of the turns (m).
    first_turn : str
        ``'left'`` or ``'right'``; turns then alternate.
    """

    def __init__(self, start: Sequence[float] = (0.0, 0.0), heading: float = math.pi,
                 leg_length: float = 60.0, legs: int = 3, turn_radius: float = 20.0,
                 first_turn: str = 'left') -> None:
        if leg_length <= 0.0:
            raise ValueError('leg_length: must be > 0 m')
        if not isinstance(legs, int) or legs < 1:
            raise ValueError('legs: must be an int >= 1')
        if turn_radius <= 0.0:
            raise ValueError('turn_radius: must be > 0 m')
        if first_turn not in ('left', 'right'):
            raise ValueError("first_turn: must be 'left' or 'right'")
        self.turn_radius = turn_radius
        self.segments: List[_Segment] = []
        point = np.asarray(start, dtype=float)[:2].copy()
        psi, s = float(heading), 0.0
        sign = 1.0 if first_turn == 'left' else -1.0
        for k in range(legs):
            self.segments.append(_Segment(s, leg_length, point.copy(), psi, 0.0))
            point = point + leg_length * np.array([math.cos(psi), math.sin(psi)])
            s += leg_length
            if k == legs - 1:
                break
            arc = math.pi * turn_radius
            kappa = sign / turn_radius
            self.segments.append(_Segment(s, arc, point.copy(), psi, kappa))
            point, psi = self._arc_end(point, psi, kappa, arc)
            s += arc
            sign = -sign
        self.length = s

    @staticmethod
    def _arc_end(point: np.ndarray, psi: float, kappa: float, ds: float
                 ) -> Tuple[np.ndarray, float]:
        radius = 1.0 / kappa
        centre = point + radius * np.array([-math.sin(psi), math.cos(psi)])
        psi_end = psi + kappa * ds
        end = centre + radius * np.array([math.sin(psi_end), -math.cos(psi_end)])
        return end, psi_end

    def _segment(self, s: float) -> _Segment:
        for seg in reversed(self.segments):
            if s >= seg.s0:
                return seg
        return self.segments[0]

    def pose(self, s: float) -> Tuple[np.ndarray, float, float]:
        """Return (point (m), tangent heading (rad), curvature (1/m)) at arc length ``s``.

        Beyond the ends the path continues straight along the end tangents.
        """
        seg = self._segment(s)     # first segment for s < 0, last for s > length
        ds = s - seg.s0
        if seg.curvature == 0.0:   # legs, including the straight extensions at both ends
            point = seg.start + ds * np.array([math.cos(seg.heading0), math.sin(seg.heading0)])
            return point, wrap_angle(seg.heading0), 0.0
        point, psi = self._arc_end(seg.start, seg.heading0, seg.curvature, ds)
        return point, wrap_angle(psi), seg.curvature

    def in_turn(self, s: float) -> bool:
        """Return True if ``s`` (m) lies on a turn."""
        return 0.0 <= s <= self.length and self._segment(s).curvature != 0.0

    def project(self, point: Sequence[float], s_hint: float, back: float = 10.0,
                ahead: float = 30.0) -> float:
        """Return the arc length of the path point nearest ``point`` within a window.

        The search is restricted to [s_hint - back, s_hint + ahead] so that a vehicle never
        jumps to the neighbouring leg. Each segment is projected analytically (lines: dot
        product; arcs: polar angle about the turn centre); the straight extensions before
        the start and after the end count as parts of the first and last legs.
        """
        p = np.asarray(point, dtype=float)[:2]
        lo, hi = s_hint - back, s_hint + ahead
        best_s, best_d = min(max(s_hint, lo), hi), math.inf
        last = len(self.segments) - 1
        for k, seg in enumerate(self.segments):
            seg_lo = -math.inf if k == 0 else seg.s0
            seg_hi = math.inf if k == last else seg.s0 + seg.length
            if seg_hi < lo or seg_lo > hi:
                continue
            if seg.curvature == 0.0:
                tangent = np.array([math.cos(seg.heading0), math.sin(seg.heading0)])
                ds = float((p - seg.start) @ tangent)
            else:
                radius = 1.0 / seg.curvature
                normal = np.array([-math.sin(seg.heading0), math.cos(seg.heading0)])
                w = p - (seg.start + radius * normal)
                sign = 1.0 if radius > 0 else -1.0
                psi = math.atan2(sign * w[0], -sign * w[1])
                sweep = ((psi - seg.heading0) * sign) % (2.0 * math.pi)
                if sweep > seg.length / abs(radius):        # beyond the arc: nearest end
                    sweep = 0.0 if sweep > 0.5 * (2.0 * math.pi + seg.length / abs(radius)) \
                        else seg.length / abs(radius)
                ds = sweep * abs(radius)
            s = min(max(seg.s0 + ds, seg_lo, lo), seg_hi, hi)
            distance = float(np.sum((self.pose(s)[0] - p) ** 2))
            if distance < best_d:
                best_s, best_d = s, distance
        return best_s


@dataclass
class LeaderParams:
    """Leader path-following parameters (SI units).

    Attributes
    ----------
    lateral_offset : float
        Offset o along the centre path's left normal (m); -d/2 for leader A, +d/2 for B.
    along_offset : float
        Offset along the path (m); 0 side by side, -L for the rear leader in line.
    speed : float
        v_f, nominal centre-path speed (m/s).
    lookahead : float
        Line-of-sight lookahead distance (m).
    coordination_gain : float
        k_coord (m/s) of the tanh synchronisation term.
    speed_max : float
        Speed saturation (m/s).
    address : int
        Payload address (0 = A, 1 = B) used in ranging replies.
    """

    lateral_offset: float = -6.5
    along_offset: float = 0.0
    speed: float = 0.5
    lookahead: float = 6.0
    coordination_gain: float = 0.2
    speed_max: float = 1.0
    address: int = 0

    def __post_init__(self) -> None:
        """Validate the fields; raise ValueError naming the bad one."""
        for name in ('speed', 'lookahead', 'speed_max'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'{name}: must be > 0')
        if self.coordination_gain < 0.0:
            raise ValueError('coordination_gain: must be >= 0')
        if self.address not in range(payload_codec.ADDRESS_MAX + 1):
            raise ValueError(f'address: must be 0..{payload_codec.ADDRESS_MAX}')


class LeaderCore:
    """One lawnmower leader; ROS-free.

    Parameters
    ----------
    path : LawnmowerPath
        The shared centre path.
    params : LeaderParams
        This leader's offsets and gains.
    """

    def __init__(self, path: LawnmowerPath, params: LeaderParams) -> None:
        self.path = path
        self.params = params
        self.s = params.along_offset    # projection of the vehicle on the centre path (m)
        self.cross_track_error = 0.0

    def start_pose(self) -> Tuple[float, float, float]:
        """Return (x, y, yaw) where this leader should start (m, rad)."""
        point, psi, _ = self.path.pose(self.params.along_offset)
        normal = np.array([-math.sin(psi), math.cos(psi)])
        x, y = point + self.params.lateral_offset * normal
        return float(x), float(y), psi

    @property
    def coordination_state(self) -> float:
        """Return gamma = s - along_offset (m), the value exchanged with the other leader."""
        return self.s - self.params.along_offset

    def step(self, position: Sequence[float], partner_state: Optional[float] = None
             ) -> Tuple[float, float]:
        """Return (speed (m/s), heading (rad)) for a leader at ``position`` (m).

        Parameters
        ----------
        position : sequence
            Own (x, y) in the map frame, e.g. from GPS.
        partner_state : float, optional
            The other leader's coordination state gamma (m); None runs uncoordinated.
        """
        p = self.params
        point = np.asarray(position, dtype=float)[:2]
        self.s = self.path.project(point, self.s)
        centre, psi, kappa = self.path.pose(self.s)
        normal = np.array([-math.sin(psi), math.cos(psi)])
        self.cross_track_error = float((point - centre) @ normal - p.lateral_offset)
        # line-of-sight guidance onto the offset path
        heading = wrap_angle(psi + math.atan2(-self.cross_track_error, p.lookahead))
        # offset path runs (1 - o kappa) times as fast as the centre path
        speed = p.speed * (1.0 - p.lateral_offset * kappa)
        if partner_state is not None:
            speed -= p.coordination_gain * math.tanh(self.coordination_state - partner_state)
        return min(p.speed_max, max(0.0, speed)), heading

    def reply_payload(self, heading: float, crosswind_scale: Optional[float] = None,
                      vertical_scale: Optional[float] = None) -> bytes:
        """Return the 4-byte ranging reply carrying ``heading`` (rad), 11.2.3."""
        return payload_codec.encode_reply(self.params.address, heading, crosswind_scale,
                                          vertical_scale)


#: name -> (default, unit, description)
LEADER_PARAMETERS = {
    'robot_id': ('', '-', "this vehicle's id; '' = namespace"),
    'partner_id': ('', '-', 'id of the other leader (its FormationShare is used)'),
    'leader_index': (0, '-', '0 = leader A (right / front), 1 = leader B (left / back)'),
    'arrangement': ('side_by_side', '-', "'side_by_side' (11.1) or 'in_line' (13)"),
    'leader_separation': (13.0, 'm', 'd between the leaders'),
    'speed': (0.5, 'm/s', 'v_f, nominal centre-path speed'),
    'path_start_x': (300.0, 'm', 'lawnmower centre-path start, map x'),
    'path_start_y': (160.0, 'm', 'lawnmower centre-path start, map y'),
    'path_heading': (math.pi, 'rad', 'heading of the first leg'),
    'leg_length': (60.0, 'm', 'length of each straight leg'),
    'legs': (3, '-', 'number of legs'),
    'turn_radius': (20.0, 'm', 'radius of the turns'),
    'first_turn': ('left', '-', "'left' or 'right'"),
    'lookahead': (6.0, 'm', 'line-of-sight lookahead distance'),
    'coordination_gain': (0.2, 'm/s', 'k_coord of the tanh along-path synchronisation'),
    'speed_max': (1.0, 'm/s', 'speed saturation'),
    'control_period': (0.1, 's', 'control loop period'),
}


def leader_from_parameters(values: Mapping[str, Any]
                           ) -> Tuple['LeaderCore', 'LeaderCore', str, float]:
    """Build a leader from its node's parameter values (:data:`LEADER_PARAMETERS` names).

    The leader node and the headless runner both build their leader here.

    Returns
    -------
    tuple
        ``(core, partner, partner_id, control_period)``: this leader, a model of the partner
        leader on the same path (its coordination state is projected from the partner's
        shared position), the partner's id and the control period (s).

    Raises
    ------
    ValueError
        Naming the parameter when a value is out of range.
    """
    merged = {name: default for name, (default, _, _) in LEADER_PARAMETERS.items()}
    merged.update({k: v for k, v in values.items() if k in merged})
    index = int(merged['leader_index'])
    if index not in (0, 1):
        raise ValueError(f'leader_index: must be 0 or 1, got {index}')
    d = float(merged['leader_separation'])
    if not d > 0.0:
        raise ValueError('leader_separation: must be > 0 m')
    arrangement = merged['arrangement']
    if arrangement == 'side_by_side':
        offsets = [(-0.5 * d, 0.0), (0.5 * d, 0.0)]
    elif arrangement == 'in_line':
        offsets = [(0.0, 0.0), (0.0, -d)]
    else:
        raise ValueError(f"arrangement: must be 'side_by_side' or 'in_line', got "
                         f'{arrangement!r}')
    period = float(merged['control_period'])
    if not period > 0.0:
        raise ValueError('control_period: must be > 0 s')
    path = LawnmowerPath((float(merged['path_start_x']), float(merged['path_start_y'])),
                         float(merged['path_heading']), float(merged['leg_length']),
                         int(merged['legs']), float(merged['turn_radius']),
                         merged['first_turn'])
    core = LeaderCore(path, LeaderParams(
        lateral_offset=offsets[index][0], along_offset=offsets[index][1],
        speed=float(merged['speed']), lookahead=float(merged['lookahead']),
        coordination_gain=float(merged['coordination_gain']),
        speed_max=float(merged['speed_max']), address=index))
    partner = LeaderCore(path, LeaderParams(lateral_offset=offsets[1 - index][0],
                                            along_offset=offsets[1 - index][1]))
    return core, partner, str(merged['partner_id']), period

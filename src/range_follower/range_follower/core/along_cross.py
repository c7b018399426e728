"""Along-track/cross-track follower beside two in-line leaders (thesis 13, 13.1-13.4).

The MORPH formation: two leaders travel in line (A ahead, B a distance L behind it on the same
track) and the follower keeps a station p_d on one side. The thesis refers to [22] for how p is
obtained; here it is trilaterated from the two ranges (design choice, written down):

In the leaders' frame (origin at A, x along psi_f, y to the left) with B at (-L, 0) and the
follower at (a, c)::

    z_A^2 = a^2 + c^2,  z_B^2 = (a + L)^2 + c^2
    a = (z_B^2 - z_A^2 - L^2) / (2 L),  c = side * sqrt(z_A^2 - a^2)

where ``side`` = -1 (right, as in Fig 13.1) or +1 (left) resolves the mirror ambiguity (the
same symmetry limitation as in 11.1). The epsilon axis points along psi_f + pi and the delta
axis 90 deg anticlockwise of it (i.e. to the right), so p_eps = -(a - a_d) and
p_delta = -(c - c_d).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

from plume_common.angles import wrap_angle

from range_follower.core.laws import sat


def trilaterate_inline(range_front: float, range_back: float, leader_separation: float,
                       side: int) -> Tuple[float, float]:
    """Return the follower position (a, c) (m) in the in-line leaders' frame.

    Parameters
    ----------
    range_front, range_back : float
        Ranges to the front leader A and the back leader B (m).
    leader_separation : float
        L, distance from A back to B along the track (m).
    side : int
        -1 for a follower on the right, +1 on the left.
    """
    along = (range_back ** 2 - range_front ** 2 - leader_separation ** 2) / (
        2.0 * leader_separation)
    cross = side * math.sqrt(max(0.0, range_front ** 2 - along ** 2))
    return along, cross


@dataclass
class AlongCrossTrackController:
    """Saturated PI laws on the along- and cross-track errors (13.3)-(13.4).

    Parameters
    ----------
    kp_speed, ki_speed : float
        K_p^s (1/s) and K_i^s (1/s^2) of (13.3).
    kp_heading, ki_heading : float
        K_p^h (rad/m) and K_i^h (rad/(m s)) of (13.4).
    nominal_speed : float
        v_nom (m/s), optional feed-forward close to the leader speed.
    speed_min, speed_max : float
        Saturation of (13.3) (m/s).
    heading_correction_limit : float
        Saturation of the PI term of (13.4) (rad); < pi/2 so that the vehicle never moves
        opposite to the leaders.
    """

    kp_speed: float
    ki_speed: float
    kp_heading: float
    ki_heading: float
    nominal_speed: float = 0.0
    speed_min: float = 0.0
    speed_max: float = 1.0
    heading_correction_limit: float = math.pi / 3.0

    def __post_init__(self) -> None:
        """Zero the two integrals."""
        self.along_integral = 0.0   # int p_eps dtau (m s)
        self.cross_integral = 0.0   # int p_delta dtau (m s)

    def step(self, along_track_error: float, cross_track_error: float,
             formation_heading: float, dt: float) -> Tuple[float, float]:
        """Advance by ``dt`` (s) and return (speed (m/s), heading (rad)).

        Parameters
        ----------
        along_track_error : float
            p_eps (m), positive when the follower is behind p_d.
        cross_track_error : float
            p_delta (m), positive when the follower is to the right of p_d.
        formation_heading : float
            psi_f_hat (rad).
        dt : float
            Time step (s).
        """
        along_integral = self.along_integral + along_track_error * dt
        # (13.3) v = sat(K_p^s p_eps + K_i^s int p_eps + v_nom)
        raw_speed = (self.kp_speed * along_track_error + self.ki_speed * along_integral
                     + self.nominal_speed)
        speed = min(self.speed_max, max(self.speed_min, raw_speed))
        if speed == raw_speed or (raw_speed > self.speed_max) != (along_track_error > 0.0):
            self.along_integral = along_integral     # conditional-integration anti-windup
        cross_integral = self.cross_integral + cross_track_error * dt
        raw_correction = self.kp_heading * cross_track_error + self.ki_heading * cross_integral
        # (13.4) psi = psi_f_hat + sat(K_p^h p_delta + K_i^h int p_delta)
        correction = sat(raw_correction, self.heading_correction_limit)
        if correction == raw_correction or (raw_correction > 0.0) != (cross_track_error > 0.0):
            self.cross_integral = cross_integral
        return speed, wrap_angle(formation_heading + correction)


def along_cross_errors(range_front: float, range_back: float, leader_separation: float,
                       side: int, desired_along: float, desired_cross: float
                       ) -> Tuple[float, float]:
    """Return (p_eps, p_delta) (m) from the two ranges, see the module docstring.

    Parameters
    ----------
    range_front, range_back : float
        Ranges to the front and back leaders (m).
    leader_separation : float
        L (m).
    side : int
        -1 right, +1 left.
    desired_along, desired_cross : float
        p_d = (a_d, c_d) in the leaders' frame (m), e.g. (-L/2, -10) for 10 m to the right
        of the midpoint.
    """
    along, cross = trilaterate_inline(range_front, range_back, leader_separation, side)
    return -(along - desired_along), -(cross - desired_cross)

"""Range-only formation control laws of thesis chapter 11.1 (11.1-11.20, 11.37-11.38).

Leader naming. The thesis numbers the follower 1 and the leaders 2 and 3. From (11.6)-(11.7)
at the equilateral point, alpha_2 = psi_f - pi/6 and alpha_3 = psi_f + pi/6: leader 2 is on the
follower's **right** and leader 3 on its **left** when looking along the formation heading.
The code calls them leader A (= 2, right) and leader B (= 3, left), so delta = z_B - z_A > 0
means "closer to A, steer left towards B", which is what (11.20) does with a positive gain.

All functions are pure; angles in rad, distances in m, speeds in m/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np
from plume_common.angles import wrap_angle


def sat(value: float, limit: float = 1.0) -> float:
    """Saturate ``value`` to [-limit, limit]."""
    return max(-limit, min(limit, value))


def common_mode_error(range_a: float, range_b: float, desired_range: float) -> float:
    """Return epsilon (m), the common-mode range error.

    # (11.1) epsilon = (z_2 + z_3)/2 - d
    """
    return 0.5 * (range_a + range_b) - desired_range


def differential_mode_error(range_a: float, range_b: float) -> float:
    """Return delta (m), the differential-mode range error, z_B - z_A.

    # (11.2) delta = e_3 - e_2 = z_3 - z_2
    """
    return range_b - range_a


def interior_angles(range_a: float, range_b: float, leader_separation: float
                    ) -> Tuple[float, float]:
    """Return the triangle's interior angles (theta_2, theta_3) at the leaders (rad).

    The arccos arguments are clipped to [-1, 1] so that ranges that violate the triangle
    inequality (noise, a collapsed formation) give the nearest degenerate triangle instead of
    NaN.

    Parameters
    ----------
    range_a, range_b : float
        Ranges z_2 (leader A) and z_3 (leader B), m.
    leader_separation : float
        Distance d between the leaders, m.
    """
    d = leader_separation
    # (11.8) theta_2 = arccos((z_2^2 + d^2 - z_3^2) / (2 d z_2))
    theta_a = math.acos(sat((range_a ** 2 + d ** 2 - range_b ** 2) / (2.0 * d * range_a)))
    # (11.9) theta_3 = arccos((z_3^2 + d^2 - z_2^2) / (2 d z_3))
    theta_b = math.acos(sat((range_b ** 2 + d ** 2 - range_a ** 2) / (2.0 * d * range_b)))
    return theta_a, theta_b


def beta_phi(theta_a: float, theta_b: float) -> Tuple[float, float]:
    """Return (beta, varphi) of the simplified error dynamics (rad).

    # (11.12) beta = (theta_2 + theta_3)/2 - pi/2
    # (11.13) varphi = (theta_2 - theta_3)/2
    """
    return 0.5 * (theta_a + theta_b) - 0.5 * math.pi, 0.5 * (theta_a - theta_b)


def speed_loop_eigenvalues(kp_speed: float, ki_speed: float,
                           beta: float = -math.pi / 6.0) -> np.ndarray:
    """Eigenvalues (1/s) of the linearised speed loop (11.16) at ``beta``, by (11.17)-(11.18).

    Returns a complex array ``[lambda_1, lambda_2]``.
    """
    c = math.cos(beta)
    root = np.sqrt(complex(c * (-4.0 * ki_speed + kp_speed ** 2 * c)))
    # (11.17) and (11.18)
    return np.array([0.5 * (-kp_speed * c - root), 0.5 * (-kp_speed * c + root)])


def speed_loop_real_eigenvalue_bound(kp_speed: float) -> float:
    """Largest K_i^s for which (11.17)-(11.18) are real and negative at beta* = -pi/6.

    Deviation: the thesis prints the bound of Theorem 1 as K_i < sqrt(3)/8 K_p. Solving
    cos(beta*)(-4 K_i + K_p^2 cos(beta*)) >= 0 with cos(beta*) = sqrt(3)/2 gives
    K_i <= sqrt(3)/8 K_p^2 (the square is missing in the print; both agree at K_p = 1, and
    both thesis gain sets, (1, 0.1) and (0.2, 0.005), satisfy the squared form). For any
    K_p, K_i > 0 the eigenvalues have negative real parts (trace < 0, determinant > 0); the
    bound separates real (non-oscillating) from complex eigenvalues.
    """
    return math.sqrt(3.0) / 8.0 * kp_speed ** 2


@dataclass
class PISpeedController:
    """PI speed law on the common-mode error with output saturation (11.15).

    Parameters
    ----------
    kp_speed : float
        K_p^s, proportional gain (1/s).
    ki_speed : float
        K_i^s, integral gain (1/s^2).
    speed_min, speed_max : float
        Output saturation (m/s). Deviation: the thesis law is unsaturated; a real vehicle
        cannot reverse or exceed its top speed, so the output is clipped and the integral is
        frozen while clipping would be deepened (conditional-integration anti-windup).
    integral_initial : float
        Initial integral state xi (m/s), the initial guess of the leader speed v_f.
    """

    kp_speed: float
    ki_speed: float
    speed_min: float = 0.0
    speed_max: float = 1.0
    integral_initial: float = 0.0

    def __post_init__(self) -> None:
        """Initialise the integral state."""
        self.integral = float(self.integral_initial)   # xi = K_i^s * int(epsilon)

    def step(self, common_mode_error: float, dt: float) -> float:
        """Advance the law by ``dt`` (s) with error epsilon (m); return the speed (m/s)."""
        proportional = self.kp_speed * common_mode_error
        candidate = self.integral + self.ki_speed * common_mode_error * dt
        # (11.15) v = K_p^s epsilon + K_i^s int_0^t epsilon dtau
        unsaturated = proportional + candidate
        saturated = min(self.speed_max, max(self.speed_min, unsaturated))
        winding_up = ((unsaturated > self.speed_max and common_mode_error > 0.0) or
                      (unsaturated < self.speed_min and common_mode_error < 0.0))
        if not winding_up:
            self.integral = candidate
        return saturated

    @property
    def leader_speed_estimate(self) -> float:
        """Return xi (m/s): in steady state the integral converges to v_f (Theorem 1 proof)."""
        return self.integral


def heading_law(formation_heading: float, differential_mode_error: float,
                kp_heading: float, gamma_limit: float = 0.5 * math.pi) -> float:
    """Return the heading reference (rad) from delta.

    # (11.20) psi = psi_f_hat + gamma(K_p^h delta), gamma(y) = pi/2 sat(y)

    ``gamma_limit`` is the pi/2 of gamma; it is a parameter so that slow vehicles can use a
    smaller correction (pi/2 is the thesis value).
    """
    gamma = gamma_limit * sat(kp_heading * differential_mode_error)
    return wrap_angle(formation_heading + gamma)


def circular_mean(angles: Sequence[float], weights: Optional[Sequence[float]] = None) -> float:
    """Return the circular mean of ``angles`` (rad), in (-pi, pi]."""
    a = np.asarray(angles, dtype=float)
    w = np.ones_like(a) if weights is None else np.asarray(weights, dtype=float)
    return wrap_angle(math.atan2(float(np.sum(w * np.sin(a))), float(np.sum(w * np.cos(a)))))


def formation_heading_from_range_rates(
        range_a: float, range_b: float, range_rate_a: float, range_rate_b: float,
        leader_separation: float, leader_speed_estimate: float, own_speed: float,
        own_heading: float) -> float:
    """Estimate psi_f (rad) from ranges and range rates, nothing piggybacked (11.37-11.38).

    Parameters
    ----------
    range_a, range_b : float
        z_2, z_3 (m).
    range_rate_a, range_rate_b : float
        dz_2/dt, dz_3/dt (m/s), e.g. from the range Kalman filters.
    leader_separation : float
        d (m).
    leader_speed_estimate : float
        xi (m/s), the speed law's integral state.
    own_speed : float
        v (m/s), follower speed; must be > 0.
    own_heading : float
        psi (rad), follower heading.

    Returns
    -------
    float
        The circular mean of the two estimates; arcsin arguments are clipped to [-1, 1].
    """
    if own_speed <= 0.0:
        raise ValueError('own_speed: must be > 0 to invert (11.37)-(11.38)')
    theta_a, theta_b = interior_angles(range_a, range_b, leader_separation)
    ratio = leader_speed_estimate / own_speed
    # (11.37) psi_f^2 = arcsin(xi/v sin(theta_2) - dz_2/v) - theta_2 + psi
    psi_a = math.asin(sat(ratio * math.sin(theta_a) - range_rate_a / own_speed)) \
        - theta_a + own_heading
    # (11.38) psi_f^3 = arcsin(-xi/v sin(theta_3) + dz_3/v) + theta_3 + psi
    psi_b = math.asin(sat(-ratio * math.sin(theta_b) + range_rate_b / own_speed)) \
        + theta_b + own_heading
    return circular_mean([psi_a, psi_b])

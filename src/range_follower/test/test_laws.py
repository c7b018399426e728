"""Chapter 11.1 laws against hand-computed values, and Theorem 1 as a property test."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from range_follower.core import laws


def test_common_and_differential_mode_errors_by_hand():
    # z_2 = 12, z_3 = 15, d = 13: epsilon = 13.5 - 13 = 0.5, delta = 15 - 12 = 3
    assert laws.common_mode_error(12.0, 15.0, 13.0) == pytest.approx(0.5)
    assert laws.differential_mode_error(12.0, 15.0) == pytest.approx(3.0)


def test_interior_angles_equilateral_and_right_triangle():
    theta_a, theta_b = laws.interior_angles(13.0, 13.0, 13.0)
    assert theta_a == pytest.approx(math.pi / 3) and theta_b == pytest.approx(math.pi / 3)
    # 3-4-5 triangle: d = 3 between leaders, z_2 = 4, z_3 = 5 -> right angle at leader 2
    theta_a, theta_b = laws.interior_angles(4.0, 5.0, 3.0)
    assert theta_a == pytest.approx(math.pi / 2)
    assert theta_b == pytest.approx(math.acos(3.0 / 5.0))
    beta, phi = laws.beta_phi(theta_a, theta_b)
    assert beta == pytest.approx(0.5 * (math.pi / 2 + math.acos(0.6)) - math.pi / 2)
    assert phi == pytest.approx(0.5 * (math.pi / 2 - math.acos(0.6)))


def test_interior_angles_degenerate_triangle_is_finite():
    theta_a, theta_b = laws.interior_angles(1.0, 20.0, 13.0)   # violates z_3 <= z_2 + d
    assert math.isfinite(theta_a) and math.isfinite(theta_b)
    assert theta_a == pytest.approx(math.pi)


def test_proposition_1_sign_of_varphi_matches_delta():
    # sin(varphi) delta > 0 whenever z_2 + z_3 > d (Proposition 1)
    for z_a, z_b in [(10.0, 14.0), (14.0, 10.0), (20.0, 21.0)]:
        theta_a, theta_b = laws.interior_angles(z_a, z_b, 13.0)
        _, phi = laws.beta_phi(theta_a, theta_b)
        assert math.sin(phi) * laws.differential_mode_error(z_a, z_b) > 0


def test_pi_speed_law_by_hand():
    law = laws.PISpeedController(kp_speed=1.0, ki_speed=0.1, speed_min=0.0, speed_max=2.0)
    # epsilon = 0.5 for 2 s in steps of 1 s: xi = 0.05, 0.10
    assert law.step(0.5, 1.0) == pytest.approx(0.5 + 0.05)
    assert law.step(0.5, 1.0) == pytest.approx(0.5 + 0.10)
    assert law.leader_speed_estimate == pytest.approx(0.10)


def test_pi_speed_law_saturates_and_does_not_wind_up():
    law = laws.PISpeedController(kp_speed=1.0, ki_speed=0.1, speed_min=0.0, speed_max=1.0)
    for _ in range(100):
        assert law.step(5.0, 1.0) == 1.0            # saturated at the top
    assert law.integral == pytest.approx(0.0)        # frozen: 0.1*5 would already saturate
    assert law.step(-5.0, 1.0) == 0.0               # saturated at the bottom
    assert law.integral == pytest.approx(0.0)
    law.integral = 0.4
    assert law.step(0.1, 1.0) == pytest.approx(0.1 + 0.41)   # back in the linear range


def test_heading_law_gamma_saturation_and_sign():
    # delta > 0: closer to leader A (right), steer left (heading increases)
    assert laws.heading_law(0.0, 0.5, kp_heading=1.0) == pytest.approx(0.25 * math.pi)
    assert laws.heading_law(0.0, 10.0, kp_heading=1.0) == pytest.approx(0.5 * math.pi)
    assert laws.heading_law(0.0, -10.0, kp_heading=1.0) == pytest.approx(-0.5 * math.pi)
    # wraps across +-pi
    assert laws.heading_law(3.0, 0.5, kp_heading=1.0) == pytest.approx(
        3.0 + 0.25 * math.pi - 2 * math.pi)


def test_circular_mean_across_the_wrap():
    assert laws.circular_mean([math.pi - 0.1, -math.pi + 0.1]) == pytest.approx(math.pi)
    assert laws.circular_mean([0.1, -0.3]) == pytest.approx(-0.1, abs=1e-3)


def _follower_in_formation(psi_f, psi, v, v_f, d, along_offset, cross_offset):
    """Leaders A (right) and B (left) and the follower; return ranges and their rates."""
    forward = np.array([math.cos(psi_f), math.sin(psi_f)])
    left = np.array([-forward[1], forward[0]])
    x_a, x_b = -0.5 * d * left, 0.5 * d * left
    x = -along_offset * forward + cross_offset * left
    vel_l = v_f * forward
    vel = v * np.array([math.cos(psi), math.sin(psi)])
    z = [np.linalg.norm(x_i - x) for x_i in (x_a, x_b)]
    zdot = [float((x_i - x) @ (vel_l - vel)) / z_i for x_i, z_i in zip((x_a, x_b), z)]
    return z, zdot


@pytest.mark.parametrize('psi_f, psi, cross', [(0.3, 0.1, 0.0), (-2.0, -1.7, 1.5),
                                               (3.0, -3.1, -2.0)])
def test_formation_heading_from_exact_range_rates(psi_f, psi, cross):
    d, v_f, v = 13.0, 0.5, 0.6
    z, zdot = _follower_in_formation(psi_f, psi, v, v_f, d, math.sqrt(3) / 2 * d, cross)
    estimate = laws.formation_heading_from_range_rates(z[0], z[1], zdot[0], zdot[1], d,
                                                       v_f, v, psi)
    assert laws.wrap_angle(estimate - psi_f) == pytest.approx(0.0, abs=1e-9)


def test_formation_heading_needs_positive_speed():
    with pytest.raises(ValueError, match='own_speed'):
        laws.formation_heading_from_range_rates(13, 13, 0, 0, 13, 0.5, 0.0, 0.0)


def test_eigenvalue_formula_matches_state_matrix():
    kp, ki, beta = 0.2, 0.005, -math.pi / 6
    c = math.cos(beta)
    a = np.array([[-kp * c, -c], [ki, 0.0]])           # (11.16)
    assert np.sort_complex(np.linalg.eigvals(a)) == pytest.approx(
        np.sort_complex(laws.speed_loop_eigenvalues(kp, ki, beta)))


@settings(max_examples=200, deadline=None)
@given(kp=st.floats(0.01, 10.0), fraction=st.floats(0.001, 0.999))
def test_theorem_1_gain_bound_gives_negative_real_eigenvalues(kp, fraction):
    ki = fraction * laws.speed_loop_real_eigenvalue_bound(kp)
    eig = laws.speed_loop_eigenvalues(kp, ki)
    assert np.all(np.abs(eig.imag) < 1e-12)
    assert np.all(eig.real < 0.0)


@settings(max_examples=100, deadline=None)
@given(kp=st.floats(0.01, 10.0), factor=st.floats(1.01, 100.0))
def test_above_the_bound_eigenvalues_are_complex_but_still_stable(kp, factor):
    ki = factor * laws.speed_loop_real_eigenvalue_bound(kp)
    eig = laws.speed_loop_eigenvalues(kp, ki)
    assert np.all(np.abs(eig.imag) > 0.0)
    assert np.all(eig.real < 0.0)


def test_thesis_gain_sets_satisfy_the_bound():
    assert 0.1 < laws.speed_loop_real_eigenvalue_bound(1.0)        # simplified, 12.1
    assert 0.005 < laws.speed_loop_real_eigenvalue_bound(0.2)      # full, 12.2


@settings(max_examples=25, deadline=None)
@given(kp=st.floats(0.2, 2.0), fraction=st.floats(0.2, 0.9), v_f=st.floats(0.1, 1.0),
       eps0=st.floats(-3.0, 3.0))
def test_implemented_speed_loop_matches_the_linear_solution(kp, fraction, v_f, eps0):
    """Close the implemented PI law around (11.14) at beta* and compare with the exact modes.

    From (eps0, v_tilde = 0): eps(t) = A exp(l1 t) + B exp(l2 t) with
    A = -l1 eps0 / (l2 - l1), B = l2 eps0 / (l2 - l1) (hand-solved from (11.16)).
    """
    ki = fraction * laws.speed_loop_real_eigenvalue_bound(kp)
    c = math.cos(-math.pi / 6)
    law = laws.PISpeedController(kp, ki, speed_min=-100.0, speed_max=100.0,
                                 integral_initial=v_f)
    l1, l2 = sorted(laws.speed_loop_eigenvalues(kp, ki).real)
    horizon = 2.0 / -l2
    dt = 0.005
    eps = eps0
    steps = int(round(horizon / dt))
    for _ in range(steps):
        v = law.step(eps, dt)
        eps += c * (v_f - v) * dt       # (11.14)
    t = steps * dt
    a, b = -l1 * eps0 / (l2 - l1), l2 * eps0 / (l2 - l1)
    exact = a * math.exp(l1 * t) + b * math.exp(l2 * t)
    assert eps == pytest.approx(exact, rel=0.03, abs=0.01 * abs(eps0) + 1e-9)
    assert abs(eps) < abs(eps0) + 1e-12 or eps0 == 0.0

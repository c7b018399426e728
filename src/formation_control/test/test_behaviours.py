"""Each control law of Part IV / 24.2 against hand-computed values."""

import math

import numpy as np
import pytest

from formation_control.core import behaviours as bh


def test_wrap_angle_range():
    assert bh.wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    assert bh.wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert bh.wrap_angle(-3 * math.pi / 2) == pytest.approx(math.pi / 2)


def test_dynamic_bias_rotates_and_scales():
    # (17.6): theta = 90 deg, s_uw = 2, s_cw = 0.5, p_j - p_i = (1, 1)
    # diag -> (2, 0.5); R(90) (2, 0.5) = (-0.5, 2)
    beta = bh.dynamic_bias(math.pi / 2, np.array([1.0, 1.0]), 2.0, 0.5)
    np.testing.assert_allclose(beta, [-0.5, 2.0], atol=1e-12)
    # (20.4): vertical component scaled by s_v and untouched by R_z
    beta3 = bh.dynamic_bias(0.0, np.array([0.0, 0.0, 1.0]), 1.0, 1.0, 0.3)
    np.testing.assert_allclose(beta3, [0.0, 0.0, 0.3])


def test_laplacian_feedback_sum():
    # (17.5) with two neighbours: (1,0)-(0.5,0) + (0,2)-(0,1) = (0.5, 1)
    u_f = bh.laplacian_feedback([np.array([1.0, 0.0]), np.array([0.0, 2.0])],
                                [np.array([0.5, 0.0]), np.array([0.0, 1.0])])
    np.testing.assert_allclose(u_f, [0.5, 1.0])
    np.testing.assert_allclose(bh.laplacian_feedback([], [], 3), np.zeros(3))


def test_upwind_urge():
    np.testing.assert_allclose(bh.upwind_urge(math.pi / 2), [0.0, 1.0], atol=1e-12)  # (17.8)
    np.testing.assert_allclose(bh.upwind_urge(0.0, 3), [1.0, 0.0, 0.0])  # (20.1)
    # (24.9): |w| = 0.05, k_w = 0.5 -> 1 + 0.1
    np.testing.assert_allclose(bh.upwind_urge(0.0, 2, 0.05, 0.5), [1.1, 0.0])


def test_logistic_centring_values():
    # (17.9): equal readings -> 0; c_l - c_r = k_l ln 3 -> -0.5 + 1/(1+1/3) = 0.25
    assert bh.centring_error(5.0, 5.0, 200.0) == pytest.approx(0.0)
    assert bh.centring_error(200 * math.log(3), 0.0, 200.0) == pytest.approx(0.25)
    assert bh.centring_error(0.0, 1e9, 200.0) == pytest.approx(-0.5)
    u_c = bh.centring_urge(0.0, 200 * math.log(3), 0.0, 200.0)
    np.testing.assert_allclose(u_c, [0.0, 0.25], atol=1e-12)
    with pytest.raises(ValueError, match='centring_gain'):
        bh.centring_error(1.0, 0.0, 0.0)


def test_aggregation_and_unicycle_saturation():
    u = bh.aggregate(np.array([1.0, 0.0]), np.array([0.0, 0.5]), np.array([0.2, -0.1]),
                     1.0, 2.0, 0.5)  # (17.10)
    np.testing.assert_allclose(u, [1.1, 0.95])
    v, w = bh.unicycle_command(u, 0.07, 0.5, 0.1, 0.4)  # (17.12)-(17.13)
    assert v == pytest.approx(0.077)
    assert w == pytest.approx(0.4)  # 0.475 saturated
    v, w = bh.unicycle_command(np.array([-1.0, -0.2]), 0.07, 0.5, 0.1, 0.4)
    assert v == 0.0 and w == pytest.approx(-0.1)


def test_speed_heading_command():
    speed, heading = bh.speed_heading_command(np.array([0.0, -0.6]), 1.0, 0.5)  # (24.12-13)
    assert speed == pytest.approx(0.5)
    assert heading == pytest.approx(-math.pi / 2)


def test_scaling_laws():
    # (17.7): 0.2 * (30 + 10) / (1 + 79) = 0.1
    assert bh.proportional_crosswind_scale(30.0, 79.0, 10.0, 0.2) == pytest.approx(0.1)
    # (17.14): 1 + 0.01 * ((30 + 10) - 20) * 0.5 = 1.1 ; bounds respected
    assert bh.integral_crosswind_scale(1.0, 30.0, 20.0, 10.0, 0.01, 0.5, 0.3, 3.0) == \
        pytest.approx(1.1)
    assert bh.integral_crosswind_scale(1.0, 0.0, 1e6, 0.0, 0.01, 0.5, 0.3, 3.0) == 0.3
    # (20.6): 0.2 + 0.001 * (0.66 * 100 - 50) * 2 = 0.232
    assert bh.integral_vertical_scale(0.2, 100.0, 50.0, 0.001, 2.0, 0.1, 0.5) == \
        pytest.approx(0.232)


def test_finding_scales():
    # (19.2) v_w = 1 > 0.3: 2.8 e^-1.3 - 0.07 + 1.1; (19.3) 8.3 e^-11.1 - 0.007 + 0.15
    s_uw, s_cw = bh.finding_scales(1.0)
    assert s_uw == pytest.approx(2.8 * math.exp(-1.3) + 1.03)
    assert s_cw == pytest.approx(8.3 * math.exp(-11.1) + 0.143)
    s_uw_low, _ = bh.finding_scales(0.2)  # (19.2) low-speed branch
    assert s_uw_low == pytest.approx(-9.6 * math.exp(-1.76) - 0.52 + 4.4)


def test_marine_bound_and_freshness():
    assert bh.marine_scale_bound(6.0, 10.0) == pytest.approx(1.6)  # 2 sqrt(1 - 0.36)
    with pytest.raises(ValueError):
        bh.marine_scale_bound(11.0, 10.0)
    assert bh.freshness(34.7, 50.0) == pytest.approx(15.3)  # (24.1)


def test_range_bearing_to_position():
    np.testing.assert_allclose(bh.range_bearing_to_position(2.0, math.pi / 2), [0.0, 2.0],
                               atol=1e-12)
    p = bh.range_bearing_to_position(2.0, 0.0, math.pi / 6, 3)
    np.testing.assert_allclose(p, [math.sqrt(3), 0.0, 1.0])


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4), st.floats(1e-3, 1e4))
def test_logistic_centring_is_bounded_and_antisymmetric(c_l, c_r, k_l):
    value = bh.centring_error(c_l, c_r, k_l)
    assert -0.5 <= value <= 0.5
    assert value == pytest.approx(-bh.centring_error(c_r, c_l, k_l), abs=1e-12)
    assert (value > 0) == (c_l - c_r > 1e-9 * k_l) or abs(value) < 1e-9


@settings(max_examples=200, deadline=None)
@given(st.floats(-50.0, 50.0))
def test_wrap_angle_preserves_direction(angle):
    wrapped = bh.wrap_angle(angle)
    assert -math.pi < wrapped <= math.pi
    assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-9)
    assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-9)

"""Wind Kalman filter with odometry (17.1-17.2) and the odour max filter."""

import math

import numpy as np
import pytest

from formation_control.core.filters import WindKalmanFilter


def test_kalman_first_reading_and_gain():
    kf = WindKalmanFilter(0.1, 0.0, 0.04)
    assert kf.update(0.3) == pytest.approx(0.3)
    # P = R = 0.04: gain 0.5, estimate halfway to 0.5 -> 0.4, variance 0.02
    assert kf.update(0.5) == pytest.approx(0.4)
    assert kf.variance == pytest.approx(0.02)


def test_kalman_odometry_turn_rotates_wind_clockwise():
    # robot turns CCW by (0.01 - (-0.01)) / 0.1 = 0.2 rad: the wind appears 0.2 rad further CW
    kf = WindKalmanFilter(0.1, 0.0, 0.04)
    kf.update(1.0)
    kf.predict(right_increment=0.01, left_increment=-0.01, dt=0.1)
    assert kf.estimate == pytest.approx(0.8)


def test_kalman_wraps_across_pi():
    kf = WindKalmanFilter(0.1, 0.0, 0.04)
    kf.update(math.pi - 0.1)
    est = kf.update(-math.pi + 0.1)  # +0.2 rad across the seam -> pi (or -pi)
    assert abs(abs(est) - math.pi) < 1e-9


def test_kalman_reduces_noise(rng):
    kf = WindKalmanFilter(0.1, 1e-4, 0.09)
    errors_raw, errors_kf = [], []
    for _ in range(400):
        z = 0.5 + rng.normal(0.0, 0.3)
        kf.predict(0.0, 0.0, 0.1)
        est = kf.update(z)
        errors_raw.append(z - 0.5)
        errors_kf.append(est - 0.5)
    assert np.std(errors_kf[100:]) < 0.3 * np.std(errors_raw[100:])

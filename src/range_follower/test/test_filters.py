"""Hybrid Kalman filters (11.39-11.41), circular heading filter, outlier gate (11.42-11.43)."""

import math

import numpy as np
import pytest

from range_follower.core.filters import (CircularKalmanFilter, GateDecision, OutlierGate,
                                         RangeKalmanFilter)


def test_range_filter_first_update_by_hand():
    kf = RangeKalmanFilter(measurement_sigma=0.2, process_noise_density=0.01,
                           initial_rate_sigma=1.0)
    kf.update(10.0, t=0.0)                       # initialises: x = [10, 0], P = diag(.04, 1)
    kf.update(10.8, t=2.0)
    # predict over 2 s: P11 = .04 + 4*1 + q*8/3, P12 = 2*1 + q*2, P22 = 1 + 2q
    q = 0.01
    p11, p12 = 0.04 + 4.0 + q * 8.0 / 3.0, 2.0 + q * 2.0
    gain = np.array([p11, p12]) / (p11 + 0.04)
    expected = np.array([10.0, 0.0]) + gain * 0.8
    r, rate = kf.estimate()
    assert r == pytest.approx(expected[0]) and rate == pytest.approx(expected[1])
    # continuous prediction between updates: range advances by rate * dt
    assert kf.estimate(3.0)[0] == pytest.approx(expected[0] + expected[1])


def _steady_state_prediction_sd(sigma, q, period, horizon):
    """Hand-rolled Riccati iteration of (11.39)-(11.41): sd of the horizon-ahead prediction."""
    f = np.array([[1.0, period], [0.0, 1.0]])
    qm = q * np.array([[period ** 3 / 3, period ** 2 / 2], [period ** 2 / 2, period]])
    p = np.eye(2)
    for _ in range(500):
        p = f @ p @ f.T + qm
        k = p[:, 0] / (p[0, 0] + sigma ** 2)
        p = p - np.outer(k, p[0, :])
    g = np.array([1.0, horizon])
    return math.sqrt(g @ p @ g + q * horizon ** 3 / 3), math.sqrt(p[1, 1])


def test_range_filter_tracks_a_ramp_from_noisy_sparse_samples(rng):
    kf = RangeKalmanFilter(measurement_sigma=0.2, process_noise_density=0.01)
    errors = []
    for k in range(400):
        t = 4.0 * k
        truth = 20.0 + 0.3 * t
        kf.update(truth + rng.normal(0.0, 0.2), t)
        if k > 10:
            errors.append(kf.estimate(t + 2.0)[0] - (truth + 0.6))
    # unbiased on a ramp, and the spread is what the Riccati equation predicts (the truth has
    # no process noise, so the spread is at most the predicted sd)
    expected_sd, rate_sd = _steady_state_prediction_sd(0.2, 0.01, 4.0, 2.0)
    assert abs(np.mean(errors)) < 3 * expected_sd / math.sqrt(len(errors)) + 0.01
    assert 0.5 * expected_sd < np.std(errors) < 1.1 * expected_sd
    assert kf.estimate()[1] == pytest.approx(0.3, abs=3.0 * rate_sd)


def test_range_filter_rejects_bad_parameters():
    with pytest.raises(ValueError, match='measurement_sigma'):
        RangeKalmanFilter(0.0, 0.01)
    with pytest.raises(ValueError, match='process_noise_density'):
        RangeKalmanFilter(0.2, -1.0)


def test_circular_filter_across_the_wrap():
    kf = CircularKalmanFilter(measurement_sigma=0.05, process_noise_density=0.01,
                              initial_rate_sigma=0.1)
    kf.update(math.pi - 0.05, 0.0)
    kf.update(-math.pi + 0.05, 2.0)      # 0.1 rad further CCW, across the wrap
    angle, rate = kf.estimate()
    # a naive filter would be pulled to ~0; the circular one moves past pi, i.e. is negative
    assert abs(abs(angle) - math.pi) < 0.1
    assert rate > 0.0
    for k in range(2, 20):            # steady turn at +0.05 rad/s across the wrap
        kf.update(math.pi - 0.05 + 0.05 * 2.0 * k, 2.0 * k)
    angle, rate = kf.estimate()
    expected = math.atan2(math.sin(math.pi - 0.05 + 1.9), math.cos(math.pi - 0.05 + 1.9))
    assert angle == pytest.approx(expected, abs=0.02)
    assert rate == pytest.approx(0.05, abs=0.01)
    assert -math.pi < kf.estimate(1e3)[0] <= math.pi


def test_gate_every_branch():
    gate = OutlierGate(relative_speed_bound=1.0, accept_gain=0.5, relax_gain=0.25)
    assert gate.test(10.0, 0.0) is GateDecision.INITIALISED
    assert gate.z_bar == 10.0 and gate.t_last == 0.0
    # window after 2 s: +-2 m -> 11.5 accepted, z_bar = 0.5*10 + 0.5*11.5
    assert gate.test(11.5, 2.0) is GateDecision.ACCEPTED
    assert gate.z_bar == pytest.approx(10.75) and gate.t_last == 2.0
    # 2 s later: window 2 m, relaxed window 8 m; 16.75 is 6 m off -> relaxed
    assert gate.test(16.75, 4.0) is GateDecision.RELAXED
    assert gate.z_bar == pytest.approx(0.75 * 10.75 + 0.25 * 16.75)
    assert gate.t_last == 2.0                         # t_l unchanged
    z_bar = gate.z_bar
    # 40 m off at t = 6 (window 4, relaxed 16): discarded, nothing changes
    assert gate.test(z_bar + 40.0, 6.0) is GateDecision.DISCARDED
    assert gate.z_bar == z_bar and gate.t_last == 2.0
    # boundaries are inclusive: exactly v_sup (t - t_l) away is accepted
    assert gate.test(z_bar + 6.0, 8.0) is GateDecision.ACCEPTED


def test_gate_recovers_after_an_outlier_burst(rng):
    """Four multipath outliers in a row (16 s) are all rejected and the gate recovers.

    The relaxed branch (11.43) pulls z_bar towards the outliers (here to ~55 m), so after the
    burst one good range may land in the relaxed band; by the third good range (8 s) every
    range is accepted again.
    """
    gate = OutlierGate(relative_speed_bound=1.5)
    decisions = []
    for k in range(60):
        t = 4.0 * k
        truth = 30.0 + 2.0 * math.sin(0.01 * t)
        burst = 20 <= k < 24
        m = truth + (rng.uniform(30.0, 60.0) if burst else rng.normal(0.0, 0.2))
        decisions.append(gate.test(m, t))
    assert not any(d.accepted for d in decisions[20:24])
    assert decisions[24].accepted                    # window grew to 1.5 * 20 s = 30 m
    assert all(d.accepted for d in decisions[26:])
    assert gate.z_bar == pytest.approx(30.0 + 2.0 * math.sin(0.01 * 236.0), abs=0.5)


def test_gate_long_burst_eventually_lets_an_outlier_through():
    """Documented limitation of (11.42): the window grows with t - t_l, so a burst longer than
    outlier / v_sup seconds is accepted; the same growth is what unlocks the gate afterwards."""
    gate = OutlierGate(relative_speed_bound=1.5)
    gate.test(30.0, 0.0)
    decisions = [gate.test(50.0, 4.0 * k) for k in range(1, 6)]
    # windows 6, 12, ... m and relaxed bands 24, 48, ... m: 20 m off is relaxed at first,
    # then accepted once v_sup (t - t_l) >= |50 - z_bar|
    assert decisions[0] is GateDecision.RELAXED        # 20 <= 4 * 6
    assert decisions[-1] is GateDecision.ACCEPTED


def test_gate_unlocks_from_an_outlier_used_for_initialisation():
    gate = OutlierGate(relative_speed_bound=1.5)
    gate.test(60.0, 0.0)                             # bad first range
    decisions = [gate.test(13.0, 4.0 * k) for k in range(1, 20)]
    assert decisions[-1].accepted
    assert gate.z_bar == pytest.approx(13.0, abs=1.0)


def test_gate_rejects_bad_parameters():
    with pytest.raises(ValueError, match='relative_speed_bound'):
        OutlierGate(0.0)
    with pytest.raises(ValueError, match='accept_gain'):
        OutlierGate(1.0, accept_gain=1.5)

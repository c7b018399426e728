"""Metrics of 18.2.2 against hand-computed tracks."""

import math

import numpy as np
import pytest

from formation_control.metrics import (distance_overhead, evaluate_run, final_crosswind_error,
                                       mean_crosswind_offset, time_to_source)


def test_straight_track_has_no_overhead():
    track = np.column_stack([np.linspace(0, 10, 11), np.full(11, 2.0)])
    assert distance_overhead(track) == pytest.approx(0.0)


def test_dogleg_overhead():
    # (0,0) -> (3,0) -> (3,4): d = 7, Delta = 5, alpha = 0.4
    assert distance_overhead(np.array([[0, 0], [3, 0], [3, 4]])) == pytest.approx(0.4)
    assert math.isnan(distance_overhead(np.array([[1.0, 1.0], [1.0, 1.0]])))


def test_final_crosswind_error_interpolated_at_final_coordinate():
    track = np.array([[0.0, 1.0], [1.0, 1.2], [2.0, 1.6]])
    # x = 1.5 between samples 1 and 2: y = 1.4; source y = 1.9 -> 0.5
    assert final_crosswind_error(track, (5.0, 1.9), end_x=1.5) == pytest.approx(0.5)
    assert final_crosswind_error(track, (5.0, 1.9)) == pytest.approx(0.3)  # last sample


def test_evaluate_run_success_and_timeout():
    t = np.arange(5.0)
    track = np.array([[0, 0.0], [1, 0.1], [2, 0.1], [3, 0.05], [4, 0.0]], dtype=float)
    m = evaluate_run(t, track, (3.5, 0.0), end_x=3.0, timeout=10.0, success_tolerance=0.1)
    assert m['reached'] and m['success']
    assert m['time_to_source'] == 3.0 and m['epsilon'] == pytest.approx(0.05)
    late = evaluate_run(t, track, (3.5, 0.0), end_x=3.0, timeout=2.0)
    assert not late['reached'] and not late['success']
    wide = evaluate_run(t, track, (3.5, 1.0), end_x=3.0, success_tolerance=0.25)
    assert wide['reached'] and not wide['success']  # epsilon 0.95 m
    assert math.isnan(time_to_source(t, track, 9.0))


def test_mean_crosswind_offset_averages_a_swing_and_keeps_a_bias():
    """A swing about y_s + 0.04 averages to +0.04 after the transient, up to the end line."""
    t = np.arange(0.0, 100.0, 0.1)
    x = 0.1 * t                                   # reaches end_x = 9.0 at t = 90 s
    y = 2.0 + 0.04 + 0.01 * np.sin(2.0 * np.pi * t / 5.0)
    y[t < 10.0] = 1.0                            # the start transient, left out
    y[t > 90.0] = 5.0                            # past the end line, left out
    offset = mean_crosswind_offset(t, np.column_stack([x, y]), (10.0, 2.0), end_x=9.0,
                                   after=10.0)
    assert offset == pytest.approx(0.04, abs=1e-3)
    # the sign is kept: the same swing on the other side of the axis
    offset = mean_crosswind_offset(t, np.column_stack([x, 4.0 - y]), (10.0, 2.0), end_x=9.0,
                                   after=10.0)
    assert offset == pytest.approx(-0.04, abs=1e-3)
    assert math.isnan(mean_crosswind_offset(t, np.column_stack([x, y]), (10.0, 2.0), 9.0,
                                            after=200.0))

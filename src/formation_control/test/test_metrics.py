"""Metrics of 18.2.2 against hand-computed tracks."""

import math

import numpy as np
import pytest

from formation_control.metrics import (distance_overhead, evaluate_run, final_crosswind_error,
                                       time_to_source)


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

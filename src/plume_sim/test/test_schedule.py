"""Schedule: fire on the first step at or after each due time (ROS-free)."""

import math

import pytest

from plume_sim.core.schedule import Schedule


def _fired(schedule, dt, steps):
    return [k for k in range(steps) if schedule.due(k * dt)]


def test_fires_on_the_first_step_at_or_after_each_due_time():
    """0.1 s on 32 ms steps: steps 0, 4, 7, 10, 13, 16, 19, 22, 25 (t = 0.8 exactly) ..."""
    fired = _fired(Schedule(0.1), 0.032, 32)
    assert fired == [0, 4, 7, 10, 13, 16, 19, 22, 25, 29]
    # each fire is the first step at or after k * 0.1, never one step late
    for n, k in enumerate(fired):
        assert k * 0.032 >= n * 0.1 - 1e-9
        assert (k - 1) * 0.032 < n * 0.1 - 1e-9
    # ten per second of sim time, over a long run (no drift)
    assert len(_fired(Schedule(0.1), 0.032, 31250)) == 10 * 1000


def test_start_period_below_the_step_and_disabled():
    """A start delays the first fire; a period below the step fires every step; 0 never."""
    assert _fired(Schedule(0.1, start=0.1), 0.032, 10) == [4, 7]
    assert _fired(Schedule(0.01), 0.032, 5) == [0, 1, 2, 3, 4]
    assert _fired(Schedule(0.0), 0.032, 5) == []
    assert Schedule(-1.0).next == math.inf


def test_a_gap_fires_once_and_keeps_the_grid():
    """After a long gap it fires once, and the next due time stays on the start + k P grid."""
    schedule = Schedule(0.5, start=0.25)
    assert not schedule.due(0.2)
    assert schedule.due(0.25) and schedule.next == pytest.approx(0.75)
    assert schedule.due(3.1)                       # many due times passed: one fire
    assert not schedule.due(3.2)
    assert schedule.next == pytest.approx(3.25)
    with pytest.raises(ValueError, match='finite'):
        Schedule(math.nan)

"""The world's lockstep gate: it waits for each controller's tick, and never forever."""

import math

import pytest

from plume_sim.core.lockstep import LockstepGate, next_tick


def test_next_tick_on_the_period_grid():
    assert next_tick(None, 0.1) == pytest.approx(0.1)
    assert next_tick(0.128, 0.1) == pytest.approx(0.2)        # tick at the first step >= 0.1
    assert next_tick(0.3, 0.1) == pytest.approx(0.4)
    assert next_tick(6 * 0.05, 0.1) == pytest.approx(0.4)      # 0.30000000000000004


def test_known_period_waits_for_the_tick_at_or_before_t():
    gate = LockstepGate({'k1': 0.1}, lead=0.25, timeout=2.0)
    gate.add('k1')
    dt = 0.032
    assert gate.ready(0.0, wall=0.0)          # first tick due at 0.1: nothing owed yet
    assert gate.ready(0.096, wall=0.0)
    assert not gate.ready(0.128, wall=0.0)    # the tick of 0.128 has not been published
    gate.witness('k1', 0.128)
    assert gate.ready(0.128, wall=0.0)
    assert gate.ready(0.128 + dt, wall=0.0)
    assert not gate.ready(0.224, wall=0.0)    # next tick fired at 0.224 (>= 0.2)
    assert gate.blocking(0.224) == ['k1']


def test_two_controllers_block_until_both_caught_up():
    gate = LockstepGate({'a': 0.1, 'b': 0.5})
    for robot in ('a', 'b'):
        gate.add(robot)
    gate.witness('a', 0.5)
    assert gate.blocking(0.5) == ['b']
    gate.witness('b', 0.5)
    assert gate.blocking(0.5) == []
    assert gate.blocking(0.6) == ['a']
    gate.witness('a', 0.9)
    assert gate.blocking(0.9) == []            # b's next tick is at 1.0
    assert gate.blocking(1.0) == ['a', 'b']


def test_silent_controller_released_after_timeout_until_it_publishes():
    gate = LockstepGate({'k1': 0.1}, timeout=2.0)
    gate.add('k1')
    assert not gate.ready(0.1, wall=10.0)
    assert not gate.ready(0.1, wall=11.9)
    assert gate.ready(0.1, wall=12.1)          # released: a stopped node must not freeze it
    assert gate.releases == 1
    assert gate.ready(5.0, wall=12.2)          # exempt while silent
    gate.witness('k1', 5.0)                    # publishes again: waited for again
    assert not gate.ready(5.1, wall=12.3)


def test_absent_controller_is_not_waited_for():
    gate = LockstepGate({'k1': 0.1})
    gate.add('k1')
    assert gate.ready(1.0, wall=0.0, present={'k1': False})
    assert not gate.ready(1.0, wall=0.0, present={'k1': True})


def test_unknown_period_uses_a_learnt_lead():
    gate = LockstepGate({}, lead=0.25, dt=0.05)
    gate.add('f')
    assert gate.ready(0.2, wall=0.0)
    assert not gate.ready(0.3, wall=0.0)       # no stamp: held within the lead of t = 0
    gate.witness('f', 0.5)
    gate.witness('f', 1.0)                     # a 0.5 s controller: lead 1.5 * 0.5 + 0.1
    assert gate.leads['f'] == pytest.approx(0.85)
    assert gate.ready(1.8, wall=1.0)
    assert not gate.ready(1.9, wall=1.0)


def test_unknown_lead_grows_while_waiting():
    gate = LockstepGate({}, lead=0.25, grow_after=0.25, timeout=100.0)
    gate.add('f')
    assert not gate.ready(0.3, wall=0.0)
    assert not gate.ready(0.3, wall=0.3)       # grows to 0.5
    assert gate.leads['f'] == pytest.approx(0.5)
    assert gate.ready(0.3, wall=0.31)


def test_stale_and_non_finite_stamps_are_ignored():
    gate = LockstepGate({'k1': 0.1})
    assert gate.witness('k1', 1.0)
    assert not gate.witness('k1', 0.5)
    assert not gate.witness('k1', math.nan)
    assert gate.stamps['k1'] == 1.0


def test_bad_configuration_names_the_robot():
    with pytest.raises(ValueError, match='k2'):
        LockstepGate({'k2': 0.0})


def test_control_periods_parameter_is_parsed_and_checked():
    """'robot:seconds' entries; empty entries skipped; a malformed one is named."""
    from plume_sim.core.lockstep import parse_control_periods
    assert parse_control_periods(['k1:0.1', ' k2 : 0.25', '']) == {'k1': 0.1, 'k2': 0.25}
    assert parse_control_periods(['']) == {}
    with pytest.raises(ValueError, match="'k3'"):
        parse_control_periods(['k3'])

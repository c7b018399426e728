"""Command stamps the lockstep refuses: they neither release nor block a tick (ROS-free)."""

import math

import pytest

from plume_sim.core.lockstep import LockstepGate

DT = 0.032


def _offer(gate, robot, stamp, now, rejects):
    """What the world node does with a command: check the stamp, witness only a good one."""
    problem = gate.stamp_problem(robot, stamp, now, DT + 1e-6)
    if problem:
        rejects.append(problem)
        return False
    return gate.witness(robot, stamp)


@pytest.mark.parametrize('stamp, reason', [
    (math.nan, 'stamp_not_finite'),
    (math.inf, 'stamp_not_finite'),
    (1e9, 'stamp_future'),
    (0.128 + 2 * DT, 'stamp_future'),
    (0.128 + DT, None),                # within one step (rounding of the stamp messages)
    (0.128, None),
    (0.1, None),                       # equal to the last witnessed stamp: a repeat
    (0.05, 'stamp_stale'),             # older than the last witnessed tick
])
def test_stamp_problem(stamp, reason):
    gate = LockstepGate({'k1': 0.1})
    gate.add('k1')
    gate.witness('k1', 0.1)
    assert gate.stamp_problem('k1', stamp, 0.128, DT + 1e-6) == reason


def test_first_stamp_of_a_robot_is_never_stale():
    gate = LockstepGate({'k1': 0.1})
    assert gate.stamp_problem('k1', 0.0, 5.0, DT) is None
    assert gate.stamp_problem('k1', 4.9, 5.0, DT) is None


def test_a_future_stamp_does_not_release_the_robot_from_the_lockstep():
    gate = LockstepGate({'k1': 0.1}, timeout=2.0)
    gate.add('k1')
    rejects = []
    assert not gate.ready(0.128, wall=0.0)
    assert not _offer(gate, 'k1', 1e9, 0.128, rejects)            # a spoofed far future
    assert rejects == ['stamp_future']
    assert gate.stamps['k1'] is None                                # nothing witnessed
    assert not gate.ready(0.128, wall=0.1)                          # still waits for k1
    assert _offer(gate, 'k1', 0.128, 0.128, rejects)                # the real tick
    assert gate.ready(0.128, wall=0.2)
    assert not gate.ready(0.224, wall=0.3)                          # and the next one too


def test_stale_and_nan_stamps_do_not_block_or_release_the_next_tick():
    gate = LockstepGate({'k1': 0.1}, timeout=2.0)
    gate.add('k1')
    rejects = []
    assert _offer(gate, 'k1', 0.128, 0.128, rejects)
    assert gate.ready(0.192, wall=0.0)
    assert not gate.ready(0.224, wall=0.0)                          # tick of 0.224 owed
    assert not _offer(gate, 'k1', 0.064, 0.224, rejects)            # a replayed old command
    assert not _offer(gate, 'k1', math.nan, 0.224, rejects)
    assert rejects == ['stamp_stale', 'stamp_not_finite']
    assert gate.stamps['k1'] == pytest.approx(0.128)
    assert not gate.ready(0.224, wall=0.1)                          # neither released ...
    assert _offer(gate, 'k1', 0.224, 0.224, rejects)
    assert gate.ready(0.224, wall=0.2)                              # ... nor blocked


def test_a_controller_sending_only_bad_stamps_is_released_by_the_timeout():
    gate = LockstepGate({'k1': 0.1}, timeout=2.0)
    gate.add('k1')
    rejects = []
    assert not gate.ready(0.128, wall=0.0)
    for wall in (0.5, 1.0, 1.5):
        _offer(gate, 'k1', math.inf, 0.128, rejects)
        assert not gate.ready(0.128, wall=wall)
    assert gate.ready(0.128, wall=2.5)                              # no deadlock
    assert gate.releases == 1 and len(rejects) == 3

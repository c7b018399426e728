"""Input guards: finite checks, stamp checks, the reject counter and the callback guard."""

import math

import pytest

from plume_common.guards import (RejectCounter, finite, finite_sequence, guard, in_range,
                                 stamp_problem)


@pytest.mark.parametrize('values, expected', [
    ((1.0, 2, True), True), ((math.nan,), False), ((1.0, math.inf), False),
    ((-math.inf,), False), (('x',), False), ((None,), False), ((10**400,), False)])
def test_finite(values, expected):
    assert finite(*values) is expected


def test_finite_sequence_and_range():
    assert finite_sequence([]) and finite_sequence([0.0, -1.5])
    assert not finite_sequence([0.0, math.nan]) and not finite_sequence([object()])
    assert in_range(0.5, 0.0, 1.0) and in_range(0.0, 0.0, 1.0)
    assert not in_range(1.5, 0.0, 1.0) and not in_range(math.nan, 0.0, 1.0)


def test_stamp_problem():
    assert stamp_problem(10.0, 10.5) is None
    assert stamp_problem(12.0, 10.0, future_tolerance=1.0) == 'stamp_future'
    assert stamp_problem(10.9, 10.0, future_tolerance=1.0) is None
    assert stamp_problem(1.0, 10.0, expiry=5.0) == 'stamp_stale'
    assert stamp_problem(1.0, 10.0) is None          # no expiry: any age
    assert stamp_problem(math.nan, 10.0) == 'stamp_not_finite'


def test_reject_counter_counts_by_reason_and_window():
    counter = RejectCounter()
    assert counter.check(None) and not counter.check('range_nan')
    counter.reject('range_nan')
    counter.reject('foreign_id')
    counter.accept()
    assert counter.as_dict() == {'accepted': 2, 'rejected': 3, 'rejected_foreign_id': 1,
                                 'rejected_range_nan': 2}
    assert counter.window() == (3, 0.6)
    assert counter.window() == (0, 0.0)              # a new window starts at every call
    assert counter.total_rejected == 3


def test_guard_swallows_counts_and_logs():
    counter, logged = RejectCounter(), []

    def handler(x):
        return 1.0 / x

    wrapped = guard(handler, counter, logged.append)
    assert wrapped(2.0) == 0.5
    assert wrapped(0.0) is None
    assert counter.rejected == {'exception_handler': 1}
    assert 'ZeroDivisionError' in logged[0] and 'test_guards.py' in logged[0]

    def stop():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        guard(stop, counter, logged.append)()

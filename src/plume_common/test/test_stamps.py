"""Seconds <-> builtin_interfaces/Time: round trip, rounding carry, negative times."""

import pytest

from plume_common.stamps import seconds, to_time_msg


@pytest.mark.parametrize('t', [0.0, 0.032, 1.5, 12345.678901234, 1e-9, 86400.25])
def test_round_trip(t):
    stamp = to_time_msg(t)
    assert 0 <= stamp.nanosec < 1_000_000_000
    assert seconds(stamp) == pytest.approx(t, abs=1e-9)


def test_rounding_carries_into_seconds():
    stamp = to_time_msg(1.9999999999)
    assert (stamp.sec, stamp.nanosec) == (2, 0)
    stamp = to_time_msg(0.9999999996)
    assert (stamp.sec, stamp.nanosec) == (1, 0)
    stamp = to_time_msg(0.9999999994)
    assert (stamp.sec, stamp.nanosec) == (0, 999999999)


def test_rounds_to_the_nearest_nanosecond():
    assert to_time_msg(2.0000000004).nanosec == 0
    assert to_time_msg(2.0000000006).nanosec == 1


@pytest.mark.parametrize('t, sec, nanosec', [(-0.25, -1, 750_000_000), (-1.0, -1, 0),
                                             (-2.5, -3, 500_000_000)])
def test_negative_times(t, sec, nanosec):
    stamp = to_time_msg(t)
    assert (stamp.sec, stamp.nanosec) == (sec, nanosec)
    assert seconds(stamp) == pytest.approx(t, abs=1e-9)

"""SlidingMaxFilter: count and time windows, the empty (NaN) value, ignored NaN samples."""

import math

import pytest

from plume_common.filters import SlidingMaxFilter


def test_count_form_keeps_the_last_n_samples():
    f = SlidingMaxFilter(samples=3)
    outs = [f.update(v, t) for t, v in enumerate([1.0, 5.0, 2.0, 0.0, 0.0, 3.0])]
    assert outs == [1.0, 5.0, 5.0, 5.0, 2.0, 3.0]
    assert f.value(1000.0) == 3.0        # the count form does not age out


def test_time_form_window_is_half_open():
    f = SlidingMaxFilter(window=4.0)
    assert f.update(9.0, 0.0) == 9.0
    assert f.update(1.0, 3.9) == 9.0
    assert f.update(2.0, 4.0) == 2.0     # the sample of t = 0 left (0, 4]
    assert f.value() == 2.0


def test_time_form_ages_out_at_the_query_time():
    f = SlidingMaxFilter(window=4.0)
    f.update(1.0, 0.0)
    f.update(5.0, 1.0)
    f.update(2.0, 3.0)
    assert f.update(0.5, 5.0) == 2.0     # 5.0 of t = 1 left (1, 5]
    assert f.value(7.5) == 0.5
    assert math.isnan(f.value(20.0))


def test_empty_filter_is_nan_in_both_forms():
    assert math.isnan(SlidingMaxFilter(samples=5).value())
    assert math.isnan(SlidingMaxFilter(window=4.0).value())
    assert math.isnan(SlidingMaxFilter(window=4.0).value(3.0))


def test_non_finite_samples_are_ignored():
    f = SlidingMaxFilter(samples=2)
    assert math.isnan(f.update(math.nan, 0.0))
    f.update(1.0, 1.0)
    assert f.update(math.nan, 2.0) == 1.0
    assert f.update(math.inf, 3.0) == 1.0
    assert f.update(0.5, 4.0) == 1.0     # NaN and inf did not take a place among the 2
    assert f.update(0.25, 5.0) == 0.5


def test_negative_values_are_kept():
    f = SlidingMaxFilter(samples=2)
    assert f.update(-3.0, 0.0) == -3.0
    assert f.update(-5.0, 1.0) == -3.0
    assert f.update(-4.0, 2.0) == -4.0


def test_matches_a_brute_force_window(rng):
    values = rng.normal(size=400)
    times = rng.uniform(0.0, 0.5, size=400).cumsum()
    counted, timed = SlidingMaxFilter(samples=7), SlidingMaxFilter(window=1.5)
    for k, (t, v) in enumerate(zip(times, values)):
        assert counted.update(v, t) == max(values[max(0, k - 6):k + 1])
        assert timed.update(v, t) == max(values[:k + 1][times[:k + 1] > t - 1.5])


@pytest.mark.parametrize('kwargs, field', [({'samples': 0}, 'samples'),
                                           ({'window': -1.0}, 'window')])
def test_bad_parameters_are_named(kwargs, field):
    with pytest.raises(ValueError, match=field):
        SlidingMaxFilter(**kwargs)

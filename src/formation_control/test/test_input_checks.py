"""Input checks of the tracer and the baselines (ROS-free): rejects counted, state never NaN."""

import math

import pytest
from hypothesis import given, settings, strategies as st

from formation_control.config import load_formation
from formation_control.controller import TracerController
from formation_control.core import (MODE_PARKED, MODE_TRACING, NeighbourMeasurement, Share,
                                    TracerCore, TracerParams)
from formation_control.core import checks
from formation_control.core.baselines import BaselineCore
from formation_control.core.filters import WindKalmanFilter

FAST = dict(linear_gain=0.2, max_linear_speed=0.3, angular_gain=1.0, max_angular_speed=1.5,
            centring_gain=200.0, crosswind_gain=2e-4, crosswind_scale_min=0.3,
            crosswind_scale_max=2.0, parked_threshold=0.0, range_period=0.1,
            share_expiry=0.5)


def _core(**kw):
    values = dict(FAST)
    values.update(kw)
    return TracerCore(TracerParams(**values), 'k2', load_formation('line3'))


def _controller():
    return TracerController({'formation_file': 'line3', 'robot_id': 'k2',
                             'parked_threshold': 0.0, 'control_period': 0.1})


@pytest.mark.parametrize('args, reason', [
    ((0.5, 0.1, 0.0), None),
    ((-0.1, 0.1, 0.0), 'range_out_of_range'),
    ((1e30, 0.1, 0.0), 'range_out_of_range'),
    ((math.nan, 0.1, 0.0), 'range_not_finite'),
    ((0.5, math.inf, 0.0), 'range_not_finite'),
    ((0.5, 0.1, math.inf), 'range_not_finite'),
    ((0.5, 0.1, 2.0), 'range_out_of_range'),
])
def test_range_problem(args, reason):
    assert checks.range_problem(*args) == reason


def test_wind_odour_wheel_and_stamp_problems():
    assert checks.wind_problem(0.3, math.nan) is None           # speed not measured: fine
    assert checks.wind_problem(math.nan, 1.0) == 'wind_not_finite'
    assert checks.wind_problem(0.3, math.inf) == 'wind_not_finite'
    assert checks.wind_problem(0.3, -1.0) == 'wind_out_of_range'
    assert checks.wind_problem(0.3, 1.0, -1.0) == 'wind_variance_invalid'
    assert checks.odour_problem(math.inf) == 'odour_not_finite'
    assert checks.odour_problem(1e30) == 'odour_out_of_range'
    assert checks.odour_problem(-20.0) is None                  # baseline-subtracted
    assert checks.wheels_problem(math.nan, 0.0) == 'wheels_not_finite'
    assert checks.wheels_problem(0.01, 5.0) == 'wheels_out_of_range'
    assert checks.message_stamp_problem(0.0, 100.0) is None       # unstamped
    assert checks.message_stamp_problem(99.9, 100.0) is None
    assert checks.message_stamp_problem(102.0, 100.0) == 'stamp_future'
    assert checks.message_stamp_problem(90.0, 100.0) == 'stamp_stale'
    assert checks.message_stamp_problem(90.0, 100.0, expiry=None) is None


def test_elevation_inf_is_rejected_before_any_trigonometry():
    core = _core()
    reason = core.add_range(NeighbourMeasurement('k1', 0.5, 1.0, math.inf, 0.0))
    assert reason == 'range_not_finite'
    assert 'k1' not in core.neighbours.measurements
    core.add_wind(0.0, 1.0, 0.0)
    out = core.step(0.0)
    assert math.isfinite(out.linear_velocity) and math.isfinite(out.angular_velocity)


def test_ranges_of_foreign_and_own_ids_are_rejected():
    core = _core()
    assert core.add_range(NeighbourMeasurement('x9', 0.5, 1.0)) == 'range_foreign_id'
    assert core.add_range(NeighbourMeasurement('k2', 0.5, 1.0)) == 'range_own_id'
    assert core.add_range(NeighbourMeasurement('k1', 0.5, 1.0)) is None


def test_share_shorter_ranges_than_ids_is_rejected_not_indexed():
    core = _core(pairwise_mean_ranges=True)
    core.add_wind(0.0, 1.0, 0.0)
    core.add_odour(10.0, 0.0)
    core.add_range(NeighbourMeasurement('k1', 0.5, math.pi / 2, 0.0, 0.0))
    bad = Share(robot_id='k1', max_filtered_odour=5.0, neighbour_ids=('k2', 'k3'),
                neighbour_ranges=(0.4,))
    assert core.add_share(bad, 0.0) == 'share_length_mismatch'
    out = core.step(0.0)                               # no IndexError
    assert math.isfinite(out.angular_velocity)


@pytest.mark.parametrize('fields, reason', [
    (dict(robot_id=''), 'share_no_id'),
    (dict(robot_id='intruder'), 'share_foreign_id'),
    (dict(max_filtered_odour=1e30), 'share_odour_out_of_range'),
    (dict(max_filtered_odour=math.inf), 'share_odour_out_of_range'),
    (dict(relayed_odour=-math.inf), 'share_odour_out_of_range'),
    (dict(neighbour_ids=('k2',), neighbour_ranges=(-1.0,)), 'share_out_of_range'),
    (dict(neighbour_ids=('k2',), neighbour_ranges=(math.nan,)), 'share_not_finite'),
    (dict(neighbour_ids=('k2',) * 100, neighbour_ranges=(0.5,) * 100), 'share_too_long'),
    (dict(position=(math.nan, 0.0, 0.0)), 'share_position_invalid'),
    (dict(position=(1e30, 0.0, 0.0)), 'share_position_invalid'),
    (dict(heading=math.inf), 'share_heading_invalid'),
    (dict(crosswind_scale=-1.0), 'share_scale_invalid'),
    (dict(), None),
    (dict(max_filtered_odour=math.nan), None),                 # no value yet: fine
])
def test_share_problem(fields, reason):
    values = dict(robot_id='k1', max_filtered_odour=5.0)
    values.update(fields)
    assert checks.share_problem(Share(**values), {'k1', 'k2', 'k3'}) == reason


def test_foreign_share_does_not_wake_a_parked_tracer():
    core = _core()
    core.add_wind(0.0, 1.0, 0.0)
    assert core.step(0.0).mode == MODE_PARKED
    assert core.add_share(Share(robot_id='intruder', max_filtered_odour=3.0), 0.1) == \
        'share_foreign_id'
    assert core.step(0.1).mode == MODE_PARKED
    assert core.add_share(Share(robot_id='k1', max_filtered_odour=3.0), 0.2) is None
    assert core.step(0.2).mode == MODE_TRACING


def test_spoofed_huge_odour_does_not_move_the_crosswind_scale():
    honest, attacked = _core(crosswind_gain=1e-3), _core(crosswind_gain=1e-3)
    for core in (honest, attacked):
        core.add_wind(0.0, 1.0, 0.0)
    for k in range(20):
        t = 0.1 * k
        for core in (honest, attacked):
            core.add_odour(100.0, t)
            core.add_share(Share(robot_id='k1', max_filtered_odour=80.0), t)
            core.add_share(Share(robot_id='k3', max_filtered_odour=80.0), t)
        assert attacked.add_share(Share(robot_id='k1', max_filtered_odour=1e30), t) == \
            'share_odour_out_of_range'
        honest.step(t)
        attacked.step(t)
    assert attacked.crosswind_scale == honest.crosswind_scale


def test_expired_shares_are_evicted():
    core = _core()
    core.add_share(Share(robot_id='k1', max_filtered_odour=3.0), 0.0)
    core.add_share(Share(robot_id='k3', max_filtered_odour=3.0), 10.0)
    assert set(core.neighbours.shares) == {'k3'}


def test_non_finite_wheels_leave_the_wind_estimate_finite():
    core = _core()
    core.add_wind(0.4, 1.0, 0.0)
    for k in range(3):
        assert core.add_odometry(math.nan, 0.01, 0.1 * (k + 1)) == 'wheels_not_finite'
    assert core.wind_filter.estimate == pytest.approx(0.4)
    core.add_share(Share(robot_id='k1', max_filtered_odour=3.0), 0.4)
    out = core.step(0.4)
    assert math.isfinite(out.linear_velocity) and math.isfinite(out.angular_velocity)


def test_wind_filter_keeps_its_last_good_state():
    kf = WindKalmanFilter(0.1, 1e-3, 0.04)
    kf.update(0.3)
    assert not kf.predict(math.inf, 0.0, 0.1)
    assert kf.update(math.nan) == pytest.approx(0.3)
    assert kf.update(0.3, math.inf) == pytest.approx(0.3)
    assert kf.estimate == pytest.approx(0.3) and math.isfinite(kf.variance)
    assert kf.rejected == 3


def test_controller_counts_every_reject_and_keeps_commands_finite():
    controller = _controller()

    class Wind:
        direction, speed, direction_variance = math.nan, 1.0, 0.0

    class Range:
        neighbour_id, range, bearing, elevation = 'k1', -1.0, 0.0, 0.0

    controller.on_wind(Wind(), 0.0)
    controller.on_odour(math.inf, True, 0.0)
    controller.on_ranges([Range()], 0.0)
    controller.on_wheels(math.nan, math.nan, 0.0)
    controller.on_compass(math.nan, 0.0)
    controller.on_fix(math.nan, 0.0, 0.0)
    controller.on_navigation((0.0, 0.0, math.inf), 0.0, 0.0, 0.0)
    controller.on_share(Share(robot_id='intruder', max_filtered_odour=1.0), 0.0)
    controller.on_share({'robot_id': 'k1', 'bogus': 1}, 0.0)
    controller.on_share(Share(robot_id='k2', max_filtered_odour=1.0), 0.0)   # own: ignored
    assert controller.on_modem_rx(0, 'f', b'\x00', 0.0) is None   # no follower: not read
    counts = controller.rejects.as_dict()
    assert counts['rejected'] == 9 and counts['accepted'] == 0
    assert counts['rejected_share_foreign_id'] == 1
    assert counts['rejected_share_malformed'] == 1
    twist = controller.step(0.1)['twist']
    assert all(math.isfinite(v) for v in twist)


def test_output_guard_turns_a_non_finite_command_into_a_stop():
    controller = _controller()
    command = controller.guard_output({'twist': (math.nan, 0.1, 0.0), 'share': None})
    assert command['twist'] == (0.0, 0.0, 0.0)
    assert controller.rejects.rejected['output_not_finite'] == 1


def test_baseline_core_rejects_and_stays_finite():
    core = BaselineCore('surge_cast', robot_id='k1')
    assert core.add_wind(math.nan, 0.0) == 'wind_not_finite'
    assert core.add_odour(1e30, 0.0) == 'odour_out_of_range'
    assert core.add_odometry(math.inf, 0.0) == 'wheels_not_finite'
    assert core.add_wind(0.5, 0.0) is None
    out = core.step(0.1)
    assert math.isfinite(out.linear_velocity) and math.isfinite(out.angular_velocity)
    assert all(math.isfinite(v) for v in core.odometry.pose)
    assert core.rejects.total_rejected == 3 and core.rejects.accepted == 1


HOSTILE = st.one_of(st.sampled_from([math.nan, math.inf, -math.inf, 1e30, -1e30, -1.0, 0.0]),
                    st.floats(allow_nan=True, allow_infinity=True))


@settings(max_examples=60, deadline=None)
@given(values=st.lists(HOSTILE, min_size=12, max_size=12),
       ids=st.lists(st.sampled_from(['k1', 'k3', 'k2', 'x9', '']), max_size=4),
       ranges=st.lists(HOSTILE, max_size=4))
def test_hostile_inputs_never_raise_nor_reach_the_command(values, ids, ranges):
    controller = _controller()
    v = iter(values)

    class Wind:
        direction, speed, direction_variance = next(v), next(v), next(v)

    class Range:
        neighbour_id, range, bearing, elevation = 'k1', next(v), next(v), next(v)

    controller.on_wind(Wind(), 0.0)
    controller.on_ranges([Range()], 0.0)
    controller.on_odour(next(v), True, 0.0)
    controller.on_wheels(next(v), next(v), 0.05)
    controller.on_compass(next(v), 0.05)
    controller.on_navigation((0.0, 0.0, next(v)), 0.0, 0.0, 0.05)
    controller.on_share(Share(robot_id='k1', max_filtered_odour=next(v),
                              neighbour_ids=tuple(ids), neighbour_ranges=tuple(ranges)), 0.05)
    for k in range(3):
        twist = controller.step(0.1 * (k + 1))['twist']
        assert all(math.isfinite(x) for x in twist)
    wind = controller.core.wind_filter
    assert wind.estimate is None or math.isfinite(wind.estimate)
    assert not [r for r in controller.rejects.rejected if r.startswith('exception_')]

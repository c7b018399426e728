"""Input checks of the follower and the lawnmower leader (ROS-free): rejects counted, commands
finite, filters keep their last good state."""

import math

import pytest

from range_follower.controllers import FollowerController, LeaderController
from range_follower.core.filters import CircularKalmanFilter, RangeKalmanFilter


def _follower():
    return FollowerController({'robot_id': 'auv', 'odour_source': 'salinity'})


def test_range_filter_refuses_non_finite_and_keeps_its_state():
    kf = RangeKalmanFilter(0.2, 0.01)
    assert kf.update(10.0, 0.0)
    assert not kf.update(math.nan, 1.0)
    assert not kf.update(10.0, math.inf)
    assert kf.estimate(0.0)[0] == pytest.approx(10.0) and kf.t == 0.0
    assert kf.rejected == 2
    heading = CircularKalmanFilter(0.1, 0.01)
    assert heading.update(0.5, 0.0) and not heading.update(math.inf, 1.0)
    assert heading.estimate(0.0)[0] == pytest.approx(0.5)


@pytest.mark.parametrize('args, kwargs, reason', [
    (('intruder', 10.0, 1.0), {}, 'range_foreign_id'),
    (('leader_a', math.nan, 1.0), {}, 'range_not_finite'),
    (('leader_a', -3.0, 1.0), {}, 'range_out_of_range'),
    (('leader_a', 1e30, 1.0), {}, 'range_out_of_range'),
    (('leader_a', 10.0, math.inf), {}, 'range_not_finite'),
    (('leader_a', 10.0, 1.0), {'heading': math.inf}, 'reply_heading_invalid'),
    (('leader_a', 10.0, 1.0), {'crosswind_scale': math.nan}, 'reply_scale_invalid'),
    (('leader_a', 10.0, 1.0), {'vertical_scale': 1e30}, 'reply_scale_invalid'),
    (('leader_a', 10.0, 1.0), {'heading': 0.3, 'crosswind_scale': 1.2}, None),
])
def test_follower_range_problems(args, kwargs, reason):
    assert _follower().range_problem(*args, **kwargs) == reason


def test_follower_counts_rejects_and_its_reference_stays_finite():
    follower = _follower()
    assert not follower.on_range('intruder', 10.0, 0.5)
    assert follower.on_range('leader_a', math.nan, 0.5)       # known, but dropped
    follower.on_range('leader_a', 12.0, 1.0, heading=0.1, crosswind_scale=1.0)
    follower.on_range('leader_b', 12.0, 1.0, heading=0.1, crosswind_scale=1.0)
    follower.on_range('leader_a', 12.0, 0.9)                  # older than the last one
    follower.on_range('leader_b', 11.0, 2.0, heading=0.1, crosswind_scale=math.inf)
    follower.on_navigation((0.0, 0.0, 0.0), math.nan, 0.5, 2.0)
    follower.on_navigation((0.0, 0.0, 0.0), 0.1, math.inf, 2.0)
    follower.on_salinity(math.inf, 2.0)
    follower.on_modem_rx(1, 'intruder', b'\x00\x00\x00\x00', 2.0)
    follower.on_modem_rx(1, 'leader_a', b'\xff\xff\xff\xff', 5.0)
    rejected = follower.rejects.rejected
    assert rejected['range_foreign_id'] == 1 and rejected['range_not_finite'] == 1
    assert rejected['stamp_out_of_order'] == 1 and rejected['reply_scale_invalid'] == 1
    assert rejected['heading_not_finite'] == 1 and rejected['speed_not_finite'] == 1
    assert rejected['salinity_not_finite'] == 1 and rejected['frame_foreign_id'] == 1
    assert follower.core.crosswind_scale == 1.0
    for k in range(30):
        command = follower.step(2.0 + 0.1 * k)
        assert all(math.isfinite(v) for v in command.get('reference', (0.0,)))


def test_leader_accepts_only_its_partner_and_finite_poses():
    leader = LeaderController({'robot_id': 'leader_b', 'leader_index': 1,
                               'partner_id': 'leader_a'})
    leader.on_navigation((math.nan, 0.0, 0.0), 0.0, 0.0, 0.0)
    assert leader.step(0.0) == {}                              # no pose yet
    leader.on_navigation((300.0, 160.0, 0.0), math.pi, 0.5, 0.0)
    leader.on_share({'robot_id': 'intruder', 'has_position': True,
                     'position': (0.0, 0.0, 0.0)}, 0.1)
    leader.on_share({'robot_id': 'leader_a', 'has_position': True,
                     'position': (math.inf, 0.0, 0.0)}, 0.1)
    leader.on_share({'robot_id': 'leader_b', 'has_position': True,
                     'position': (0.0, 0.0, 0.0)}, 0.1)          # own: ignored
    leader.on_modem_rx(0, 'auv', b'\x01', 0.1)
    assert not leader.partner_seen
    rejected = leader.rejects.rejected
    assert rejected['position_not_finite'] == 1 and rejected['share_foreign_id'] == 1
    assert rejected['share_position_not_finite'] == 1 and rejected['payload_invalid'] == 1
    command = leader.step(0.2)
    assert all(math.isfinite(v) for v in command['reference'])

"""Lawnmower path geometry and the coordinated path-following leaders."""

import math

import numpy as np
import pytest
from plume_common import payload as pl

from range_follower.leader import LawnmowerPath, LeaderCore, LeaderParams


def test_path_geometry_by_hand():
    path = LawnmowerPath(start=(300.0, 160.0), heading=math.pi, leg_length=60.0, legs=3,
                         turn_radius=20.0, first_turn='left')
    assert path.length == pytest.approx(3 * 60.0 + 2 * math.pi * 20.0)
    point, psi, kappa = path.pose(60.0)                      # end of leg 1
    assert point == pytest.approx([240.0, 160.0]) and path.pose(59.0)[2] == 0.0
    point, psi, kappa = path.pose(60.0 + 10.0 * math.pi)     # half way round turn 1
    assert point == pytest.approx([220.0, 140.0])
    assert psi == pytest.approx(-0.5 * math.pi) and kappa == pytest.approx(1 / 20.0)
    point, psi, _ = path.pose(60.0 + 20.0 * math.pi)         # start of leg 2, heading east
    assert point == pytest.approx([240.0, 120.0]) and psi == pytest.approx(0.0, abs=1e-9)
    point, psi, kappa = path.pose(120.0 + 30.0 * math.pi)    # half way round turn 2 (right)
    assert point == pytest.approx([320.0, 100.0]) and kappa == pytest.approx(-1 / 20.0)
    point, _, _ = path.pose(path.length)
    assert point == pytest.approx([240.0, 80.0])
    point, psi, _ = path.pose(path.length + 10.0)            # straight extension
    assert point == pytest.approx([230.0, 80.0]) and abs(psi) == pytest.approx(math.pi)
    assert path.in_turn(70.0) and not path.in_turn(30.0)


def test_projection_stays_on_the_current_leg():
    path = LawnmowerPath(start=(0.0, 0.0), heading=0.0, leg_length=60.0, legs=3,
                         turn_radius=20.0)
    # leg 2 runs back 40 m away: a point 21 m off leg 1 must still project on leg 1
    s = path.project((30.0, 21.0), s_hint=28.0)
    assert s == pytest.approx(30.0, abs=0.05)


def test_leaders_follow_offsets_and_the_inner_one_slows_in_turns():
    path = LawnmowerPath(start=(0.0, 0.0), heading=0.0, leg_length=60.0, legs=3,
                         turn_radius=20.0, first_turn='left')
    a = LeaderCore(path, LeaderParams(lateral_offset=-6.5, address=0))
    b = LeaderCore(path, LeaderParams(lateral_offset=6.5, address=1))
    assert a.start_pose() == pytest.approx((0.0, -6.5, 0.0))
    assert b.start_pose() == pytest.approx((0.0, 6.5, 0.0))
    # on the left turn B is inside: v = 0.5 (1 - 6.5/20), A outside: 0.5 (1 + 6.5/20)
    a.s = b.s = 60.0 + 5.0
    point, psi, _ = path.pose(65.0)
    normal = np.array([-math.sin(psi), math.cos(psi)])
    speed_a, heading_a = a.step(point - 6.5 * normal, partner_state=b.coordination_state)
    speed_b, _ = b.step(point + 6.5 * normal, partner_state=a.coordination_state)
    assert speed_a == pytest.approx(0.5 * (1 + 6.5 / 20.0), abs=1e-3)
    assert speed_b == pytest.approx(0.5 * (1 - 6.5 / 20.0), abs=1e-3)
    assert heading_a == pytest.approx(psi, abs=1e-2)          # on its path: LOS = tangent


def test_coordination_slows_the_leader_ahead_and_los_corrects_cross_track():
    path = LawnmowerPath(start=(0.0, 0.0), heading=0.0)
    a = LeaderCore(path, LeaderParams(lateral_offset=-6.5, coordination_gain=0.2))
    speed, heading = a.step((12.0, -6.5), partner_state=10.0)   # 2 m ahead of the partner
    assert speed == pytest.approx(0.5 - 0.2 * math.tanh(2.0), abs=1e-3)
    _, heading = a.step((12.5, -3.5), partner_state=12.5)       # 3 m left of its path
    assert heading == pytest.approx(math.atan2(-3.0, 6.0), abs=1e-3)


def test_reply_payload_carries_the_heading():
    a = LeaderCore(LawnmowerPath(), LeaderParams(address=1))
    reply = pl.decode_reply(a.reply_payload(-2.0, crosswind_scale=1.2))
    assert reply.responder_address == 1
    assert reply.heading == pytest.approx(-2.0, abs=pl.HEADING_STEP / 2)
    assert reply.crosswind_scale == pytest.approx(1.2, abs=pl.SCALE_STEP / 2)


@pytest.mark.parametrize('kwargs, field', [(dict(leg_length=0.0), 'leg_length'),
                                           (dict(legs=0), 'legs'),
                                           (dict(turn_radius=-1.0), 'turn_radius'),
                                           (dict(first_turn='up'), 'first_turn')])
def test_bad_path_parameters(kwargs, field):
    with pytest.raises(ValueError, match=field):
        LawnmowerPath(**kwargs)


def test_bad_leader_parameters():
    with pytest.raises(ValueError, match='speed'):
        LeaderParams(speed=0.0)
    with pytest.raises(ValueError, match='address'):
        LeaderParams(address=7)


def test_analytic_projection_matches_brute_force(rng):
    path = LawnmowerPath(start=(0.0, 0.0), heading=0.3, leg_length=50.0, legs=3,
                         turn_radius=15.0, first_turn='right')
    for _ in range(40):
        s_true = rng.uniform(-5.0, path.length + 5.0)
        point, psi, _ = path.pose(s_true)
        offset = rng.uniform(-8.0, 8.0) * np.array([-math.sin(psi), math.cos(psi)])
        hint = s_true + rng.uniform(-5.0, 5.0)
        s = path.project(point + offset, hint)
        grid = np.arange(hint - 10.0, hint + 30.0, 0.02)
        dist = [np.sum((path.pose(g)[0] - point - offset) ** 2) for g in grid]
        assert np.sum((path.pose(s)[0] - point - offset) ** 2) <= min(dist) + 1e-3

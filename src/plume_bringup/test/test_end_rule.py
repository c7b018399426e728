"""The one mission end rule: each reason fires at its time and not before (ROS-free)."""

import math

import numpy as np
import pytest

from plume_bringup.end_rule import (END_DEFAULTS, END_GRACE, EndRule, REASON_ARRIVAL_RADIUS,
                                    REASON_DECLARED, REASON_LEFT_ARENA, REASON_REACHED,
                                    centroid, crosswind_error, end_config, member_names,
                                    upwind_axis)

SOURCE = (13.7, 1.9, 0.0)                     # wind tunnel source
TUNNEL_FLOW = (-1.0, 0.0, 0.0)                # 1 m/s towards -x: upwind is +x
ARENA = ((0.0, 0.0, 0.0), (14.5, 3.5, 1.6))


def rule(end=None, duration=300.0, flow=TUNNEL_FLOW, tracers=('k1', 'k2'), arena=ARENA,
         source=SOURCE):
    """Return an EndRule for the tunnel."""
    return EndRule(end or {}, duration, source, flow, list(tracers), arena)


def at(x, y=1.9, others=None):
    """Positions of k1 and k2 whose centroid is (x, y)."""
    positions = {'k1': np.array([x, y - 0.2, 0.0]), 'k2': np.array([x, y + 0.2, 0.0])}
    positions.update(others or {})
    return positions


def test_timeout_fires_at_the_duration_and_not_before():
    r = rule(duration=50.0)
    assert r.update(49.968, at(5.0)) is None
    assert r.update(50.0, at(5.0)) == 'timeout (50 s sim time)'
    assert r.reason == 'timeout (50 s sim time)' and r.end_time == 50.0
    assert r.update(50.1, at(13.9)) == 'timeout (50 s sim time)'     # the first reason stays


def test_first_declaration_ends_the_mission_only_when_asked():
    r = rule()
    assert r.update(10.0, at(5.0), {'k1': False, 'k2': False}) is None
    assert r.update(10.1, at(5.0), {'k1': False, 'k2': True}) == REASON_DECLARED
    off = rule({'source_declared': False})
    assert off.update(10.1, at(5.0), {'k2': True}) is None


def test_a_silenced_or_foreign_declaration_does_not_count():
    r = rule()
    r.drop('k2')
    assert r.update(10.0, at(5.0), {'k2': True, 'auv': True}) is None
    follower_mission = rule(tracers=())
    assert follower_mission.update(10.0, at(5.0), {'k1': True}) is None


@pytest.mark.parametrize('flow, start, past', [
    (TUNNEL_FLOW, (11.0, 1.9), (13.61, 1.9)),              # upwind +x
    ((0.0, 0.0, 0.0), (11.0, 1.9), (13.61, 1.9)),          # still air: +x stands in
    ((0.0, -0.5, 0.0), (13.7, -1.0), (13.7, 1.81)),        # flow towards -y: upwind +y
])
def test_reaching_the_source_ends_after_the_grace(flow, start, past):
    r = rule(flow=flow, arena=None)
    assert r.update(20.0, at(*start)) is None
    assert r.arrival_time is None
    assert r.update(30.0, at(*past)) is None                 # arrival noted, grace running
    assert r.arrival_time == 30.0
    assert r.update(30.0 + END_GRACE - 0.032, at(*past)) is None
    assert r.update(30.0 + END_GRACE, at(*past)) == REASON_REACHED


def test_arrival_is_the_upwind_coordinate_not_the_distance():
    """Beside the source (0.7 m crosswind) but short of x_s - 0.1: not arrived."""
    r = rule()
    assert r.update(60.0, at(13.55, 2.6)) is None and r.arrival_time is None
    assert r.update(60.1, at(13.61, 2.6)) is None and r.arrival_time == 60.1
    assert r.crosswind_error(at(13.61, 2.6)) == pytest.approx(0.7)


def test_stop_distance_moves_the_arrival_line_and_the_arrival_latches():
    r = rule({'stop_distance': 1.0})
    assert r.update(5.0, at(12.69)) is None and r.arrival_time is None
    assert r.update(6.0, at(12.71)) is None and r.arrival_time == 6.0
    assert r.update(6.5, at(11.0)) is None                  # drifted back: still arrived
    assert r.update(7.0, at(11.0)) == REASON_REACHED
    assert rule({'reach_source_x': False}).update(7.0, at(13.69)) is None


def test_the_timeout_cuts_the_grace_short_with_the_arrival_reason():
    r = rule(duration=100.0)
    assert r.update(99.6, at(13.65)) is None
    assert r.update(100.0, at(13.65)) == REASON_REACHED


def test_leaving_the_arena_upwind_ends_at_once_even_without_reach_source_x():
    r = rule({'reach_source_x': False})
    assert r.update(40.0, at(14.49)) is None
    assert r.update(40.1, at(14.5)) == REASON_LEFT_ARENA


def test_arrival_radius_ends_a_follower_mission_and_is_off_by_default():
    source = (100.0, 20.0, 0.0)
    team = {'leader_a': np.array([90.0, 15.0, 0.0]), 'leader_b': np.array([90.0, 25.0, 0.0]),
            'auv': np.array([84.0, 20.0, -0.5])}
    r = rule({'arrival_radius': 5.0}, tracers=(), source=source, flow=(-0.05, 0.0, 0.0))
    assert r.update(50.0, team) is None                      # centroid 12 m from the hose
    near = {k: v + (9.0, 0.0, 0.0) for k, v in team.items()}
    assert r.update(51.0, near) == REASON_ARRIVAL_RADIUS     # 3 m: at once
    default = rule(tracers=(), source=source, flow=(-0.05, 0.0, 0.0))
    assert default.update(51.0, near) is None                # no tracers: no upwind rules


def test_no_centroid_until_every_member_is_known():
    r = rule()
    assert r.update(20.0, {'k1': np.array([13.9, 1.9, 0.0])}) is None
    assert r.arrival_time is None and math.isnan(r.distance_to_source({'k1': (1, 1, 0)}))


def test_a_dropped_robot_leaves_the_centroid():
    """A silenced robot stops where it was; the rest of the formation reaches the source."""
    r = rule()
    behind = {'k1': np.array([13.7, 1.9, 0.0]), 'k2': np.array([8.0, 1.9, 0.0])}
    assert r.update(30.0, behind) is None and r.arrival_time is None
    r.drop('k2')
    assert r.update(30.1, behind) is None and r.arrival_time == pytest.approx(30.1)
    assert r.update(30.1 + END_GRACE, behind) == REASON_REACHED


@pytest.mark.parametrize('end, field, words', [
    ({'stop_distance': -0.1}, 'mission.end.stop_distance', '>= 0'),
    ({'reach_source_x': 'yes'}, 'mission.end.reach_source_x', 'true or false'),
    ({'arrival_radius': 0.0}, 'mission.end.arrival_radius', '> 0'),
    ({'success_radius': 'wide'}, 'mission.end.success_radius', 'number'),
    ({'stop_distnce': 0.1}, 'mission.end.stop_distnce', 'unknown field'),
])
def test_bad_end_blocks_name_the_field(end, field, words):
    with pytest.raises(ValueError) as error:
        rule(end)
    assert str(error.value).startswith(field) and words in str(error.value)


def test_defaults_and_helpers():
    assert end_config(None) == END_DEFAULTS
    assert END_DEFAULTS['stop_distance'] == 0.1 and END_DEFAULTS['arrival_radius'] is None
    assert upwind_axis((-2.0, 0.0, 0.0)) == pytest.approx([1.0, 0.0])
    assert upwind_axis((0.0, 0.0, 0.3)) == pytest.approx([1.0, 0.0])      # still air
    assert upwind_axis((0.0, 1.0, 0.0)) == pytest.approx([0.0, -1.0])
    assert centroid({'a': (0, 0, 0), 'b': (2, 4, 0)}) == pytest.approx([1.0, 2.0, 0.0])
    assert centroid({'a': (0, 0, 0)}, ['a', 'b']) is None
    assert crosswind_error((5.0, 2.5, 0.0), SOURCE) == pytest.approx(0.6)
    assert crosswind_error((13.7, 4.0, 0.0), SOURCE, (0.0, 1.0)) == pytest.approx(0.0)

    class Robot:
        def __init__(self, name, role):
            self.name, self.role = name, role
    robots = [Robot('k1', 'tracer'), Robot('b', 'baseline'), Robot('auv', 'follower')]
    assert member_names(robots) == ['k1', 'b']

"""Closed-loop and state-machine behaviour of TracerCore (Part IV, 24.2)."""

import math

import numpy as np
import pytest

from formation_control.config import load_formation
from formation_control.core import (MODE_FINDING, MODE_PARKED, MODE_SOURCE_DECLARED,
                                    MODE_STOPPED, MODE_TRACING, MODE_WINDLESS,
                                    NeighbourMeasurement, Share, TracerCore, TracerParams)

FAST = dict(linear_gain=0.2, max_linear_speed=0.3, angular_gain=1.0, max_angular_speed=1.5,
            centring_gain=200.0, crosswind_gain=2e-4, crosswind_scale_min=0.3,
            crosswind_scale_max=2.0, parked_threshold=0.0, range_period=0.1,
            share_expiry=0.5)


def _params(**kw):
    values = dict(FAST)
    values.update(kw)
    return TracerParams(**values)


def _share(rid, odour, **kw):
    return Share(robot_id=rid, max_filtered_odour=odour, **kw)


def test_centring_urge_turns_towards_higher_side():
    formation = load_formation('line3')
    core = TracerCore(_params(), 'k2', formation)
    core.add_wind(0.0, 1.0, 0.0)  # robot faces upwind
    core.add_odour(10.0, 0.0)
    core.add_share(_share('k1', 500.0), 0.0)  # left robot reads more
    core.add_share(_share('k3', 10.0), 0.0)
    out = core.step(0.0)
    assert out.mode == MODE_TRACING
    assert out.angular_velocity > 0.0  # turn left, towards k1
    core2 = TracerCore(_params(), 'k2', formation)
    core2.add_wind(0.0, 1.0, 0.0)
    core2.add_odour(10.0, 0.0)
    core2.add_share(_share('k1', 10.0), 0.0)
    core2.add_share(_share('k3', 500.0), 0.0)
    assert core2.step(0.0).angular_velocity < 0.0


def test_crosswind_scale_integral_widens_and_narrows():
    formation = load_formation('line3')
    core = TracerCore(_params(crosswind_gain=1e-3), 'k2', formation)
    core.add_wind(0.0, 1.0, 0.0)
    core.add_odour(100.0, 0.0)
    scales = []
    for k in range(11):  # sides read 80 + 80 > 100: widen at 1e-3 * 60 = 0.06 per s
        t = 0.1 * k
        core.add_share(_share('k1', 80.0), t)
        core.add_share(_share('k3', 80.0), t)
        core.step(t)
        scales.append(core.crosswind_scale)
    assert scales[-1] == pytest.approx(1.0 + 0.06 * 1.0)
    for k in range(11, 200):  # sides read 10 + 10 < 100: narrow at 0.08 per s, to the bound
        t = 0.1 * k
        core.add_share(_share('k1', 10.0), t)
        core.add_share(_share('k3', 10.0), t)
        core.step(t)
        if k == 21:
            assert core.crosswind_scale == pytest.approx(1.06 - 0.08 * 1.1)  # 11 steps
    assert core.crosswind_scale == pytest.approx(0.3)  # crosswind_scale_min


def test_proportional_scaling_law():
    formation = load_formation('line3')
    core = TracerCore(_params(crosswind_scaling='proportional', crosswind_gain=0.2), 'k2',
                      formation)
    core.add_wind(0.0, 1.0, 0.0)
    core.add_odour(79.0, 0.0)
    core.add_share(_share('k1', 250.0), 0.0)
    core.add_share(_share('k3', 250.0), 0.0)
    core.step(0.0)
    assert core.crosswind_scale == pytest.approx(0.2 * 500 / 80)  # (17.7) = 1.25
    core.add_share(_share('k1', 500.0), 0.1)
    core.add_share(_share('k3', 500.0), 0.1)
    core.step(0.1)
    assert core.crosswind_scale == pytest.approx(2.0)  # 2.5 bounded by crosswind_scale_max


def test_stale_edges_drop_after_three_cycles_and_come_back():
    formation = load_formation('rectangle5_tunnel')
    core = TracerCore(_params(range_period=0.2, park_until_odour=False), 'k1', formation)
    core.add_wind(0.0, 1.0, 0.0)
    for rid in ('k2', 'k3', 'k5'):
        core.add_range(NeighbourMeasurement(rid, 0.5, 0.3, 0.0, 0.0))
    assert sorted(core.active_neighbours(0.1)) == ['k2', 'k3', 'k5']
    assert sorted(core.active_neighbours(0.59)) == ['k2', 'k3', 'k5']
    core.add_range(NeighbourMeasurement('k2', 0.5, 0.3, 0.0, 0.5))
    assert core.active_neighbours(0.61) == ['k2']  # three cycles (0.6 s) without k3, k5
    core.add_range(NeighbourMeasurement('k5', 0.5, 0.3, 0.0, 0.7))
    assert sorted(core.step(0.8).status.active_neighbours) == ['k2', 'k5']


def test_transient_edges_for_close_robots_only():
    formation = load_formation('rectangle5_tunnel')
    core = TracerCore(_params(transient_edge_range=0.25), 'k1', formation)
    core.add_range(NeighbourMeasurement('k4', 0.2, 0.0, 0.0, 0.0))  # not a static neighbour
    assert core.active_neighbours(0.0) == ['k4']
    core.add_range(NeighbourMeasurement('k4', 0.4, 0.0, 0.0, 0.05))
    assert core.active_neighbours(0.05) == []


def test_pairwise_mean_range():
    formation = load_formation('line3')
    core = TracerCore(_params(), 'k2', formation)
    core.add_range(NeighbourMeasurement('k1', 0.4, math.pi / 2, 0.0, 0.0))
    core.add_share(_share('k1', 0.0, neighbour_ids=('k2',), neighbour_ranges=(0.6,)), 0.0)
    np.testing.assert_allclose(core.relative_position('k1', 0.0), [0.0, 0.5], atol=1e-12)


def test_parked_until_first_odour_then_tracing():
    formation = load_formation('line3')
    core = TracerCore(_params(), 'k2', formation)
    core.add_wind(0.0, 1.0, 0.0)
    out = core.step(0.0)
    assert out.mode == MODE_PARKED and out.linear_velocity == 0.0
    core.add_share(_share('k1', 3.0), 0.1)  # a team mate smells first
    out = core.step(0.1)
    assert out.mode == MODE_TRACING and out.linear_velocity > 0.0


def test_robot_without_an_odour_sample_is_left_out_not_counted_as_zero():
    formation = load_formation('line3')
    core = TracerCore(_params(), 'k2', formation)
    core.add_wind(0.0, 1.0, 0.0)
    core.add_share(_share('k1', 4.0), 0.0)
    core.add_share(_share('k3', 2.0), 0.0)
    out = core.step(0.0)
    assert 'k2' not in core.odour_values(0.0)
    assert math.isnan(out.share.max_filtered_odour)   # team mates skip a NaN share
    assert math.isnan(out.status.mean_centre)         # k2 alone is the centre class
    assert out.status.mean_left == 4.0
    core.add_odour(3.0, 0.1)
    assert core.odour_values(0.1)['k2'] == 3.0


def test_marine_own_odour_ages_out_of_the_4_s_window():
    params = TracerParams(marine_leader=True, max_filter_window=4.0, park_until_odour=False)
    core = TracerCore(params, 'leader_a', load_formation('marine_triangle'))
    core.add_salinity(34.9, 0.0)                          # freshness 15.1 (24.1)
    assert core.odour_values(3.9)['leader_a'] == pytest.approx(15.1)
    assert 'leader_a' not in core.odour_values(4.0)


def test_finding_moves_crosswind_then_switches_to_tracing():
    formation = load_formation('line3')
    diagonal = load_formation('diagonal3')
    core = TracerCore(_params(initial_mode='finding', finding_threshold=50.0), 'k2',
                      formation, diagonal)
    core.add_wind(math.pi / 2, 1.0, 0.0)  # wind from the robot's left: crosswind is behind
    core.add_odour(10.0, 0.0)
    out = core.step(0.0)
    assert out.mode == MODE_FINDING
    # u_w = R(pi/2) [0, 1] = (-1, 0): pointing backwards -> v = 0, turning at the limit
    assert out.linear_velocity == 0.0
    core.add_odour(80.0, 0.1)
    assert core.step(0.1).mode == MODE_TRACING


def test_source_declaration_after_window():
    formation = load_formation('rectangle5_tunnel')
    core = TracerCore(_params(source_declaration=True, declaration_window=5.0,
                              declaration_ratio=0.3, declaration_min_back=5.0), 'k3',
                      formation)
    core.add_wind(0.0, 1.0, 0.0)
    t = 0.0
    while t < 20.0:  # front reads as much as the back: no declaration
        for rid, c in (('k1', 100.0), ('k5', 100.0), ('k2', 120.0), ('k4', 110.0)):
            core.add_share(_share(rid, c), t)
        core.add_odour(200.0, t)
        assert core.step(t).mode == MODE_TRACING
        t += 0.1
    t_past = t
    while t < 40.0:  # front robots past the source
        for rid, c in (('k1', 100.0), ('k5', 100.0), ('k2', 1.0), ('k4', 2.0)):
            core.add_share(_share(rid, c), t)
        out = core.step(t)
        if out.mode == MODE_SOURCE_DECLARED:
            break
        t += 0.1
    assert out.mode == MODE_SOURCE_DECLARED and out.status.source_declared
    assert out.linear_velocity == 0.0 and out.angular_velocity == 0.0
    # declared only once the mean over the 5 s window dropped below 0.3 c_b
    assert t_past + 2.5 < t < t_past + 5.5


def test_set_mode_online_and_rejections():
    formation = load_formation('line3')
    core = TracerCore(_params(), 'k2', formation)
    assert core.set_mode(MODE_SOURCE_DECLARED)[0] is False
    assert core.set_mode(MODE_FINDING)[0] is False  # no finding formation configured
    assert core.set_mode(99)[0] is False
    ok, _ = core.set_mode(MODE_WINDLESS)
    assert ok and core.mode == MODE_WINDLESS
    ok, _ = core.set_mode(MODE_STOPPED)
    core.add_wind(0.0, 1.0, 0.0)
    assert ok and core.step(0.0).linear_velocity == 0.0


def test_windless_tracing_turns_formation_heading_towards_odour():
    formation = load_formation('line3')
    core = TracerCore(_params(initial_mode='windless', park_until_odour=False,
                              windless_kp=1.0, windless_heading=0.0), 'k2', formation)
    core.add_pose(heading=0.0)
    core.add_odour(50.0, 0.0)
    core.add_share(_share('k1', 600.0), 0.0)
    core.add_share(_share('k3', 0.0), 0.0)
    out = core.step(0.0)
    assert out.mode == MODE_WINDLESS
    # (19.4) delta_c = -0.5 + 1 / (1 + e^-3) = 0.4526 -> psi_f = 0.4526 rad, turn left
    assert core._psi_f == pytest.approx(-0.5 + 1.0 / (1.0 + math.exp(-3.0)))
    assert out.status.heading_reference == pytest.approx(core._psi_f)
    assert out.angular_velocity > 0.0 and out.linear_velocity > 0.0


def test_marine_leader_absolute_positions_and_heading_output():
    formation = load_formation('marine_triangle')
    params = TracerParams(marine_leader=True, centring_gain=2e-2, crosswind_gain=5e-2,
                          formation_weight=0.5, max_filter_window=4.0, base_distance=10.0,
                          follower_depth=6.0, crosswind_scale_max=3.0,
                          current_direction=math.pi, park_until_odour=False)
    core = TracerCore(params, 'leader_a', formation)
    assert core._crosswind_upper == pytest.approx(1.6 * 0.999)  # (24.16)
    # up-flow towards -x (current comes from -x): leader_a at cw -5 -> map +y... R(pi)
    core.add_pose(position=(0.0, 5.0), heading=math.pi)
    core.add_salinity(34.9, 0.0)  # freshness 15.1
    core.add_share({'robot_id': 'leader_b', 'max_filtered_odour': 15.1, 'has_position': True,
                    'position': (0.0, -5.0, 0.0), 'relayed_odour': 15.5}, 0.0)
    out = core.step(0.0)
    assert out.status.active_neighbours == ('leader_b',)
    assert out.status.mean_centre == pytest.approx(15.5)  # relayed follower odour
    # in formation, equal sides: u = R(pi) [1, 0] -> heading pi, speed 1 (k_v = 1, v_max = 1)
    assert abs(abs(out.heading) - math.pi) < 1e-6
    assert out.speed == pytest.approx(1.0)
    assert math.isnan(out.status.wind_direction)


def _scale_after_one_step(include_flyer):
    formation = load_formation('line3_flyer')
    params = _params(crosswind_gain=1e-3, crosswind_scale_initial=1.0, crosswind_scale_min=0.3,
                     crosswind_scale_max=2.0, scale_centre_includes_flyer=include_flyer,
                     park_until_odour=False)
    core = TracerCore(params, 'k2', formation)
    core.add_wind(0.0, 1.0, 0.0)
    core.add_odour(100.0, 0.0)                       # bottom centre k2 reads 100
    for t in (0.0, 0.5):
        for rid, odour in (('k1', 60.0), ('k3', 60.0), ('f1', 300.0)):
            core.add_share(_share(rid, odour), t)
            core.add_range(NeighbourMeasurement(rid, 0.5, 0.0, 0.0, t))
        core.step(t)
    return core.crosswind_scale


def test_flyer_in_centre_class_option_changes_20_5():
    # (20.5) thesis: c_c = bottom centre = 100 -> ds = 1e-3 * (120 - 100) * 0.5 = +0.01
    assert _scale_after_one_step(False) == pytest.approx(1.0 + 1e-3 * 20.0 * 0.5)
    # option: c_c = mean(k2, f1) = 200 -> ds = 1e-3 * (120 - 200) * 0.5 = -0.04
    assert _scale_after_one_step(True) == pytest.approx(1.0 - 1e-3 * 80.0 * 0.5)


def test_flyer_vertical_feedback_scale_and_limits():
    formation = load_formation('line3_flyer')
    params = _params(vertical_gain=1e-3, vertical_scale_initial=0.2, vertical_scale_min=0.15,
                     vertical_scale_max=0.5, vertical_speed_gain=0.1, max_vertical_speed=0.1,
                     altitude_min=0.15, altitude_max=0.5)
    core = TracerCore(params, 'f1', formation)
    assert core.dims == 3
    core.add_wind(0.0, 1.0, 0.0)
    core.add_odour(300.0, 0.0)  # top reads 300, bottom mean 100: (20.6) 0.66*300 - 100 = 98
    for rid in ('k1', 'k2', 'k3'):
        core.add_share(_share(rid, 100.0), 0.0)
        # ground robots 0.1 m below, directly under the flyer (elevation -90 deg)
        core.add_range(NeighbourMeasurement(rid, 0.1, 0.0, -math.pi / 2, 0.0))
    core.add_pose(altitude=0.1)
    core.step(0.0)
    core.add_share(_share('k1', 100.0), 0.5)
    core.add_share(_share('k2', 100.0), 0.5)
    core.add_share(_share('k3', 100.0), 0.5)
    for rid in ('k1', 'k2', 'k3'):
        core.add_range(NeighbourMeasurement(rid, 0.1, 0.0, -math.pi / 2, 0.5))
    out = core.step(0.5)
    assert core.vertical_scale == pytest.approx(0.2 + 1e-3 * 98 * 0.5)  # (20.6)
    # (20.3): u_z = sum_j (z_j - beta_j^z) = 3 * (-0.1 + s_v) > 0 -> climb
    assert out.vertical_velocity == pytest.approx(min(0.1 * 3 * (core.vertical_scale - 0.1),
                                                      0.1))
    core.add_pose(altitude=0.5)  # at the top limit: no further climb
    assert core.step(0.6).vertical_velocity == 0.0
    assert out.status.mean_top == pytest.approx(300.0)
    assert out.status.mean_bottom == pytest.approx(100.0)

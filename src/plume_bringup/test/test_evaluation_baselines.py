"""Baseline controllers against hand-computed behaviour (surge when odour, cast when lost)."""

import math

import numpy as np
import pytest

from plume_bringup.evaluation.baselines import (BaselineAgent, BaselineParams,
                                                CastingController, DeadReckoning,
                                                make_controller, SurgeCastController,
                                                UpwindController)

ODOUR = 500.0       # well above the 50-unit threshold
NONE = 0.0


def _params(**kw) -> BaselineParams:
    return BaselineParams(**kw)


def test_upwind_waits_then_steers_towards_the_wind():
    c = UpwindController(_params(), np.random.default_rng(0))
    assert c.step(0.0, 0.5, NONE, (0.0, 0.0, 0.0)) == (0.0, 0.0)
    assert c.mode == 'wait'
    v, omega = c.step(0.1, 0.5, ODOUR, (0.0, 0.0, 0.0))
    # heading error 0.5 rad (the wind filter holds 0.5 after identical samples)
    assert c.mode == 'upwind'
    assert omega == pytest.approx(1.0)                      # 2.0 * 0.5, at the 1 rad/s limit
    assert v == pytest.approx(0.1 * math.cos(0.5), rel=1e-6)
    # odour gone: pure upwind keeps going upwind
    v, omega = c.step(5.0, 0.0, NONE, (0.0, 0.0, 0.5))
    assert c.mode == 'upwind' and v > 0.09


def test_steer_turns_on_the_spot_beyond_ninety_degrees():
    c = UpwindController(_params(), np.random.default_rng(0))
    v, omega = c.steer(math.pi, 0.0)
    assert v == 0.0 and abs(omega) == pytest.approx(1.0)
    v, omega = c.steer(0.2, 0.0)
    assert omega == pytest.approx(0.4) and v == pytest.approx(0.1 * math.cos(0.2))


def test_surge_cast_surges_in_the_plume_and_casts_crosswind_when_lost():
    c = SurgeCastController(_params(lost_time=1.0), np.random.default_rng(3))
    v, omega = c.step(0.0, 0.0, ODOUR, (0.0, 0.0, 0.0))
    assert c.mode == 'surge' and v == pytest.approx(0.1) and omega == pytest.approx(0.0)
    # 0.9 s without odour: still within lost_time, still surging
    v, omega = c.step(0.9, 0.0, NONE, (0.09, 0.0, 0.0))
    assert c.mode == 'surge' and v == pytest.approx(0.1)
    # 1.1 s without odour: lost -> cast at 90 deg to the locked wind, turning on the spot
    v, omega = c.step(1.1, 0.0, NONE, (0.11, 0.0, 0.0))
    assert c.mode == 'cast'
    side = c.zigzag.side
    assert side in (-1, 1)
    assert v == pytest.approx(0.0, abs=1e-12) and omega == pytest.approx(side * 1.0)
    # facing the cast direction: drive straight crosswind
    v, omega = c.step(1.2, -side * math.pi / 2, NONE, (0.11, 0.0, side * math.pi / 2))
    assert v == pytest.approx(0.1) and omega == pytest.approx(0.0, abs=1e-9)
    # odour again: back to surge
    c.step(1.3, -side * math.pi / 2, ODOUR, (0.11, 0.0, side * math.pi / 2))
    assert c.mode == 'surge' and c.zigzag is None


def test_surge_cast_locks_the_wind_while_casting():
    c = SurgeCastController(_params(), np.random.default_rng(1))
    c.step(0.0, 0.0, ODOUR, (0.0, 0.0, 0.0))
    c.step(2.0, 0.0, NONE, (0.2, 0.0, 0.0))
    locked = c.zigzag.upwind
    assert locked == pytest.approx(0.0)
    # the wind reading swings by 0.8 rad: the cast heading does not move
    for k in range(30):
        c.step(2.1 + 0.1 * k, 0.8, NONE, (0.2, 0.0, 0.0))
    assert c.zigzag.upwind == locked
    assert c.upwind_heading == pytest.approx(0.8, abs=0.05)   # the filter did follow


def test_zigzag_amplitudes_expand_and_alternate():
    p = _params(cast_distance=0.5, cast_growth=0.5, cast_max_amplitude=1.0)
    c = SurgeCastController(p, np.random.default_rng(0))
    c.step(0.0, 0.0, ODOUR, (0.0, 0.0, 0.0))
    c.step(2.0, 0.0, NONE, (0.0, 0.0, 0.0))
    z = c.zigzag
    s = z.side
    targets = []
    for leg in range(5):
        targets.append(z.side * z.amplitude(z.leg))
        # just short of the target: same leg; at the target: the leg switches
        c.step(3.0 + leg, 0.0, NONE, (0.0, 0.999 * targets[-1], 0.0))
        assert z.leg == leg
        c.step(3.5 + leg, 0.0, NONE, (0.0, targets[-1], 0.0))
        assert z.leg == leg + 1
    # wind from +x in the odometry frame: left = +y; amplitudes 0.5, 0.75, 1.0 (capped), 1.0
    assert targets == pytest.approx([s * 0.5, -s * 0.75, s * 1.0, -s * 1.0, s * 1.0])


def test_surge_cast_searches_before_the_first_detection():
    c = SurgeCastController(_params(), np.random.default_rng(0))
    v, omega = c.step(0.0, 0.0, NONE, (0.0, 0.0, 0.0))
    assert c.mode == 'search' and abs(omega) == pytest.approx(1.0)


def test_casting_counter_turns_on_loss():
    p = _params(lost_time=0.5, casting_angle=math.pi / 4)
    c = CastingController(p, np.random.default_rng(5))
    first = c.side
    q = math.pi / 4

    def step(t, odour, x, y, yaw):
        # the wind comes from +x of the odometry frame: robot-frame direction = -yaw
        return c.step(t, -yaw, odour, (x, y, yaw))

    step(0.0, ODOUR, 0.0, 0.0, first * q)
    assert c.mode == 'in_plume'
    v, omega = step(0.1, ODOUR, 0.0, 0.0, first * q)
    assert v == pytest.approx(0.1) and omega == pytest.approx(0.0, abs=1e-9)
    # lost (0.6 s > 0.5 s since the last detection): turn to the other side of the wind
    v, omega = step(0.7, NONE, 0.05, 0.05 * first, first * q)
    assert c.mode == 'cast' and c.side == -first
    assert omega == pytest.approx(-first * 1.0)            # error pi/2, saturated turn
    # back in the plume on the new leg, then lost again: counter-turn back
    step(1.0, ODOUR, 0.1, 0.0, -first * q)
    assert c.side == -first
    step(1.6, NONE, 0.1, 0.0, -first * q)
    assert c.side == first


def test_first_cast_side_is_seeded():
    sides = []
    for seed in range(20):
        a, b = make_controller('surge_cast', seed=seed), make_controller('surge_cast', seed=seed)
        for c in (a, b):
            c.step(0.0, 0.0, ODOUR, (0.0, 0.0, 0.0))
            c.step(2.0, 0.0, NONE, (0.0, 0.0, 0.0))
        assert a.zigzag.side == b.zigzag.side
        sides.append(a.zigzag.side)
    assert set(sides) == {-1, 1}


def test_unknown_method_and_bad_parameters_are_rejected():
    with pytest.raises(ValueError, match='unknown baseline'):
        make_controller('spiral')
    with pytest.raises(ValueError, match='casting_angle'):
        make_controller('casting', BaselineParams(casting_angle=2.0))


def test_dead_reckoning_hand_computed():
    odo = DeadReckoning(0.1)
    assert odo.update(1.0, 1.0) == pytest.approx((1.0, 0.0, 0.0))
    x, y, yaw = odo.update(-0.05, 0.05)                 # turn on the spot by 1 rad
    assert (x, y) == pytest.approx((1.0, 0.0)) and yaw == pytest.approx(1.0)
    x, y, _ = odo.update(0.5, 0.5)
    assert (x, y) == pytest.approx((1.0 + 0.5 * math.cos(1.0), 0.5 * math.sin(1.0)))


def test_upwind_agent_closes_the_loop_on_the_plume_axis():
    """In the tunnel, started on the plume axis, pure upwind ends on the source line."""
    from plume_sim.core.headless import HeadlessRunner
    from plume_sim.core.scenarios import build
    from plume_sim.core.world import World
    from sensor_drivers.core import BaselineSubtractor, OdourSensorModel, WindSensorModel

    cfg = build('wind_tunnel')
    source = np.asarray(cfg['source']['position'])
    world = World.from_config(cfg, [{'name': 'k1', 'platform': 'khepera3',
                                     'start': {'x': 8.0, 'y': source[1], 'yaw': 0.3}}], 4)
    rng = np.random.default_rng(4)
    agent = BaselineAgent('k1', make_controller('upwind', seed=4), WindSensorModel(rng),
                          OdourSensorModel(rng, 0.1), BaselineSubtractor(0.0))
    runner = HeadlessRunner(world)
    runner.add(agent)
    t_end = runner.run(200.0, stop=lambda w: w.pose('k1')[0] >= source[0] - 0.1)
    pose = world.pose('k1')
    assert agent.controller.mode == 'upwind'
    assert pose[0] >= source[0] - 0.1
    assert abs(pose[1] - source[1]) < 0.1
    # it waited for the plume (~5.7 m at 1 m/s) and then drove at about 0.1 m/s
    assert 5.6 / 0.1 + 3.0 < t_end < 5.6 / 0.1 + 20.0

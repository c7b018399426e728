"""Baseline controllers against hand-computed behaviour (surge when odour, cast when lost)."""

import math

import numpy as np
import pytest

from formation_control.core.baselines import (baseline_from_parameters, BaselineCore,
                                              BaselineParams, CastingController,
                                              DeadReckoning, make_controller, METHODS,
                                              NODE_PARAMETERS, params_from_mapping,
                                              STATUS_MODES, SurgeCastController,
                                              UpwindController)
from formation_control.core.modes import MODE_FINDING, MODE_PARKED, MODE_TRACING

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


@pytest.mark.parametrize('method', METHODS)
def test_event_form_equals_the_functional_form(method):
    """BaselineCore fed readings at the control instants gives the commands of .step()."""
    rng = np.random.default_rng(11)
    core = BaselineCore(method, BaselineParams(), seed=3, axle_length=0.0841)
    controller = make_controller(method, BaselineParams(), seed=3)
    odometry = DeadReckoning(0.0841)
    behaviours = set()
    for k in range(400):
        t = 0.1 * k
        left, right = rng.uniform(0.0, 0.012, size=2)
        wind = float(rng.normal(0.3 * math.sin(0.05 * k), 0.1))
        odour = ODOUR if (k // 40) % 2 == 0 and k > 15 else float(rng.uniform(0.0, 40.0))
        core.add_odometry(left, right, t)
        core.add_wind(wind, t)
        core.add_odour(odour, t)
        out = core.step(t)
        expected = controller.step(t, wind, odour, odometry.update(left, right))
        assert (out.linear_velocity, out.angular_velocity) == expected, (k, method)
        assert out.behaviour == controller.mode
        behaviours.add(out.behaviour)
    assert len(behaviours) >= 2, behaviours      # the script exercised a mode change


def test_a_detection_between_control_instants_is_kept():
    """A 20 Hz odour stream on a 10 Hz controller: a single-sample puff still counts."""
    core = BaselineCore('surge_cast', BaselineParams(lost_time=1.0))
    core.add_wind(0.0, 0.0)
    core.add_odour(NONE, 0.0)
    assert core.step(0.0).behaviour == 'search'
    core.add_odour(ODOUR, 0.05)                  # the puff, between two control instants
    core.add_odour(NONE, 0.1)                    # the latest reading is below the threshold
    out = core.step(0.1)
    assert out.behaviour == 'surge' and out.mode == MODE_TRACING
    assert out.linear_velocity == pytest.approx(0.1) and out.angular_velocity == 0.0
    # 1 s after the puff (not after the last step) the plume is lost
    core.add_odour(NONE, 1.0)
    assert core.step(1.0).behaviour == 'surge'
    core.add_odour(NONE, 1.1)
    assert core.step(1.1).behaviour == 'cast'


def test_no_command_before_the_first_wind_reading():
    core = BaselineCore('surge_cast')
    core.add_odour(ODOUR, 0.0)
    out = core.step(0.0)
    assert (out.linear_velocity, out.angular_velocity) == (0.0, 0.0)
    assert math.isnan(out.status.wind_direction)


def test_status_reports_modes_and_the_robot_frame_wind():
    core = BaselineCore('upwind', robot_id='k1')
    core.add_odometry(-0.0841 * 0.25, 0.0841 * 0.25)    # turn on the spot by +0.5 rad
    core.add_wind(0.2, 0.0)                               # upwind 0.7 rad in the odom frame
    out = core.step(0.0)
    assert out.behaviour == 'wait' and out.mode == MODE_PARKED
    assert out.status.robot_id == 'k1'
    assert out.status.wind_direction == pytest.approx(0.2)
    core.add_odour(ODOUR, 0.1)
    out = core.step(0.1)
    assert out.behaviour == 'upwind' and out.mode == MODE_TRACING
    assert out.status.max_filtered_odour == ODOUR
    # heading error 0.2 rad -> omega 0.4 rad/s towards the wind
    assert out.angular_velocity == pytest.approx(0.4)
    assert out.status.angular_velocity == out.angular_velocity
    assert STATUS_MODES['search'] == MODE_FINDING == STATUS_MODES['cast']


def test_parameters_from_a_flat_mapping():
    """The node's parameter names build the core; other keys are ignored like rcl does."""
    values = {'method': 'casting', 'speed': 0.08, 'lost_time': 2, 'control_period': 0.05,
              'seed': 1002, 'robot_id': 'k7', 'axle_length': 0.1054,
              'mission_platform': 'khepera3', 'team': ['k7']}
    core, period = baseline_from_parameters(values)
    assert isinstance(core.controller, CastingController)
    assert core.params.speed == 0.08 and core.params.lost_time == 2.0
    assert period == 0.05 and core.robot_id == 'k7'
    assert core.odometry.wheel_base == 0.1054
    # the seed reaches the controller's stream
    assert core.controller.side == make_controller('casting', seed=1002).side
    params, extras = params_from_mapping({})
    assert params == BaselineParams()
    assert set(extras) == set(NODE_PARAMETERS)


@pytest.mark.parametrize('values, words', [
    ({'method': 'spiral'}, 'node.method: unknown baseline'),
    ({'speed': 'fast'}, 'node.speed: expected a number'),
    ({'seed': 1.5}, 'node.seed: expected an integer'),
    ({'cast_distance': -1.0}, 'node.cast_distance must be > 0'),
    ({'control_period': 0.0}, 'node.control_period: must be > 0'),
])
def test_bad_parameters_name_the_field(values, words):
    with pytest.raises(ValueError, match=words):
        baseline_from_parameters(values, where='node')


def test_readme_lists_every_baseline_parameter():
    """The baseline_node parameter table documents every declared parameter."""
    import dataclasses
    import pathlib
    text = (pathlib.Path(__file__).resolve().parents[1] / 'README.md').read_text()
    table = text.split('### Parameters of `baseline_node`')[1]
    names = [f.name for f in dataclasses.fields(BaselineParams)] + list(NODE_PARAMETERS)
    missing = [name for name in names if f'| `{name}` |' not in table]
    assert not missing, missing


def test_runner_adapter_takes_samples_like_the_node():
    """BaselineRunner: samples with message fields in, twist and status out, as the node."""
    from types import SimpleNamespace

    from formation_control.core.baselines import BaselineRunner
    runner = BaselineRunner.from_parameters({'method': 'upwind', 'control_period': 0.05,
                                             'team': ['k1']}, 'k1')
    assert runner.period == 0.05 and runner.core.robot_id == 'k1'
    assert runner.mode == MODE_PARKED and not runner.declared
    runner.on_wheels(0.0, 0.0, 0.0)
    runner.on_wind(SimpleNamespace(direction=-0.3), 0.0)
    runner.on_odour(ODOUR, True, 0.0)
    command = runner.step(0.0)
    v, omega, vertical = command['twist']
    assert omega == pytest.approx(-0.6) and v == pytest.approx(0.1 * math.cos(0.3))
    assert vertical == 0.0
    assert command['status'].mode == runner.mode == MODE_TRACING

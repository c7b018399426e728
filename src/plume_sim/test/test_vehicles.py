"""Vehicle models: exact differential-drive arcs, limits, flyer range, MEDUSA force balance."""

import math

import numpy as np
import pytest

from plume_sim.core.vehicles import (DifferentialDrive, FlyingProxy, KHEPERA3, KHEPERA4, Medusa,
                                     MedusaParams, make_vehicle, Unicycle, wrap_angle)


def still(points, t):
    """No current."""
    return np.zeros((len(points), 3))


def test_differential_drive_arc_is_exact():
    """Constant (v, omega) moves the robot on the circle of radius v / omega, at any step."""
    for dt in (0.008, 0.032, 0.5):
        robot = DifferentialDrive('k1', 'khepera4', (1.0, 2.0, 0.0, 0.3), KHEPERA4,
                                  quantise_encoders=False)
        robot.command_twist(0.1, 0.5)
        steps = int(round(4.0 / dt))
        for k in range(steps):
            robot.step(k * dt, dt, still)
        t = steps * dt
        # centre of the circle: left of the start heading at distance R = 0.2 m
        radius = 0.2
        cx, cy = 1.0 - radius * math.sin(0.3), 2.0 + radius * math.cos(0.3)
        yaw = 0.3 + 0.5 * t
        assert robot.x == pytest.approx(cx + radius * math.sin(yaw), abs=1e-12)
        assert robot.y == pytest.approx(cy - radius * math.cos(yaw), abs=1e-12)
        assert robot.yaw == pytest.approx(wrap_angle(yaw), abs=1e-12)
        left, right = robot.wheel_increments()
        half = KHEPERA4.wheel_base / 2
        assert left == pytest.approx((0.1 - 0.5 * half) * t, abs=1e-12)
        assert right == pytest.approx((0.1 + 0.5 * half) * t, abs=1e-12)
        assert robot.wheel_increments() == (0.0, 0.0)


def test_wheel_speed_limit_keeps_curvature():
    """Saturation scales both wheels alike: the path curvature omega / v is kept."""
    robot = DifferentialDrive('k1', 'khepera3', (0, 0, 0, 0), KHEPERA3)
    left, right = robot.wheel_speeds(1.0, 4.0)
    assert max(abs(left), abs(right)) == pytest.approx(KHEPERA3.max_wheel_speed)
    v, omega = (left + right) / 2, (right - left) / KHEPERA3.wheel_base
    assert omega / v == pytest.approx(4.0)


def test_encoder_increments_are_quantised_to_pulses():
    """Khepera III increments are whole 1/22 mm pulses and never drift from the true travel."""
    robot = DifferentialDrive('k1', 'khepera3', (0, 0, 0, 0), KHEPERA3)
    robot.command_twist(0.0123, 0.0)
    pulse = 1e-3 / 22.0
    total = 0.0
    for k in range(100):
        robot.step(k * 0.032, 0.032, still)
        left, _ = robot.wheel_increments()
        assert left / pulse == pytest.approx(round(left / pulse), abs=1e-6)
        total += left
    assert abs(total - 0.0123 * 3.2) < pulse


def test_flyer_height_stays_in_the_traversing_range():
    """The flying proxy climbs at the speed limit and stops at 0.53 m, descends to 0.23 m."""
    flyer = FlyingProxy('f1', 'flyer', (0, 0, 0.0, 0))
    assert flyer.z == pytest.approx(0.23)
    flyer.command_twist(0.0, 0.0, 1.0)          # saturates at 0.1 m/s
    for k in range(10):
        flyer.step(k * 0.1, 0.1, still)
    assert flyer.z == pytest.approx(0.33)
    for k in range(100):
        flyer.step(k * 0.1, 0.1, still)
    assert flyer.z == pytest.approx(0.53)
    flyer.command_twist(0.05, 0.0, -0.1)
    for k in range(100):
        flyer.step(k * 0.1, 0.1, still)
    assert flyer.z == pytest.approx(0.23)
    assert flyer.x == pytest.approx(0.5)


def test_medusa_open_loop_surge_matches_force_balance():
    """Equal thrust: steady u solves d_u(u) u = tau_u, i.e. 27.5 u^2 = 2 c (45 p)^2 (7.4)."""
    p = MedusaParams()
    for percent in (30.0, 60.0, 100.0):
        boat = Medusa('a', 'medusa', (0, 0, 0, 0))
        boat.command_thrusters(percent, percent)
        for k in range(int(60 / 0.032)):
            boat.step(k * 0.032, 0.032, still)
        tau_u = 2 * p.thrust_coefficient * (45.0 * percent) ** 2
        assert boat.u == pytest.approx(math.sqrt(tau_u / p.x_uu), rel=1e-4)
        assert abs(boat.v) < 1e-9 and abs(boat.r) < 1e-9
    # 100 % on both: the open-loop top speed sqrt(72 / 27.5), about 1.62 m/s
    # (docs/sources.md#medusa-model)
    assert boat.u == pytest.approx(1.618, abs=0.005)


def test_medusa_dead_zone_and_differential_thrust_turns_left():
    """Below 8.6 % nothing moves; more right thrust yaws the vehicle counter-clockwise."""
    boat = Medusa('a', 'medusa', (0, 0, 0, 0))
    boat.command_thrusters(8.0, 8.0)
    for k in range(100):
        boat.step(k * 0.032, 0.032, still)
    assert boat.u == 0.0
    boat.command_thrusters(20.0, 60.0)
    for k in range(300):
        boat.step(k * 0.032, 0.032, still)
    assert boat.r > 0.1 and boat.yaw != 0.0


def test_medusa_thruster_delay_and_lag():
    """No thrust before the 0.345 s delay; then a first-order rise with pole 7.21 rad/s."""
    boat = Medusa('a', 'medusa', (0, 0, 0, 0))
    boat.command_thrusters(100.0, 100.0)
    boat.step(0.0, 0.34, still)
    assert np.all(boat.thrust == 0.0)
    boat.step(0.34, 0.005 + 0.5, still)
    # 0.5 s after the delay the lagged command is 1 - exp(-7.2115 * 0.5) = 97.3 %
    expected = 1.77778e-6 * (45.0 * 100.0 * (1 - math.exp(-7.2115 * 0.5))) ** 2
    assert boat.thrust[0] == pytest.approx(expected, rel=0.02)


def test_medusa_inner_loops_track_speed_and_heading():
    """Speed and heading references are reached (within 2 % and 1 degree) in 60 s."""
    boat = Medusa('a', 'medusa', (0, 0, 0, 0))
    boat.command_reference(0.5, math.radians(120.0))
    for k in range(int(90 / 0.032)):
        boat.step(k * 0.032, 0.032, still)
    assert boat.u == pytest.approx(0.5, rel=0.02)
    assert math.degrees(wrap_angle(boat.yaw - math.radians(120.0))) == pytest.approx(0, abs=1.0)
    assert np.linalg.norm(boat.velocity()[:2]) == pytest.approx(0.5, rel=0.03)


def test_medusa_drifts_with_the_current():
    """An idle MEDUSA is carried by the current (7.1-7.2 plus current)."""
    boat = Medusa('a', 'medusa', (0, 0, 0, 0))

    def current(points, t):
        return np.tile([-0.05, 0.0, 0.0], (len(points), 1))
    for k in range(100):
        boat.step(k * 0.1, 0.1, current)
    assert boat.x == pytest.approx(-0.5)


def test_unicycle_follows_11_4():
    """Speed and heading inputs: x_dot = v cos(psi), y_dot = v sin(psi)."""
    u = Unicycle('u', 'unicycle', (0, 0, 0, 0))
    u.command_reference(0.5, math.pi / 3)
    for k in range(10):
        u.step(k, 1.0, still)
    assert u.x == pytest.approx(5.0 * math.cos(math.pi / 3))
    assert u.y == pytest.approx(5.0 * math.sin(math.pi / 3))
    limited = Unicycle('u', 'unicycle', (0, 0, 0, 0), max_turn_rate=0.1)
    limited.command_reference(0.0, 1.0)
    limited.step(0.0, 1.0, still)
    assert limited.yaw == pytest.approx(0.1)


def test_make_vehicle_rejects_unknown_platform_and_options():
    """Unknown platforms and options are named."""
    with pytest.raises(ValueError, match='rover'):
        make_vehicle('x', 'rover', (0, 0, 0, 0))
    with pytest.raises(ValueError, match='wheel_sise'):
        make_vehicle('x', 'khepera4', (0, 0, 0, 0), {'wheel_sise': 1})
    with pytest.raises(ValueError, match='pose'):
        make_vehicle('x', 'khepera4', (0, 0, 0))
    with pytest.raises(ValueError, match='max_wheel_speed'):
        make_vehicle('x', 'khepera4', (0, 0, 0, 0), {'max_wheel_speed': 'fast'})
    with pytest.raises(ValueError, match='z_limits'):
        make_vehicle('f', 'flyer', (0, 0, 0, 0), {'z_limits': 0.5})
    slow = make_vehicle('x', 'khepera4', (0, 0, 0, 0), {'max_wheel_speed': 0.1})
    assert slow.geometry.max_wheel_speed == 0.1


def test_medusa_steady_state_and_delay_do_not_depend_on_the_step():
    """Same speed response for world steps of 8, 32 and 64 ms (delay line in time)."""
    speeds = []
    for dt in (0.008, 0.032, 0.064):
        boat = Medusa('a', 'medusa', (0, 0, 0, 0))
        boat.command_thrusters(60.0, 60.0)
        t = 0.0
        while t < 0.3 - 1e-9:
            boat.step(t, dt, still)
            t += dt
        assert boat.u == 0.0                      # still inside the 0.345 s delay
        while t < 5.0 - 1e-9:
            boat.step(t, dt, still)
            t += dt
        speeds.append(boat.u)
    assert max(speeds) - min(speeds) < 0.01 * max(speeds)


def test_capabilities_are_declared_by_the_vehicle_classes():
    """Each platform's class says which commands it takes and which outputs the world gives."""
    from plume_sim.core.vehicles import PLATFORM_CLASSES, PLATFORMS
    assert set(PLATFORM_CLASSES) == set(PLATFORMS)
    table = {platform: tuple(name for name in ('accepts_twist', 'accepts_reference',
                                               'has_wheel_encoders', 'has_navigation',
                                               'has_modem')
                             if getattr(make_vehicle('r', platform, (0, 0, 0, 0)), name))
             for platform in PLATFORMS}
    assert table == {
        'khepera3': ('accepts_twist', 'has_wheel_encoders'),
        'khepera4': ('accepts_twist', 'has_wheel_encoders'),
        'flyer': ('accepts_twist', 'has_wheel_encoders', 'has_navigation'),
        'medusa': ('accepts_reference', 'has_navigation', 'has_modem'),
        'unicycle': ('accepts_twist', 'accepts_reference', 'has_navigation', 'has_modem')}
    # a capability means the command is taken; its absence means it is refused
    for platform in PLATFORMS:
        vehicle = make_vehicle('r', platform, (0, 0, 0, 0))
        for capable, command in ((vehicle.accepts_twist, lambda: vehicle.command_twist(0, 0)),
                                 (vehicle.accepts_reference,
                                  lambda: vehicle.command_reference(0, 0))):
            if capable:
                command()
            else:
                with pytest.raises(ValueError):
                    command()

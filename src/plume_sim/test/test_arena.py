"""Walls for the robots (plume_sim.core.arena) and their one call in World.step."""

import numpy as np
import pytest

from plume_sim.core.arena import confine, inside_bounds
from plume_sim.core.vehicles import make_vehicle
from plume_sim.core.world import World

ARENA = (np.array([0.0, 0.0, 0.0]), np.array([14.5, 3.5, 1.6]))


def test_inside_bounds_keeps_the_footprint_in():
    assert inside_bounds(ARENA, 0.1) == pytest.approx((0.1, 0.1, 14.4, 3.4))
    assert inside_bounds(ARENA, 5.0)[1] == inside_bounds(ARENA, 5.0)[3] == 1.75


def test_confine_puts_a_body_back_and_stops_it_into_the_wall():
    robot = make_vehicle('k1', 'khepera3', (5.0, 3.49, 0.0, 0.0), {})
    robot._velocity[:] = (0.1, 0.2, 0.0, 0.0)
    assert confine([robot], ARENA) == ['k1']
    assert robot.y == pytest.approx(3.5 - robot.radius) and robot.x == 5.0
    assert robot.velocity()[1] == 0.0 and robot.velocity()[0] == 0.1
    assert confine([robot], ARENA) == []             # against the wall, inside: untouched


def test_a_robot_driving_at_a_wall_stays_inside():
    world = World.from_config({'scenario': 'wind_tunnel'}, robots=[
        {'name': 'k1', 'platform': 'khepera3', 'start': {'x': 5.0, 'y': 3.0, 'yaw': 1.5708}}])
    for _ in range(400):                              # 12.8 s at 0.1 m/s: 1.3 m past the wall
        world.command_twist('k1', 0.1, 0.0)
        world.step()
    radius = world.vehicles['k1'].radius
    assert world.pose('k1')[1] == pytest.approx(3.5 - radius)
    assert 4.9 < world.pose('k1')[0] < 5.1

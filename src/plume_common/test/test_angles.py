"""wrap_angle edge cases and the yaw <-> quaternion pair."""

import math
from types import SimpleNamespace

import pytest

from plume_common.angles import quaternion_from_yaw, wrap_angle, yaw_from_quaternion


@pytest.mark.parametrize('angle, expected', [
    (math.pi, math.pi),
    (-math.pi, math.pi),                 # the closed end is +pi
    (3 * math.pi, math.pi),
    (-3 * math.pi, math.pi),
    (2 * math.pi, 0.0),
    (3 * math.pi / 2, -math.pi / 2),
    (-3 * math.pi / 2, math.pi / 2),
    (0.1 + 4 * math.pi, 0.1),
    (0.0, 0.0),
])
def test_wrap_angle_values(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected, abs=1e-12)


def test_wrap_angle_ends_are_exact():
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angle(3 * math.pi) == math.pi
    assert wrap_angle(-3 * math.pi) == math.pi
    just_inside = math.nextafter(-math.pi, 0.0)
    assert wrap_angle(just_inside) == just_inside


@pytest.mark.parametrize('angle', [1e-300, -1e-300, 0.5, -2.9, 3.14159])
def test_wrap_angle_leaves_angles_in_range_unchanged_to_the_bit(angle):
    assert wrap_angle(angle) == angle


@pytest.mark.parametrize('angle', [-50.0, -7.0, -1.0, 2.5, 9.0, 1000.0])
def test_wrap_angle_keeps_the_direction(angle):
    wrapped = wrap_angle(angle)
    assert -math.pi < wrapped <= math.pi
    assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-9)
    assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-9)


@pytest.mark.parametrize('yaw', [0.0, 0.3, -1.2, math.pi / 2, -3.0, math.pi])
def test_quaternion_round_trip(yaw):
    x, y, z, w = quaternion_from_yaw(yaw)
    assert (x, y) == (0.0, 0.0)
    assert z * z + w * w == pytest.approx(1.0)
    assert yaw_from_quaternion(SimpleNamespace(x=x, y=y, z=z, w=w)) == pytest.approx(yaw)


def test_yaw_of_a_tilted_quaternion_is_the_zyx_yaw():
    # rotation of 90 deg about x, then yaw 0.5: yaw must ignore the roll
    half = math.pi / 4
    roll = (math.sin(half), 0.0, 0.0, math.cos(half))
    z, w = math.sin(0.25), math.cos(0.25)
    # q = q_yaw * q_roll
    q = SimpleNamespace(x=w * roll[0], y=z * roll[0], z=z * roll[3], w=w * roll[3])
    assert yaw_from_quaternion(q) == pytest.approx(0.5)

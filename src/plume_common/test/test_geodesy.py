"""Local tangent-plane conversions and compass headings."""

import math

import pytest

from plume_common.geodesy import (compass_from_enu_heading, EARTH_RADIUS,
                                  enu_heading_from_compass, enu_to_geodetic, geodetic_to_enu)


@pytest.mark.parametrize('x, y, lat0, lon0', [(100.0, 200.0, 38.7, -9.3), (-350.0, 12.5, 0.0, 0.0),
                                              (0.0, -80.0, -45.0, 170.0)])
def test_round_trip(x, y, lat0, lon0):
    lat, lon = enu_to_geodetic(x, y, lat0, lon0)
    assert geodetic_to_enu(lat, lon, lat0, lon0) == pytest.approx((x, y), abs=1e-6)


def test_one_degree_of_latitude():
    metres = math.radians(1.0) * EARTH_RADIUS
    assert enu_to_geodetic(0.0, metres, 0.0, 0.0) == pytest.approx((1.0, 0.0))
    # a degree of longitude shrinks with cos(latitude)
    assert geodetic_to_enu(60.0, 1.0, 60.0, 0.0)[0] == pytest.approx(metres / 2.0)


@pytest.mark.parametrize('compass, yaw', [(0.0, math.pi / 2), (90.0, 0.0), (180.0, -math.pi / 2),
                                          (270.0, math.pi), (360.0, math.pi / 2)])
def test_compass_to_enu(compass, yaw):
    assert enu_heading_from_compass(compass) == pytest.approx(yaw, abs=1e-12)


@pytest.mark.parametrize('compass', [0.0, 10.0, 135.0, 359.5])
def test_compass_round_trip(compass):
    assert compass_from_enu_heading(enu_heading_from_compass(compass)) == pytest.approx(compass)
    assert 0.0 <= compass_from_enu_heading(-7.0) < 360.0

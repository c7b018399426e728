"""Local tangent-plane geodesy: ENU metres <-> latitude/longitude, compass <-> ENU yaw.

The missions span a few hundred metres, so an equirectangular projection about a mission
origin (latitude/longitude in degrees) is adequate (< 1 cm error); x is east, y north (m).
"""

from __future__ import annotations

import math
from typing import Tuple

from plume_common.angles import wrap_angle

EARTH_RADIUS = 6378137.0  # m, WGS-84 equatorial radius (local tangent-plane conversion)


def enu_to_geodetic(x: float, y: float, origin_lat_deg: float,
                    origin_lon_deg: float) -> Tuple[float, float]:
    """Convert local ENU metres to latitude/longitude on a local tangent plane.

    Parameters
    ----------
    x, y : float
        East and north offsets from the origin (m).
    origin_lat_deg, origin_lon_deg : float
        Latitude and longitude of the origin (deg).

    Returns
    -------
    tuple of float
        ``(latitude, longitude)`` in deg.
    """
    lat = origin_lat_deg + math.degrees(y / EARTH_RADIUS)
    east_radius = EARTH_RADIUS * math.cos(math.radians(origin_lat_deg))
    lon = origin_lon_deg + math.degrees(x / east_radius)
    return lat, lon


def geodetic_to_enu(lat_deg: float, lon_deg: float, origin_lat_deg: float,
                    origin_lon_deg: float) -> Tuple[float, float]:
    """Inverse of :func:`enu_to_geodetic`.

    Parameters
    ----------
    lat_deg, lon_deg : float
        Latitude and longitude of the point (deg).
    origin_lat_deg, origin_lon_deg : float
        Latitude and longitude of the origin (deg).

    Returns
    -------
    tuple of float
        ``(x east, y north)`` in m.
    """
    y = math.radians(lat_deg - origin_lat_deg) * EARTH_RADIUS
    x = math.radians(lon_deg - origin_lon_deg) * EARTH_RADIUS * math.cos(
        math.radians(origin_lat_deg))
    return x, y


def enu_heading_from_compass(compass_deg: float) -> float:
    """Convert a compass heading to an ENU yaw.

    Parameters
    ----------
    compass_deg : float
        Heading in deg, clockwise from north.

    Returns
    -------
    float
        Yaw in rad, counter-clockwise from east, in (-pi, pi].
    """
    return wrap_angle(math.radians(90.0 - compass_deg))


def compass_from_enu_heading(yaw: float) -> float:
    """Convert an ENU yaw to a compass heading.

    Parameters
    ----------
    yaw : float
        Yaw in rad, counter-clockwise from east.

    Returns
    -------
    float
        Heading in deg, clockwise from north, in [0, 360).
    """
    return (90.0 - math.degrees(yaw)) % 360.0

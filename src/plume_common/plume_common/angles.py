"""Angle wrapping and planar rotations as quaternions (rad, REP-103 axes)."""

from __future__ import annotations

import math
from typing import Any, Tuple

import numpy as np


def wrap_angle(angle: float) -> float:
    """Wrap an angle to (-pi, pi].

    ``math.remainder`` is exact (no rounding in the subtraction of the multiple of 2 pi), so an
    angle already in (-pi, pi) comes back unchanged to the bit, and -pi maps to pi.

    Parameters
    ----------
    angle : float
        Angle in rad (any finite value).

    Returns
    -------
    float
        The same direction in (-pi, pi] rad.
    """
    wrapped = math.remainder(float(angle), 2.0 * math.pi)
    if wrapped <= -math.pi:
        wrapped += 2.0 * math.pi
    return wrapped


def wrap_angles(angles: Any) -> np.ndarray:
    """Wrap every angle of an array to (-pi, pi] with :func:`wrap_angle` (the same values).

    Parameters
    ----------
    angles : array_like
        Angles in rad (finite).
    """
    return np.vectorize(wrap_angle, otypes=[float])(np.asarray(angles, dtype=float))


def yaw_from_quaternion(q: Any) -> float:
    """Return the yaw (rad, rotation about z, in [-pi, pi]) of a quaternion.

    Parameters
    ----------
    q : Any
        An object with ``x``, ``y``, ``z``, ``w`` attributes, e.g. geometry_msgs/Quaternion.

    Returns
    -------
    float
        Yaw in rad (ZYX Euler convention).
    """
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quaternion_from_yaw(yaw: float) -> Tuple[float, float, float, float]:
    """Return ``(x, y, z, w)`` of the rotation by ``yaw`` (rad) about z.

    Parameters
    ----------
    yaw : float
        Rotation about z in rad.

    Returns
    -------
    tuple of float
        Quaternion components ``(x, y, z, w)``.
    """
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)

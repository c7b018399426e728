"""Differential-drive dead reckoning from wheel increments (ROS-free).

One implementation for every user: the single-robot baselines' odometry and the Khepera base
driver's ``<robot>/odom -> <robot>/base_link`` transform on hardware.
"""

from __future__ import annotations

import math
from typing import Sequence, Tuple

from plume_common.angles import wrap_angle


class DeadReckoning:
    """Differential-drive odometry from wheel increments (odometry frame = start pose).

    Parameters
    ----------
    wheel_base : float
        m, distance between the wheels (Khepera III 0.0841 m), l of (17.1).
    pose : sequence of 3 float
        (x m, y m, yaw rad) to start from (default the origin).
    """

    def __init__(self, wheel_base: float, pose: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        if not wheel_base > 0:
            raise ValueError(f'wheel_base must be > 0 m, got {wheel_base!r}')
        self.wheel_base = float(wheel_base)
        self.x, self.y, self.yaw = (float(v) for v in pose)

    @property
    def pose(self) -> Tuple[float, float, float]:
        """Return the current (x m, y m, yaw rad) in the odometry frame."""
        return self.x, self.y, self.yaw

    def update(self, left: float, right: float) -> Tuple[float, float, float]:
        """Integrate (left, right) wheel travel in m; return the new (x, y, yaw).

        Midpoint (second-order Runge-Kutta) integration of the unicycle kinematics; the yaw
        increment is the odometry input of (17.1), (delta_r - delta_l) / l.
        """
        if not (math.isfinite(left) and math.isfinite(right)):
            return self.x, self.y, self.yaw   # refused: the pose keeps its last good value
        ds = 0.5 * (left + right)
        dyaw = (right - left) / self.wheel_base          # (17.1) odometry term
        mid = self.yaw + 0.5 * dyaw
        x, y = self.x + ds * math.cos(mid), self.y + ds * math.sin(mid)
        if math.isfinite(x) and math.isfinite(y):
            self.x, self.y = x, y
            self.yaw = wrap_angle(self.yaw + dyaw)
        return self.x, self.y, self.yaw

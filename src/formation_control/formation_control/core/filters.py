"""Sensing filter of the tracer (17.1.1): the wind-direction Kalman filter.

The odour max filter of 17.1.1 is :class:`plume_common.filters.SlidingMaxFilter`.
"""

from __future__ import annotations

import math
from typing import Optional

from plume_common.angles import wrap_angle


class WindKalmanFilter:
    """Scalar Kalman filter of the wind direction in the robot frame, (17.1)-(17.2).

    Process model ``theta_k = theta_{k-1} - (delta_r - delta_l) / l + w_k`` and observation
    ``z_k = theta_k + n_k``; angles are wrapped to (-pi, pi] and the innovation is wrapped so
    the estimate crosses +-pi smoothly.

    Deviation: (17.1) prints the odometry input as ``+[1/l, -1/l][delta_r, delta_l]``. A
    counter-clockwise rotation of the robot by ``(delta_r - delta_l) / l`` turns a fixed
    world direction *clockwise* in the robot frame, so the physically consistent input has a
    minus sign; we use it (the thesis' sign is right only for a clockwise-positive angle).

    Parameters
    ----------
    axle_length : float
        l, distance between the wheels, m (Khepera III: 0.0884 m).
    process_variance : float
        Variance of w_k per second of elapsed time, rad^2/s.
    measurement_variance : float
        Variance of n_k, rad^2 (used when a reading carries no variance of its own).
    initial_variance : float
        Variance of the first estimate, rad^2.
    """

    def __init__(self, axle_length: float, process_variance: float,
                 measurement_variance: float, initial_variance: float = math.pi ** 2) -> None:
        if axle_length <= 0.0:
            raise ValueError(f'axle_length must be > 0 m, got {axle_length}')
        if process_variance < 0.0 or measurement_variance <= 0.0:
            raise ValueError('wind filter variances must be process >= 0, measurement > 0')
        self.axle_length = float(axle_length)
        self.process_variance = float(process_variance)
        self.measurement_variance = float(measurement_variance)
        self.initial_variance = float(initial_variance)
        self.estimate: Optional[float] = None
        self.variance = self.initial_variance
        #: inputs refused because they (or the state they would give) are not finite
        self.rejected = 0

    def _refuse(self) -> bool:
        self.rejected += 1
        return False

    def predict(self, right_increment: float, left_increment: float, dt: float) -> bool:
        """Propagate with the wheel increments since the last prediction, (17.1).

        Parameters
        ----------
        right_increment, left_increment : float
            delta_r, delta_l: travel of the right and left wheels, m.
        dt : float
            Elapsed time, s (scales the process noise).

        Returns
        -------
        bool
            False, the state unchanged and the refusal counted in :attr:`rejected`, when an
            input or the propagated state is not finite.
        """
        if not (math.isfinite(right_increment) and math.isfinite(left_increment)
                and math.isfinite(dt)):
            return self._refuse()
        if self.estimate is None:
            return True
        rotation = (right_increment - left_increment) / self.axle_length
        estimate = wrap_angle(self.estimate - rotation)  # (17.1), sign see class doc
        variance = self.variance + self.process_variance * max(dt, 0.0)
        if not (math.isfinite(estimate) and math.isfinite(variance)):
            return self._refuse()
        self.estimate, self.variance = estimate, variance
        return True

    def update(self, measured_direction: float,
               measurement_variance: Optional[float] = None) -> float:
        """Correct with one wind-direction observation z_k, (17.2).

        Parameters
        ----------
        measured_direction : float
            z_k, direction the wind comes from in the robot frame, rad.
        measurement_variance : float, optional
            Variance of this reading, rad^2 (default: the filter's).

        Returns
        -------
        float or None
            The new estimate theta_k, rad (the previous one, None before the first, when the
            observation or its variance is not finite: refused and counted in
            :attr:`rejected`).
        """
        r = self.measurement_variance if not measurement_variance else measurement_variance
        if not (math.isfinite(measured_direction) and math.isfinite(r) and r > 0.0):
            self._refuse()
            return self.estimate
        if self.estimate is None:
            self.estimate = wrap_angle(measured_direction)
            self.variance = r
            return self.estimate
        innovation = wrap_angle(measured_direction - self.estimate)  # (17.2) z_k - theta_k
        gain = self.variance / (self.variance + r)
        estimate = wrap_angle(self.estimate + gain * innovation)
        variance = (1.0 - gain) * self.variance
        if not (math.isfinite(estimate) and math.isfinite(variance)):
            self._refuse()
            return self.estimate
        self.estimate, self.variance = estimate, variance
        return self.estimate

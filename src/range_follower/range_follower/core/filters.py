"""Practical layer filters of thesis 11.2: hybrid Kalman filters and the outlier gate.

- :class:`RangeKalmanFilter` turns the discrete acoustic ranges into a continuous estimate
  (11.39-11.41): a constant-velocity model predicted to any time, updated when a range
  arrives.
- :class:`CircularKalmanFilter` is the same filter on a circular quantity, used for the
  piggybacked leader headings (11.2.3).
- :class:`OutlierGate` is the sliding-window gate of (11.42)-(11.43).
- :class:`RobustRangeEstimator` (beyond the thesis) wraps one range filter and its gate with an
  innovation gate bounded by the filter's covariance and a re-acquisition of the range from
  mutually consistent measurements (after a long gap, or when the gate keeps rejecting).

The 4 s sliding max filter of the odour (24.1) is :class:`plume_common.filters.SlidingMaxFilter`,
shared with the tracer.

Time is always an argument (s); nothing reads a clock.
"""

from __future__ import annotations

import enum
import math
from typing import Optional, Tuple

import numpy as np
from filterpy.common import Q_continuous_white_noise
from filterpy.kalman import KalmanFilter
from plume_common.angles import wrap_angle


class RangeKalmanFilter:
    """Hybrid (continuous-discrete) Kalman filter on one range (11.39-11.41).

    State zeta = [zeta_1, zeta_2] = [range (m), range rate (m/s)].

    Parameters
    ----------
    measurement_sigma : float
        Standard deviation of n_k (m); the thesis measured 0.22 m.
    process_noise_density : float
        Spectral density of w (m^2/s^3).
    initial_rate_sigma : float
        Standard deviation of the range rate at initialisation (m/s).
    """

    def __init__(self, measurement_sigma: float, process_noise_density: float,
                 initial_rate_sigma: float = 1.0) -> None:
        if measurement_sigma <= 0.0:
            raise ValueError('measurement_sigma: must be > 0')
        if process_noise_density <= 0.0:
            raise ValueError('process_noise_density: must be > 0')
        self._kf = KalmanFilter(dim_x=2, dim_z=1)
        # (11.41) z_k = zeta_1k + n_k
        self._kf.H = np.array([[1.0, 0.0]])
        self._kf.R = np.array([[measurement_sigma ** 2]])
        self._q = process_noise_density
        self._initial_rate_sigma = initial_rate_sigma
        #: measurements refused: not finite, or an update that would leave a non-finite state
        self.rejected = 0
        self.t: Optional[float] = None

    @property
    def initialised(self) -> bool:
        """Return True once the first measurement has been absorbed."""
        return self.t is not None

    def reset(self, measurement: float, t: float, rate: float = 0.0) -> None:
        """(Re)initialise at ``measurement`` (m) with ``rate`` (m/s, zeta_2) at time ``t`` (s)."""
        self._kf.x = np.array([[measurement], [float(rate)]])
        self._kf.P = np.diag([self._kf.R[0, 0], self._initial_rate_sigma ** 2])
        self.t = float(t)

    rate_input = 0.0
    """Known range rate (m/s) added to zeta_2 during prediction (own-motion compensation)."""

    def predict(self, t: float) -> None:
        """Propagate the state to time ``t`` (s); no-op before initialisation or backwards.

        With a non-zero :attr:`rate_input` u the model is dzeta_1/dt = zeta_2 + u (the
        follower's own contribution to the range rate, known from its speed and heading);
        with u = 0 it is exactly (11.39)-(11.40).
        """
        if self.t is None or t <= self.t:
            return
        dt = t - self.t
        # (11.39) dzeta_1/dt = zeta_2 (+ u), (11.40) dzeta_2/dt = w, discretised exactly
        self._kf.F = np.array([[1.0, dt], [0.0, 1.0]])
        self._kf.Q = Q_continuous_white_noise(dim=2, dt=dt, spectral_density=self._q)
        self._kf.predict(u=np.array([[self.rate_input]]), B=np.array([[dt], [0.0]]))
        self.t = float(t)

    def update(self, measurement: float, t: float) -> bool:
        """Predict to ``t`` (s) and absorb a ``measurement``; False if refused (counted).

        A measurement or time that is not finite, or an update that would leave the state
        not finite, is refused: the filter keeps its last good state.
        """
        if not (math.isfinite(measurement) and math.isfinite(t)):
            self.rejected += 1
            return False
        saved = (self._kf.x.copy(), self._kf.P.copy(), self.t)
        self._update(measurement, t)
        if np.all(np.isfinite(self._kf.x)) and np.all(np.isfinite(self._kf.P)):
            return True
        self._kf.x, self._kf.P, self.t = saved
        self.rejected += 1
        return False

    def _update(self, measurement: float, t: float) -> None:
        """Predict to ``t`` (s) and absorb a range ``measurement`` (m)."""
        if self.t is None:
            self.reset(measurement, t)
            return
        self.predict(t)
        self._kf.update(np.array([[measurement]]))

    def estimate(self, t: Optional[float] = None) -> Tuple[float, float]:
        """Return (range, range_rate) predicted to ``t`` (s) without changing the filter."""
        if self.t is None:
            return math.nan, math.nan
        dt = 0.0 if t is None else max(0.0, t - self.t)
        x = self._kf.x[:, 0]
        rate = float(x[1]) + self.rate_input
        return float(x[0] + dt * rate), rate

    @property
    def variance(self) -> float:
        """Return the current range variance P[0, 0] (m^2)."""
        return float(self._kf.P[0, 0]) if self.t is not None else math.inf


class CircularKalmanFilter(RangeKalmanFilter):
    """Hybrid Kalman filter on an angle (rad), 11.2.3.

    Same model as :class:`RangeKalmanFilter` (state = [angle, angular rate]); it differs only
    in handling the circular quantity: the innovation is wrapped to (-pi, pi] before the
    update, and the angle state is wrapped after it.
    """

    def _update(self, measurement: float, t: float) -> None:
        """Predict to ``t`` (s) and absorb an angle ``measurement`` (rad)."""
        if self.t is None:
            self.reset(wrap_angle(measurement), t)
            return
        self.predict(t)
        angle = float(self._kf.x[0, 0])
        # wrapped innovation: feed the measurement unwrapped next to the current state
        self._kf.update(np.array([[angle + wrap_angle(measurement - angle)]]))
        self._kf.x[0, 0] = wrap_angle(float(self._kf.x[0, 0]))

    def predict(self, t: float) -> None:
        """Propagate to ``t`` (s), keeping the angle state in (-pi, pi]."""
        super().predict(t)
        if self.t is not None:
            self._kf.x[0, 0] = wrap_angle(float(self._kf.x[0, 0]))

    def estimate(self, t: Optional[float] = None) -> Tuple[float, float]:
        """Return (angle in (-pi, pi], angular rate) predicted to ``t`` (s)."""
        angle, rate = super().estimate(t)
        return (angle if math.isnan(angle) else wrap_angle(angle)), rate


class GateDecision(enum.Enum):
    """Outcome of one :meth:`OutlierGate.test`."""

    INITIALISED = 'initialised'   # first measurement, accepted to initialise z_bar
    REINITIALISED = 'reinitialised'   # robust estimator: range re-acquired (filter reset)
    ACCEPTED = 'accepted'         # inside (11.42)
    RELAXED = 'relaxed'           # outside (11.42) but inside (11.43): rejected, z_bar moved
    DISCARDED = 'discarded'       # outside (11.43): rejected, nothing changes

    @property
    def accepted(self) -> bool:
        """Return True if the measurement should be passed to the filter."""
        return self in (GateDecision.INITIALISED, GateDecision.ACCEPTED,
                        GateDecision.REINITIALISED)


class OutlierGate:
    """Sliding-window outlier gate on one leader's ranges (11.42-11.43).

    Parameters
    ----------
    relative_speed_bound : float
        v_sup, upper bound of the relative speed of the two vehicles (m/s).
    accept_gain : float
        k_a (thesis 0.5).
    relax_gain : float
        k_r (thesis 0.25).
    relax_factor : float
        Width of the relaxed interval (11.43) in units of the acceptance interval (thesis 4).
    """

    def __init__(self, relative_speed_bound: float, accept_gain: float = 0.5,
                 relax_gain: float = 0.25, relax_factor: float = 4.0) -> None:
        if relative_speed_bound <= 0.0:
            raise ValueError('relative_speed_bound: v_sup must be > 0')
        for name, gain in (('accept_gain', accept_gain), ('relax_gain', relax_gain)):
            if not 0.0 < gain <= 1.0:
                raise ValueError(f'{name}: must be in (0, 1]')
        if relax_factor < 1.0:
            raise ValueError('relax_factor: must be >= 1')
        self.v_sup = relative_speed_bound
        self.k_a = accept_gain
        self.k_r = relax_gain
        self.relax_factor = relax_factor
        self.z_bar: Optional[float] = None      # moving average of accepted ranges (m)
        self.t_last: Optional[float] = None     # t_l, time of the last accepted range (s)

    def reset(self, measurement: float, t: float) -> None:
        """Restart the gate at ``measurement`` (m), accepted at ``t`` (s)."""
        self.z_bar, self.t_last = float(measurement), float(t)

    def test(self, measurement: float, t: float) -> GateDecision:
        """Classify a range ``measurement`` (m) received at ``t`` (s) and update the gate."""
        if self.z_bar is None:
            # the thesis presupposes properly initialised ranges: take the first one
            self.z_bar, self.t_last = float(measurement), float(t)
            return GateDecision.INITIALISED
        window = self.v_sup * max(0.0, t - self.t_last)
        deviation = abs(measurement - self.z_bar)
        # (11.42) accept if m in [z_bar - v_sup (t - t_l), z_bar + v_sup (t - t_l)]
        if deviation <= window:
            # thesis prints z_bar[k+1] = (1 - k) z_bar[k] + k_a m; the k is k_a
            self.z_bar = (1.0 - self.k_a) * self.z_bar + self.k_a * measurement
            self.t_last = float(t)
            return GateDecision.ACCEPTED
        # (11.43) relaxed interval: pull z_bar towards m, keep t_l (so the window keeps growing)
        if deviation <= self.relax_factor * window:
            self.z_bar = (1.0 - self.k_r) * self.z_bar + self.k_r * measurement
            return GateDecision.RELAXED
        return GateDecision.DISCARDED


class RobustRangeEstimator:
    """One leader's range: the (11.42)-(11.43) gate, a covariance gate, the (11.39)-(11.41) KF.

    Beyond the thesis (``estimator: robust`` of the follower). A range is passed to the filter
    only if both gates accept it:

    * the innovation gate: ``|m - z_hat(t)| <= min(k sqrt(P_11(t) + R), gate_max)``, with the
      filter predicted to the reception time (own-motion input included). The thesis gate of
      (11.42) only bounds the change by ``v_sup (t - t_l)``, which lets every multipath
      outlier shorter than that through (6 m for a leader asked every 4 s). The gate is
      one-sided (:meth:`gate_width`): multipath only lengthens a range, so a range shorter
      than predicted (``m < z_hat``) passes to the thesis gate whatever its innovation;
    * the thesis gate (11.42)-(11.43) (:class:`OutlierGate`), tested only when the first
      accepts, so an outlier never moves ``z_bar``.

    A filter just initialised does not know its rate yet: its first ``consistent - 1``
    ranges pass the thesis gate alone.

    A rejected range is kept as a re-acquisition candidate. When the last ``consistent``
    consecutive candidates (no range accepted in between) lie within ``tolerance`` m of
    their least-squares line and its slope is a possible range rate (``|slope| <= v_sup``),
    the filter is locked out (its gate rejects what the leader really is) or stale, and the
    filter and the thesis gate are re-initialised on that line at the newest candidate's
    time, with its slope as the rate. After a gap of ``reinit_gap`` s without an accepted
    range the prediction is stale and only re-acquisition can restart the filter. Multipath
    outliers are 1-20 m long and independent from one another, so four in a row rarely line
    up within a metre.

    Parameters
    ----------
    kf : RangeKalmanFilter
        the leader's range filter (updated in place).
    gate : OutlierGate
        its thesis gate (updated in place).
    gate_sigmas : float
        k, width of the innovation gate in standard deviations of the predicted range.
    gate_max : float
        m, upper bound of the innovation gate (the covariance grows without bound in a gap).
    reinit_gap : float
        s, a filter without an accepted range for this long is re-acquired.
    consistent : int
        number of consecutive rejected ranges on one line that re-acquire the range (>= 2).
    tolerance : float
        m, largest distance of a candidate from their line.
    """

    def __init__(self, kf: RangeKalmanFilter, gate: OutlierGate, gate_sigmas: float = 3.0,
                 gate_max: float = 3.0, reinit_gap: float = 60.0, consistent: int = 4,
                 tolerance: float = 0.75) -> None:
        if not gate_sigmas > 0.0 or not gate_max > 0.0 or not reinit_gap > 0.0 \
                or not tolerance > 0.0:
            raise ValueError('gate_sigmas, gate_max, reinit_gap and tolerance must be > 0')
        if consistent < 2:
            raise ValueError('consistent: must be >= 2')
        self.kf = kf
        self.gate = gate
        self.k = float(gate_sigmas)
        self.gate_max = float(gate_max)
        self.reinit_gap = float(reinit_gap)
        self.consistent = int(consistent)
        self.tolerance = float(tolerance)
        self.t_accepted: Optional[float] = None       # s, last range passed to the filter
        self.candidates: list = []                    # [(t, m)] rejected since then
        self.reinitialisations = 0
        self.accepted_since_init = 0

    def gate_width(self, t: float, innovation: float = 0.0) -> float:
        """Return the innovation gate (m) at ``t`` (s): min(k sqrt(P_11 + R), gate_max).

        A multipath path is longer than the direct one, so an outlier makes a range longer;
        a range shorter than predicted (``innovation < 0``) says that the prediction ran
        long (a rate error, a gap in a turn) and is not bounded here (infinite width): only
        the thesis gate (11.42) that follows bounds it, by v_sup (t - t_l). The true range is
        then taken as soon as it is heard instead of waiting for re-acquisition.
        """
        self.kf.predict(t)
        if innovation < 0.0:
            return math.inf
        sigma = math.sqrt(self.kf.variance + self.kf._kf.R[0, 0])
        return min(self.k * sigma, self.gate_max)

    def offer(self, measurement: float, t: float) -> GateDecision:
        """Classify a range ``measurement`` (m) received at ``t`` (s); update what it accepts."""
        if not self.kf.initialised:
            self.gate.reset(measurement, t)
            self._accept(measurement, t)
            self.accepted_since_init = 0
            return GateDecision.INITIALISED
        stale = self.t_accepted is not None and t - self.t_accepted > self.reinit_gap
        if not stale:
            innovation = measurement - self.kf.estimate(t)[0]
            young = self.accepted_since_init < self.consistent - 1
            if young or abs(innovation) <= self.gate_width(t, innovation):
                # (11.42)-(11.43) on what the covariance gate let through
                decision = self.gate.test(measurement, t)
                if decision.accepted:
                    self._accept(measurement, t)
                    return decision
        self.candidates = (self.candidates + [(float(t), float(measurement))])[
            -self.consistent:]
        line = self._consistent_line() if len(self.candidates) == self.consistent else None
        if line is not None:
            return self._reinitialise(*line)
        return GateDecision.DISCARDED

    def _accept(self, measurement: float, t: float) -> None:
        self.kf.update(measurement, t)
        self.t_accepted = float(t)
        self.candidates = []
        self.accepted_since_init += 1

    def _consistent_line(self) -> Optional[Tuple[float, float]]:
        """Return (range at the newest candidate, slope) if the candidates lie on a line."""
        ts = np.array([c[0] for c in self.candidates])
        ms = np.array([c[1] for c in self.candidates])
        if np.ptp(ts) <= 0.0:
            return None
        slope, value = np.polyfit(ts - ts[-1], ms, 1)
        residual = np.max(np.abs(ms - (value + slope * (ts - ts[-1]))))
        if residual > self.tolerance or abs(slope) > self.gate.v_sup:
            return None
        return float(value), float(slope)

    def _reinitialise(self, m: float, slope: float) -> GateDecision:
        t = self.candidates[-1][0]
        # zeta_2 is the leaders' part of the rate; the own-motion input is added back in
        self.kf.reset(m, t, rate=slope - self.kf.rate_input)
        self.gate.reset(m, t)
        self.t_accepted = t
        self.candidates = []
        self.reinitialisations += 1
        self.accepted_since_init = 0
        return GateDecision.REINITIALISED

"""Simulated sensor models (ROS-free, seeded, time as an input).

These are the virtual sensors of the thesis (Soares 2016): the noisy anemometer of (7.14), the
MiCS-5521 VOC board with the response/recovery times of Section 5.3.2 and the start-up baseline
of the trials, the IR relative range-and-bearing board of Section 5.3.3 (with the per-emitter
power bias that 17.2.1 compensates), a salinity probe (24.1) and a GPS + compass (24.1).

All angles are radians, distances metres, times seconds. Flow vectors are the velocity the
flow blows TO (as ``World.flow``); directions returned are where the flow COMES FROM, in the
robot frame (17.1), wrapped to (-pi, pi].

These classes are the physics; the simulated devices that the sim driver nodes wrap and the
headless runner samples are the rigs of :mod:`sensor_drivers.core.rigs`, which compose them.
The truth they are fed (concentration at the sensor, flow, line of sight, poses) is the
world's (``plume_sim.core.world.World``).
"""

from __future__ import annotations

import math
from typing import Mapping, Optional, Sequence, Tuple

import numpy as np
from plume_common.angles import wrap_angle
# the geodesy and the driver streams live in plume_common; the names stay importable from
# here for the driver nodes (``driver_generator`` is plume_common.seeding.driver_stream)
from plume_common.geodesy import (compass_from_enu_heading, EARTH_RADIUS,  # noqa: F401
                                  enu_heading_from_compass, enu_to_geodetic, geodetic_to_enu)
from plume_common.seeding import driver_stream as driver_generator  # noqa: F401

LN10 = math.log(10.0)


def _require(condition: bool, field: str, message: str) -> None:
    if not condition:
        raise ValueError(f'{field}: {message}')


class WindSensorModel:
    """Noisy anemometer of (7.14), optionally with the real board's directional noise.

    Parameters
    ----------
    rng : np.random.Generator
        Source of all randomness.
    sigma_axis : float
        m/s, standard deviation sigma_a of the Gaussian noise added to each velocity axis
        (7.14); the thesis uses 0.1 m/s.
    sigma_direction : float
        rad, standard deviation sigma_d of an extra Gaussian noise on the direction, the
        measured error of the real thermistor board (5-8 deg, Section 5.3.1, 7.2.1). 0 disables.
    direction_bias : float
        rad, constant error added to every direction (a biased board, Fig 18.12). Beyond the
        thesis's model (docs/fidelity.md).
    drift_sigma : float
        rad, stationary standard deviation of a slowly varying directional error (an
        Ornstein-Uhlenbeck process: the low-frequency noise that Fig 18.12 shows even after
        the Kalman filter). 0 disables. Beyond the thesis's model.
    drift_tau : float
        s, correlation time of that error (> 0 when ``drift_sigma`` > 0).
    """

    def __init__(self, rng: np.random.Generator, sigma_axis: float = 0.1,
                 sigma_direction: float = 0.0, direction_bias: float = 0.0,
                 drift_sigma: float = 0.0, drift_tau: float = 10.0) -> None:
        _require(sigma_axis >= 0.0, 'sigma_axis', f'must be >= 0 m/s, got {sigma_axis}')
        _require(sigma_direction >= 0.0, 'sigma_direction',
                 f'must be >= 0 rad, got {sigma_direction}')
        _require(math.isfinite(direction_bias), 'direction_bias',
                 f'must be finite, got {direction_bias}')
        _require(drift_sigma >= 0.0, 'direction_drift_sigma',
                 f'must be >= 0 rad, got {drift_sigma}')
        _require(drift_tau > 0.0 or drift_sigma == 0.0, 'direction_drift_tau',
                 f'must be > 0 s, got {drift_tau}')
        self.rng = rng
        self.sigma_axis = float(sigma_axis)
        self.sigma_direction = float(sigma_direction)
        self.direction_bias = float(direction_bias)
        self.drift_sigma = float(drift_sigma)
        self.drift_tau = float(drift_tau)
        self.drift = 0.0
        self._drift_started = False
        self.last_t: Optional[float] = None

    def sample(self, flow_world_xy: Sequence[float], yaw: float,
               t: Optional[float] = None) -> Tuple[float, float]:
        """Return one noisy reading ``(direction_from_robot_frame, speed)``.

        Parameters
        ----------
        flow_world_xy : sequence of float
            m/s, flow velocity at the sensor in the map frame (direction it blows TO); two or
            three components (z is ignored for the direction but counts in the speed).
        yaw : float
            rad, robot heading in the map frame.
        t : float, optional
            s, sample time; advances the slow directional error (``drift_sigma``). Without
            it the error is held.

        Returns
        -------
        direction : float
            rad, direction the measured flow comes from, in the robot frame, (-pi, pi].
        speed : float
            m/s, magnitude of the measured flow vector.
        """
        flow = np.asarray(flow_world_xy, dtype=float).ravel()
        # (7.14) a_s = w + N(0, sigma_a^2) on each axis
        measured = flow + self.rng.normal(0.0, self.sigma_axis, size=flow.shape)
        speed = math.sqrt(float(measured.dot(measured)))      # np.linalg.norm's value
        # direction the flow comes from = direction of -a_s, then into the robot frame
        direction = math.atan2(-measured[1], -measured[0]) - yaw
        if self.sigma_direction > 0.0:
            # Section 7.2.1: real board's directional noise N(0, sigma_d^2)
            direction += self.rng.normal(0.0, self.sigma_direction)
        if self.drift_sigma > 0.0:
            if not self._drift_started:      # start in the stationary distribution
                self.drift = self.rng.normal(0.0, self.drift_sigma)
                self._drift_started = True
            elif t is not None and self.last_t is not None and float(t) > self.last_t:
                # exact Ornstein-Uhlenbeck step over t - last_t
                a = math.exp(-(float(t) - self.last_t) / self.drift_tau)
                self.drift = a * self.drift + self.rng.normal(
                    0.0, self.drift_sigma * math.sqrt(1.0 - a * a))
            if t is not None:
                self.last_t = float(t)
            direction += self.drift
        # a biased board (Fig 18.12): a constant offset
        direction += self.direction_bias
        return wrap_angle(direction), speed

    def direction_variance(self, speed: float) -> float:
        """Return the approximate direction variance (rad^2) of a reading at ``speed`` (m/s).

        Small-angle approximation: cross-flow noise sigma_a over the speed, plus sigma_d^2.
        """
        speed = max(float(speed), 1e-6)
        return min((self.sigma_axis / speed) ** 2, math.pi ** 2 / 3.0) + \
            self.sigma_direction ** 2 + self.drift_sigma ** 2


class OdourSensorModel:
    """MiCS-5521 VOC board: first-order response/recovery plus additive baseline (5.3.2).

    The thesis measured a response time to 90 % of 0.13 s and a recovery time to 10 % of
    0.41 s (Figure 5.5). A first-order lag ``y' = (c - y)/tau`` reaches 90 % of a step after
    ``tau ln 10`` and decays to 10 % after ``tau ln 10``, so tau_rise = 0.13 / ln 10 = 56.5 ms
    and tau_decay = 0.41 / ln 10 = 178 ms. The rise constant applies while the true
    concentration is above the output, the decay constant otherwise (as GADEN does for MOX).
    Deviation: the Webots plug-in of the thesis (7.2.2) does not model these dynamics; the
    sim driver models them so the sim and hardware drivers behave alike.

    Parameters
    ----------
    rng : np.random.Generator
        Source of the additive noise.
    dt : float
        s, nominal sample period, used for the first update and when ``t`` does not advance.
    rise_90 : float
        s, time to reach 90 % of a concentration step.
    decay_10 : float
        s, time to fall to 10 % after the concentration drops to zero.
    baseline : float
        Sensor units, clean-air offset added to every raw reading.
    noise : float
        Sensor units, standard deviation of additive Gaussian noise (0: none, as in 7.2.2).
    gain : float
        Sensor units per world concentration unit (raised to ``exponent``).
    exponent : float
        Response exponent: the board responds to ``gain * c**exponent`` (1 = linear; a MOX
        sensor's resistance follows a power law of the concentration, below 1). Beyond the
        thesis's model, like every parameter below (docs/fidelity.md).
    drift_std : float
        Sensor units per sqrt(s): random-walk drift of the clean-air baseline, so the start-up
        baseline (5.3.2) goes stale during a run. 0 = none.
    drift_rate : float
        Sensor units per s: linear drift of the baseline.
    saturation : float
        Sensor units, full scale: raw readings are clipped to ``[0, saturation]`` (0 = no
        clipping).
    quantum : float
        Sensor units, resolution of the converter: raw readings are rounded to multiples
        of it (0 = continuous).
    """

    def __init__(self, rng: np.random.Generator, dt: float, rise_90: float = 0.13,
                 decay_10: float = 0.41, baseline: float = 0.0, noise: float = 0.0,
                 gain: float = 1.0, exponent: float = 1.0, drift_std: float = 0.0,
                 drift_rate: float = 0.0, saturation: float = 0.0,
                 quantum: float = 0.0) -> None:
        _require(dt > 0.0, 'dt', f'must be > 0 s, got {dt}')
        _require(rise_90 >= 0.0, 'rise_90', f'must be >= 0 s, got {rise_90}')
        _require(decay_10 >= 0.0, 'decay_10', f'must be >= 0 s, got {decay_10}')
        _require(noise >= 0.0, 'noise', f'must be >= 0, got {noise}')
        _require(exponent > 0.0, 'exponent', f'must be > 0, got {exponent}')
        _require(drift_std >= 0.0, 'drift_std', f'must be >= 0, got {drift_std}')
        _require(math.isfinite(drift_rate), 'drift_rate', f'must be finite, got {drift_rate}')
        _require(saturation >= 0.0, 'saturation', f'must be >= 0 (0 = none), got {saturation}')
        _require(quantum >= 0.0, 'quantum', f'must be >= 0 (0 = none), got {quantum}')
        self.rng = rng
        self.dt = float(dt)
        self.tau_rise = rise_90 / LN10
        self.tau_decay = decay_10 / LN10
        self.baseline = float(baseline)
        self.noise = float(noise)
        self.gain = float(gain)
        self.exponent = float(exponent)
        self.drift_std = float(drift_std)
        self.drift_rate = float(drift_rate)
        self.saturation = float(saturation)
        self.quantum = float(quantum)
        self.state = 0.0
        self.drift = 0.0
        self.last_t: Optional[float] = None

    def reset(self) -> None:
        """Forget the response state (clean air, no previous sample, no drift)."""
        self.state = 0.0
        self.drift = 0.0
        self.last_t = None

    def update(self, c_true: float, t: float) -> float:
        """Advance the sensor to time ``t`` (s) under concentration ``c_true``; return raw.

        The concentration is held constant over the interval since the previous call (zero
        order hold), and the first-order lag is integrated exactly over that interval.
        """
        c = max(float(c_true), 0.0)
        target = self.gain * (c if self.exponent == 1.0 else c ** self.exponent)
        t = float(t)
        step = self.dt if self.last_t is None else t - self.last_t
        if step <= 0.0:
            step = 0.0
        self.last_t = t
        state = self.state
        tau = self.tau_rise if target > state else self.tau_decay
        if tau <= 0.0:
            state = target
        else:
            # exact discretisation of y' = (target - y) / tau over ``step``
            state += (target - state) * (1.0 - math.exp(-step / tau))
        self.state = state
        drift = self.drift + self.drift_rate * step
        if self.drift_std > 0.0 and step > 0.0:
            drift += self.rng.normal(0.0, self.drift_std * math.sqrt(step))
        self.drift = drift
        raw = self.baseline + drift + state
        if self.noise > 0.0:
            raw += self.rng.normal(0.0, self.noise)
        quantum = self.quantum
        if quantum > 0.0 and math.isfinite(raw):   # round() raises on NaN and inf
            raw = quantum * round(raw / quantum)
        if self.saturation > 0.0:
            raw = min(max(raw, 0.0), self.saturation)
        return raw


class BaselineSubtractor:
    """Start-up baseline: average the raw readings over a window, then subtract (5.3.2).

    The trials averaged the VOC readings over three minutes before each run and subtracted the
    result. The window starts at the first sample.

    Parameters
    ----------
    window_s : float
        s, length of the averaging window (180 s on hardware; 0 = no baseline, ready at once).
    clip : bool
        If true, negative subtracted values are clipped to 0.
    """

    def __init__(self, window_s: float, clip: bool = True) -> None:
        _require(window_s >= 0.0, 'window_s', f'must be >= 0 s, got {window_s}')
        self.window_s = float(window_s)
        self.clip = bool(clip)
        self.start_t: Optional[float] = None
        self.total = 0.0
        self.count = 0
        self.raw_air = 0.0
        self.ready = self.window_s == 0.0

    def update(self, raw: float, t: float) -> Tuple[float, float, bool]:
        """Feed one raw sample at time ``t`` (s); return ``(value, raw_air, ready)``.

        While the window is open, ``raw_air`` is the running mean so far, ``ready`` is false
        and ``value`` is ``raw - running mean`` (clipped), so consumers may already display it.
        """
        raw = float(raw)
        if not self.ready:
            if self.start_t is None:
                self.start_t = float(t)
            if float(t) - self.start_t < self.window_s:
                self.total += raw
                self.count += 1
                self.raw_air = self.total / self.count
            else:
                self.ready = True
        value = raw - self.raw_air
        if self.clip:
            value = max(value, 0.0)
        return value, self.raw_air, self.ready


class RangeBearingModel:
    """IR relative range-and-bearing board (5.3.3) from ground truth.

    Errors: multiplicative range noise (10 % standard error) and additive bearing noise
    (0.15 rad) as calibrated in Section 5.3.3, and a per-emitter range factor modelling the
    transmission-power differences between boards that cause the chasing of 17.2.1: a stronger
    emitter (factor < 1) is seen closer by everyone, independently of the noise.

    Parameters
    ----------
    rng : np.random.Generator
        Source of all randomness.
    range_rel_sigma : float
        Relative standard deviation of the range (0.1 = 10 %).
    bearing_sigma : float
        rad, standard deviation of the bearing.
    emitter_bias : mapping of str to float, optional
        Emitter id -> multiplicative range factor (1 = nominal power).
    elevation_sigma : float
        rad, standard deviation of the elevation (3D boards; 0 keeps the true elevation).
    max_range : float
        m, neighbours farther than this are not detected (inf = no limit).
    """

    def __init__(self, rng: np.random.Generator, range_rel_sigma: float = 0.1,
                 bearing_sigma: float = 0.15, emitter_bias: Optional[Mapping[str, float]] = None,
                 elevation_sigma: float = 0.0, max_range: float = math.inf) -> None:
        _require(range_rel_sigma >= 0.0, 'range_rel_sigma', f'must be >= 0, got {range_rel_sigma}')
        _require(bearing_sigma >= 0.0, 'bearing_sigma', f'must be >= 0 rad, got {bearing_sigma}')
        _require(elevation_sigma >= 0.0, 'elevation_sigma',
                 f'must be >= 0 rad, got {elevation_sigma}')
        _require(max_range > 0.0, 'max_range', f'must be > 0 m, got {max_range}')
        self.rng = rng
        self.range_rel_sigma = float(range_rel_sigma)
        self.bearing_sigma = float(bearing_sigma)
        self.elevation_sigma = float(elevation_sigma)
        self.max_range = float(max_range)
        self.emitter_bias = {}
        for key, factor in (emitter_bias or {}).items():
            _require(float(factor) > 0.0, f'emitter_bias.{key}', f'must be > 0, got {factor}')
            self.emitter_bias[str(key)] = float(factor)

    def measure(self, observer_pose: Sequence[float], neighbour_pose: Sequence[float],
                visible: bool = True, emitter_id: Optional[str] = None
                ) -> Optional[Tuple[float, float, float]]:
        """Measure one neighbour; return ``(range, bearing, elevation)`` or None if unseen.

        Parameters
        ----------
        observer_pose, neighbour_pose : sequence of float
            ``(x, y, z, yaw)`` in the map frame (m, m, m, rad).
        visible : bool
            False when the line of sight is occluded (e.g. by a third robot): no measurement.
        emitter_id : str, optional
            Id of the neighbour, to look up its power bias.

        Returns
        -------
        tuple of float or None
            m, rad (observer frame, CCW+, (-pi, pi]), rad (above the observer's x-y plane).
        """
        if not visible:
            return None
        obs = np.asarray(observer_pose, dtype=float)
        nbr = np.asarray(neighbour_pose, dtype=float)
        delta = nbr[:3] - obs[:3]
        true_range = math.sqrt(float(delta.dot(delta)))        # np.linalg.norm's value
        if true_range > self.max_range or true_range == 0.0:
            return None
        factor = self.emitter_bias.get(str(emitter_id), 1.0) if emitter_id is not None else 1.0
        measured_range = true_range * factor * (1.0 + self.rng.normal(0.0, self.range_rel_sigma))
        measured_range = max(measured_range, 0.0)
        bearing_noise = self.rng.normal(0.0, self.bearing_sigma)
        bearing = math.atan2(delta[1], delta[0]) - obs[3] + bearing_noise
        elevation = math.atan2(delta[2], math.hypot(delta[0], delta[1]))
        if self.elevation_sigma > 0.0:
            elevation += self.rng.normal(0.0, self.elevation_sigma)
        return measured_range, wrap_angle(bearing), elevation

    def variances(self, measured_range: float) -> Tuple[float, float]:
        """Return ``(range_variance m^2, bearing_variance rad^2)`` for a measured range (m)."""
        return (self.range_rel_sigma * measured_range) ** 2, self.bearing_sigma ** 2


class SalinityProbeModel:
    """Temperature-corrected conductivity probe on a marine vehicle (24.1, 25.1).

    Noise: ``half_normal`` (default) is the sensor noise of (25.1): ``S + |N(0, sigma^2)|``
    saturated at the ambient salinity (fresh water can only lower a reading, and the probe
    never reads above the sea water); ``gaussian`` adds ``N(0, sigma^2)``. The thesis assumes
    instant measurements (24.1); the optional first-order lag ``tau`` defaults to 0.

    Parameters
    ----------
    rng : np.random.Generator
        Source of the noise.
    sigma : float
        ppt, noise scale (25.1: 0.1 ppt).
    tau : float
        s, first-order time constant (0 = instant).
    noise : str
        ``half_normal`` or ``gaussian``.
    ambient : float
        ppt, ambient (saturation) salinity for the half-normal model.
    """

    def __init__(self, rng: np.random.Generator, sigma: float = 0.1, tau: float = 0.0,
                 noise: str = 'half_normal', ambient: float = 35.0) -> None:
        _require(sigma >= 0.0, 'sigma', f'must be >= 0 ppt, got {sigma}')
        _require(tau >= 0.0, 'tau', f'must be >= 0 s, got {tau}')
        _require(noise in ('half_normal', 'gaussian'), 'noise',
                 f"must be 'half_normal' or 'gaussian', got {noise!r}")
        self.rng = rng
        self.sigma = float(sigma)
        self.tau = float(tau)
        self.noise = noise
        self.ambient = float(ambient)
        self.state: Optional[float] = None
        self.last_t: Optional[float] = None

    def variance(self) -> float:
        """Noise variance (ppt^2): sigma^2 (1 - 2/pi) for half-normal, sigma^2 for Gaussian."""
        if self.noise == 'half_normal':
            return self.sigma ** 2 * (1.0 - 2.0 / math.pi)
        return self.sigma ** 2

    def sample(self, salinity_true: float, t: float) -> Tuple[float, float]:
        """Return ``(salinity ppt, variance ppt^2)`` at time ``t`` (s)."""
        s_true = float(salinity_true)
        if self.state is None or self.tau == 0.0:
            self.state = s_true
        else:
            step = max(float(t) - (self.last_t if self.last_t is not None else float(t)), 0.0)
            self.state += (s_true - self.state) * (1.0 - math.exp(-step / self.tau))
        self.last_t = float(t)
        value = self.state
        if self.sigma > 0.0:
            if self.noise == 'half_normal':
                # (25.1) half-normal sensor noise, saturated at the ambient salinity
                value = min(value + abs(self.rng.normal()) * self.sigma, self.ambient)
            else:
                value += self.rng.normal(0.0, self.sigma)
        return max(value, 0.0), self.variance()


def freshness(salinity: float, salinity_max: float = 50.0) -> float:
    """Return the freshness ``c = S_max - S`` of (24.1) (ppt)."""
    return float(salinity_max) - float(salinity)


class GpsCompassModel:
    """GPS receiver and compass of a surface vehicle, simulated from truth (24.1).

    The thesis treats RTK GPS positions as error-free (24.1); the small defaults keep the
    pipeline honest without changing the behaviour.

    Parameters
    ----------
    rng : np.random.Generator
        Source of all randomness.
    position_sigma : float
        m, standard deviation of each horizontal position axis.
    heading_sigma : float
        rad, standard deviation of the compass heading.
    origin_lat_deg, origin_lon_deg : float
        deg, geodetic position of the map origin (for NavSatFix).
    """

    def __init__(self, rng: np.random.Generator, position_sigma: float = 0.02,
                 heading_sigma: float = 0.01, origin_lat_deg: float = 38.7,
                 origin_lon_deg: float = -9.3) -> None:
        _require(position_sigma >= 0.0, 'position_sigma', f'must be >= 0 m, got {position_sigma}')
        _require(heading_sigma >= 0.0, 'heading_sigma', f'must be >= 0 rad, got {heading_sigma}')
        _require(-90.0 < origin_lat_deg < 90.0, 'origin_lat_deg',
                 f'must be in (-90, 90) deg, got {origin_lat_deg}')
        self.rng = rng
        self.position_sigma = float(position_sigma)
        self.heading_sigma = float(heading_sigma)
        self.origin_lat_deg = float(origin_lat_deg)
        self.origin_lon_deg = float(origin_lon_deg)

    def sample(self, pose: Sequence[float]) -> Tuple[float, float, float, float, float]:
        """Return ``(x, y, heading, latitude_deg, longitude_deg)`` for a pose (x, y, z, yaw).

        x, y in m (map frame); heading in rad (map frame, CCW from x, (-pi, pi]).
        """
        x = float(pose[0]) + self.rng.normal(0.0, self.position_sigma)
        y = float(pose[1]) + self.rng.normal(0.0, self.position_sigma)
        heading = wrap_angle(float(pose[3]) + self.rng.normal(0.0, self.heading_sigma))
        lat, lon = enu_to_geodetic(x, y, self.origin_lat_deg, self.origin_lon_deg)
        return x, y, heading, lat, lon

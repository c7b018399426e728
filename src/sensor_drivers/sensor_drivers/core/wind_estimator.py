"""Host-side wind direction from the six thermistors: log-likelihood over calibration records.

The DISAL wind board (Section 5.3.1) "uses a log-likelihood model to estimate the wind
direction from the raw response of the six sensors"; per calibrated direction (64, 5.625 deg
apart) and per thermistor it stores a mean and a variance (docs/sources.md#wind-board). The
firmware's exact expression is not public, so this module implements the natural reading,
written down here (deviation: our choice, not the firmware's):

- Gaussian independent thermistors: for direction k,
  ``L_k = -1/2 sum_j [ (x_j - mu_kj)^2 / var_kj + ln(2 pi var_kj) ]``;
- the estimate is the best k refined by a parabola through ``L_{k-1}, L_k, L_{k+1}``;
  the direction variance comes from the curvature of that parabola;
- each raw vector is first normalised (``normalise`` mode): 0 none; 1 divided by its mean,
  which removes the common-mode drift of ambient temperature (the role of the board's
  "normalised NTC" values); 2 (default) z-scored, minus its mean and divided by its standard
  deviation, which also removes, to first order, the gain of the flow speed, so that a
  calibration made at one wind speed holds at others (measured on the ring model of
  :class:`ThermistorRingModel`, calibrated at 1 m/s, RMS error at 0.3 / 0.6 / 1.0 / 1.5 m/s:
  mode 1 16.8 / 7.6 / 1.0 / 5.4 deg, mode 2 3.0 / 1.5 / 1.0 / 0.9 deg).

Calibration (the procedure of the Khepera III Toolbox's windsensor_calibration program,
docs/sources.md#wind-board, run on the host): the robot stands in a steady, uniform flow and
turns on the spot through 64 headings; at each it waits ``settle_s`` then records
``samples_per_direction`` raw vectors whose mean and variance become the record of the
direction the wind then comes from.

Calibration file format (text, UTF-8, ``#`` comments)::

    sensor_drivers-wind-calibration 1
    directions 64
    thermistors 6
    normalise 2
    # index angle_rad mean_1 .. mean_6 variance_1 .. variance_6
    0 0.000000 1.0021 ... 0.00004 ...
    ... (one line per direction, indices 0..directions-1 in any order, each exactly once)

``angle_rad`` is the direction the wind comes from in the robot frame, index * 2 pi/directions
(stored for readability, checked on load).
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

from sensor_drivers.core.sim_models import wrap_angle

MAGIC = 'sensor_drivers-wind-calibration'
NORMALISE_MODES = (0, 1, 2)
VARIANCE_FLOOR = 1e-12


class CalibrationError(ValueError):
    """A calibration file or record is invalid; the message names the line and field."""


@dataclass
class WindCalibration:
    """Per-direction, per-thermistor means and variances.

    Attributes
    ----------
    means : np.ndarray
        (directions, thermistors) mean response (raw or normalised units).
    variances : np.ndarray
        (directions, thermistors) variance of the response, same units squared.
    normalise : int
        Normalisation mode the records were computed with (0 none, 1 mean, 2 z-score).
    """

    means: np.ndarray
    variances: np.ndarray
    normalise: int = 2

    def __post_init__(self) -> None:
        self.means = np.asarray(self.means, dtype=float)
        self.variances = np.asarray(self.variances, dtype=float)
        if self.means.ndim != 2 or self.means.shape != self.variances.shape:
            raise CalibrationError(f'means {self.means.shape} and variances '
                                   f'{self.variances.shape} must be equal 2-D shapes')
        if self.means.shape[0] < 3:
            raise CalibrationError('directions: need at least 3')
        if not np.all(np.isfinite(self.means)) or not np.all(np.isfinite(self.variances)):
            raise CalibrationError('non-finite mean or variance')
        if np.any(self.variances <= 0.0):
            raise CalibrationError('variances must be > 0')
        self.normalise = int(self.normalise)
        if self.normalise not in NORMALISE_MODES:
            raise CalibrationError(f'normalise: mode {self.normalise} not in {NORMALISE_MODES}')

    @property
    def directions(self) -> int:
        """Number of calibrated directions."""
        return self.means.shape[0]

    @property
    def step(self) -> float:
        """Angle between calibrated directions (rad)."""
        return 2.0 * math.pi / self.directions

    def save(self, path: Union[str, pathlib.Path]) -> None:
        """Write the calibration file (format in the module docstring)."""
        lines = [f'{MAGIC} 1', f'directions {self.directions}',
                 f'thermistors {self.means.shape[1]}', f'normalise {int(self.normalise)}',
                 '# index angle_rad mean_1..mean_n variance_1..variance_n']
        for k in range(self.directions):
            values = ' '.join(f'{v:.9g}' for v in (*self.means[k], *self.variances[k]))
            lines.append(f'{k} {k * self.step:.6f} {values}')
        pathlib.Path(path).write_text('\n'.join(lines) + '\n', encoding='utf-8')

    @classmethod
    def load(cls, path: Union[str, pathlib.Path]) -> 'WindCalibration':
        """Read a calibration file; raise :class:`CalibrationError` naming line and field."""
        path = pathlib.Path(path)
        try:
            text = path.read_text(encoding='utf-8')
        except OSError as error:
            raise CalibrationError(f'calibration_file: cannot read {path}: {error}') from None
        header = {}
        rows = {}
        magic_seen = False
        for number, raw_line in enumerate(text.splitlines(), start=1):
            line = raw_line.split('#', 1)[0].strip()
            if not line:
                continue
            where = f'{path}:{number}'
            parts = line.split()
            if not magic_seen:
                if parts != [MAGIC, '1']:
                    raise CalibrationError(f'{where}: expected "{MAGIC} 1" first')
                magic_seen = True
                continue
            if parts[0] in ('directions', 'thermistors', 'normalise'):
                if len(parts) != 2 or not parts[1].isdigit():
                    raise CalibrationError(f'{where}: field {parts[0]} needs one integer')
                header[parts[0]] = int(parts[1])
                continue
            if not {'directions', 'thermistors', 'normalise'} <= header.keys():
                raise CalibrationError(f'{where}: data before directions/thermistors/normalise')
            n, m = header['directions'], header['thermistors']
            if len(parts) != 2 + 2 * m:
                raise CalibrationError(f'{where}: {len(parts)} fields, expected {2 + 2 * m}')
            try:
                index = int(parts[0])
                values = [float(p) for p in parts[1:]]
            except ValueError:
                raise CalibrationError(f'{where}: non-numeric field') from None
            if not 0 <= index < n or index in rows:
                raise CalibrationError(f'{where}: field index {index} out of range or repeated')
            if abs(wrap_angle(values[0] - index * 2 * math.pi / n)) > 1e-3:
                raise CalibrationError(f'{where}: field angle_rad {values[0]} does not match '
                                       f'index {index}')
            if any(v <= 0 for v in values[1 + m:]):
                raise CalibrationError(f'{where}: field variance must be > 0')
            rows[index] = values[1:]
        if not magic_seen:
            raise CalibrationError(f'{path}: empty calibration file')
        n = header.get('directions', 0)
        if len(rows) != n:
            missing = sorted(set(range(n)) - rows.keys())[:5]
            raise CalibrationError(f'{path}: {len(rows)} of {n} directions; missing {missing}')
        m = header['thermistors']
        data = np.array([rows[k] for k in range(n)])
        return cls(data[:, :m], data[:, m:], header['normalise'])


def normalise_vector(raw: Sequence[float], mode: int = 2) -> np.ndarray:
    """Normalise a raw thermistor vector: 0 none, 1 divide by the mean, 2 z-score."""
    values = np.asarray(raw, dtype=float)
    if mode == 0:
        return values
    mean = float(np.mean(values))
    if mode == 1:
        return values / mean if mean != 0.0 else values
    spread = float(np.std(values))
    return (values - mean) / spread if spread > 0.0 else values - mean


class WindDirectionEstimator:
    """Maximum-likelihood wind direction over a :class:`WindCalibration`.

    Parameters
    ----------
    calibration : WindCalibration
        The 64 (or n) per-direction records.
    """

    def __init__(self, calibration: WindCalibration) -> None:
        self.calibration = calibration
        variances = np.maximum(calibration.variances, VARIANCE_FLOOR)
        self._inverse_var = 1.0 / variances
        self._log_norm = np.sum(np.log(2.0 * math.pi * variances), axis=1)

    def log_likelihoods(self, raw: Sequence[float]) -> np.ndarray:
        """Return ``L_k`` for every calibrated direction k (see module docstring)."""
        values = np.asarray(raw, dtype=float)
        if values.shape != (self.calibration.means.shape[1],):
            raise ValueError(f'thermistor_raw: expected {self.calibration.means.shape[1]} '
                             f'values, got {values.shape}')
        values = normalise_vector(values, self.calibration.normalise)
        residual = values[None, :] - self.calibration.means
        return -0.5 * (np.sum(residual ** 2 * self._inverse_var, axis=1) + self._log_norm)

    def estimate(self, raw: Sequence[float]) -> Tuple[float, float, float]:
        """Return ``(direction rad in (-pi, pi], variance rad^2, log_likelihood)``."""
        scores = self.log_likelihoods(raw)
        n = len(scores)
        best = int(np.argmax(scores))
        left, centre, right = scores[(best - 1) % n], scores[best], scores[(best + 1) % n]
        curvature = left - 2.0 * centre + right
        step = self.calibration.step
        if curvature < 0.0:
            offset = float(np.clip(0.5 * (left - right) / curvature, -0.5, 0.5))
            variance = min(step ** 2 / -curvature, math.pi ** 2 / 3.0)
            peak = centre - 0.25 * (left - right) * offset
        else:  # flat top: no refinement, variance of a uniform bin
            offset, variance, peak = 0.0, step ** 2 / 12.0, centre
        variance = max(variance, step ** 2 / 12.0 * 0.01)
        return wrap_angle((best + offset) * step), variance, float(peak)


class WindCalibrationRecorder:
    """Calibration procedure: turn through n headings, record mean/variance at each.

    Drive it with :meth:`step` at the sensor rate; it returns the angular velocity (rad/s) to
    command. The heading change is measured by the caller (odometry (17.1), or the vehicle's
    yaw) and accumulates counter-clockwise from the start.

    Parameters
    ----------
    directions : int
        Number of headings (64 as on the board).
    samples_per_direction : int
        Raw vectors averaged per heading.
    settle_s : float
        s, wait after each turn before recording (toolbox: 1 s).
    turn_rate : float
        rad/s, largest turning rate commanded.
    initial_direction : float
        rad, direction the wind comes from, in the robot frame, at the start. The toolbox
        places the robot looking downwind, i.e. wind from behind: pi.
    normalise : int
        Normalisation mode of the records (0 none, 1 mean, 2 z-score; stored in the file).
    heading_tolerance : float
        rad, turn is complete when within this of the target.
    """

    def __init__(self, directions: int = 64, samples_per_direction: int = 20,
                 settle_s: float = 1.0, turn_rate: float = 0.5,
                 initial_direction: float = math.pi, normalise: int = 2,
                 heading_tolerance: float = 0.01) -> None:
        if directions < 3:
            raise ValueError(f'directions: need >= 3, got {directions}')
        if samples_per_direction < 2:
            raise ValueError(f'samples_per_direction: need >= 2, got {samples_per_direction}')
        if turn_rate <= 0.0:
            raise ValueError(f'turn_rate: must be > 0 rad/s, got {turn_rate}')
        self.directions = int(directions)
        self.samples_per_direction = int(samples_per_direction)
        self.settle_s = float(settle_s)
        self.turn_rate = float(turn_rate)
        self.initial_direction = float(initial_direction)
        if int(normalise) not in NORMALISE_MODES:
            raise ValueError(f'normalise: mode {normalise} not in {NORMALISE_MODES}')
        self.normalise = int(normalise)
        self.heading_tolerance = float(heading_tolerance)
        self.step_angle = 2.0 * math.pi / self.directions
        self.heading_index = 0
        self.phase = 'turn'
        self.phase_start: Optional[float] = None
        self.samples: List[np.ndarray] = []
        self.means: List[Optional[np.ndarray]] = [None] * self.directions
        self.variances: List[Optional[np.ndarray]] = [None] * self.directions

    @property
    def done(self) -> bool:
        """True once every heading has been recorded."""
        return self.heading_index >= self.directions

    def direction_index(self, heading_index: int) -> int:
        """Calibration index of the wind direction seen at the ``heading_index``-th heading."""
        direction = self.initial_direction - heading_index * self.step_angle
        return int(round(direction / self.step_angle)) % self.directions

    def step(self, t: float, heading_change: float, raw: Optional[Sequence[float]]) -> float:
        """Advance the procedure; return the angular velocity command (rad/s).

        Parameters
        ----------
        t : float
            s, current time.
        heading_change : float
            rad, heading accumulated counter-clockwise since the start.
        raw : sequence of float or None
            New raw thermistor vector, or None if no sample arrived since the last call.
        """
        if self.done:
            return 0.0
        if self.phase == 'turn':
            error = self.heading_index * self.step_angle - heading_change
            if abs(error) > self.heading_tolerance:
                return float(np.clip(2.0 * error, -self.turn_rate, self.turn_rate))
            self.phase, self.phase_start = 'settle', t
            return 0.0
        if self.phase == 'settle':
            if t - self.phase_start >= self.settle_s:
                self.phase, self.samples = 'record', []
            return 0.0
        if raw is not None:
            values = np.asarray(raw, dtype=float)
            self.samples.append(normalise_vector(values, self.normalise))
        if len(self.samples) >= self.samples_per_direction:
            data = np.array(self.samples)
            index = self.direction_index(self.heading_index)
            self.means[index] = data.mean(axis=0)
            self.variances[index] = np.maximum(data.var(axis=0, ddof=1), VARIANCE_FLOOR)
            self.heading_index += 1
            self.phase = 'turn'
        return 0.0

    def result(self) -> WindCalibration:
        """Return the calibration; raise :class:`CalibrationError` if not finished."""
        if not self.done or any(m is None for m in self.means):
            raise CalibrationError(f'calibration incomplete: {self.heading_index} of '
                                   f'{self.directions} headings')
        return WindCalibration(np.array(self.means), np.array(self.variances), self.normalise)


class ThermistorRingModel:
    """Synthetic response of the six-thermistor ring, for emulators and tests.

    Each NTC is cooled by the flow in proportion to how exposed it is: thermistor j at angle
    ``2 pi j / 6`` reads ``offset - gain * speed * (1 + cos(direction - angle_j)) + noise``.
    This is not a model of the 111-202CAK-H01 (no datasheet is public); it only gives a
    direction-dependent, invertible pattern like Figure 5.4.

    Parameters
    ----------
    rng : np.random.Generator
        Noise source.
    offset, gain, noise : float
        ADC counts, counts per (m/s), counts (standard deviation).
    """

    def __init__(self, rng: np.random.Generator, offset: float = 31000.0, gain: float = 600.0,
                 noise: float = 15.0) -> None:
        self.rng = rng
        self.offset = float(offset)
        self.gain = float(gain)
        self.noise = float(noise)
        self.angles = np.arange(6) * 2.0 * math.pi / 6.0

    def raw(self, direction: float, speed: float) -> np.ndarray:
        """Return six u16 ADC values for flow from ``direction`` (rad, robot frame)."""
        values = self.offset - self.gain * speed * (1.0 + np.cos(direction - self.angles))
        values = values + self.rng.normal(0.0, self.noise, size=6)
        return np.clip(np.round(values), 0, 65535).astype(int)

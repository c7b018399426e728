"""Wind log-likelihood estimator + calibration, IR board model, transports and reconnects."""

import math

import numpy as np
import pytest

from sensor_drivers.core.ir_board import (IrBoardModel, IrCalibrationError, SectorCalibration)
from sensor_drivers.core.sim_models import wrap_angle
from sensor_drivers.core.transport import ReconnectingLink, SerialTransport, TransportError
from sensor_drivers.core.wind_estimator import (CalibrationError, ThermistorRingModel,
                                                WindCalibration, WindCalibrationRecorder,
                                                WindDirectionEstimator)


def _calibrate(rng, ring, speed=1.0, samples=20):
    """Run the calibration procedure against a simulated robot turning in steady wind."""
    recorder = WindCalibrationRecorder(samples_per_direction=samples, settle_s=0.5)
    heading, t, dt = 0.0, 0.0, 0.05
    while not recorder.done:
        direction = wrap_angle(math.pi - heading)  # robot starts facing downwind
        omega = recorder.step(t, heading, ring.raw(direction, speed))
        heading += omega * dt
        t += dt
        assert t < 2000.0
    return recorder.result(), t


def test_calibration_then_estimation_recovers_direction(rng, tmp_path):
    ring = ThermistorRingModel(rng)
    calibration, duration = _calibrate(rng, ring)
    assert calibration.directions == 64
    # per heading: P-turn (gain 2 1/s) from 2pi/64 to the 0.01 rad tolerance takes
    # ln(0.098 / 0.01) / 2 = 1.14 s, then settle 0.5 s and 20 samples x 0.05 s
    assert duration == pytest.approx(64 * (math.log(2 * math.pi / 64 / 0.01) / 2 + 1.5),
                                     rel=0.05)
    path = tmp_path / 'wind.cal'
    calibration.save(path)
    loaded = WindCalibration.load(path)
    np.testing.assert_allclose(loaded.means, calibration.means, rtol=1e-8)
    estimator = WindDirectionEstimator(loaded)
    errors = []
    for truth in rng.uniform(-math.pi, math.pi, 300):
        direction, variance, loglik = estimator.estimate(ring.raw(truth, 1.0))
        errors.append(wrap_angle(direction - truth))
        assert variance > 0 and math.isfinite(loglik)
    errors = np.array(errors)
    # the pattern noise (15 counts on 600-count swings) gives a few degrees of error
    assert np.sqrt(np.mean(errors ** 2)) < math.radians(6.0)
    assert abs(np.mean(errors)) < math.radians(1.0)


def test_estimator_exact_on_calibrated_means():
    angles = np.arange(64) * 2 * math.pi / 64
    means = np.stack([1.0 + 0.1 * np.cos(angles - a) for a in np.arange(6) * math.pi / 3],
                     axis=1)
    calibration = WindCalibration(means, np.full_like(means, 1e-4), normalise=False)
    estimator = WindDirectionEstimator(calibration)
    direction, _, _ = estimator.estimate(means[10])
    assert direction == pytest.approx(10 * 2 * math.pi / 64, abs=1e-9)
    with pytest.raises(ValueError, match='thermistor_raw'):
        estimator.estimate([1.0, 2.0])


@pytest.mark.parametrize('mutate, message', [
    (lambda lines: lines[1:], 'expected'),
    (lambda lines: lines[:-1], 'missing'),
    (lambda lines: lines[:5] + [lines[5].replace('0.000000', '0.5', 1)] + lines[6:], 'angle'),
    (lambda lines: lines[:5] + ['0 0.0 1 2 3'] + lines[6:], 'fields'),
    (lambda lines: lines[:5] + [lines[5].rsplit(' ', 1)[0] + ' -1'] + lines[6:], 'variance'),
])
def test_calibration_file_errors_name_the_field(tmp_path, mutate, message):
    means = np.ones((64, 6))
    WindCalibration(means, np.full((64, 6), 0.01)).save(tmp_path / 'ok.cal')
    lines = (tmp_path / 'ok.cal').read_text().splitlines()
    (tmp_path / 'bad.cal').write_text('\n'.join(mutate(lines)) + '\n')
    with pytest.raises(CalibrationError, match=message):
        WindCalibration.load(tmp_path / 'bad.cal')


def test_ir_board_known_block():
    """Hand computation of the toolbox model (docs/sources.md#ir-board) on the $RAB vector."""
    rssi = (812, 4410, 9120, 3980, 601, 120, 40, 77)
    model = IrBoardModel()
    rng_, bearing, rho = model.estimate(rssi)
    # sector 2: triple 4410 + 9120 + 3980 is the largest
    b = (2.18 * 4410 + 2 * 9120 + 2.08 * 3980) / (2 * math.cos(math.pi / 4) + 2)
    c = (2.18 * 4410 - 2.08 * 3980) / (2 * math.sin(math.pi / 4))
    assert rho == pytest.approx(math.hypot(b, c))
    assert bearing == pytest.approx(wrap_angle(math.atan2(c, b) - 2 * math.pi / 4))
    expected = 2.66 * math.exp(-(rho / 2105.36) ** 2.58) + 0.62 - rho / 21887.61
    assert rng_ == pytest.approx(expected)
    assert model.estimate((0, 1, 1, 1, 1, 1, 1, 1)) is None
    assert model.estimate((1, 1, 1, 1, 18000, 1, 1, 1)) is None
    assert model.rejected == 2


def test_ir_board_synthesise_inverts_estimate():
    model = IrBoardModel()
    for range_m in (0.3, 0.8, 1.5, 2.5):
        for bearing in np.linspace(-math.pi, math.pi, 17):
            est_range, est_bearing, _ = model.estimate(model.synthesise(range_m, bearing))
            assert est_range == pytest.approx(range_m, abs=0.01)
            assert wrap_angle(est_bearing - bearing) == pytest.approx(0.0, abs=0.01)


def test_ir_calibration_file(tmp_path):
    path = tmp_path / 'relativepositionboard'
    path.write_text('# robot sector sl sc sr alpha beta gamma u v\n'
                    '0 0 2.0 1.0 2.0 2.5 2000 2.5 0.6 20000\n'
                    '3 0 1.5 1.0 1.5 2.5 2000 2.5 0.6 20000\n')
    model = IrBoardModel.from_file(path, robot_id=3)
    assert model.sectors[0].scaling_left == 1.5 and model.sectors[1] == SectorCalibration()
    assert IrBoardModel.from_file(path, robot_id=4).sectors[0].scaling_left == 2.0
    path.write_text('0 9 2.0 1.0 2.0 2.5 2000 2.5 0.6 20000\n')
    with pytest.raises(IrCalibrationError, match='sector'):
        IrBoardModel.from_file(path, robot_id=1)
    path.write_text('0 1 2.0 1.0 2.0 2.5 0 2.5 0.6 20000\n')
    with pytest.raises(IrCalibrationError, match='beta'):
        IrBoardModel.from_file(path, robot_id=1)


def test_serial_transport_loopback():
    transport = SerialTransport('loop://', 9600)
    transport.open()
    transport.write(b'hello')
    assert transport.read(100) == b'hello'
    transport.close()
    with pytest.raises(TransportError):
        transport.read(1)
    with pytest.raises(ValueError, match='baud_rate'):
        SerialTransport('loop://', 0)
    with pytest.raises(TransportError, match='cannot open'):
        SerialTransport('/nonexistent/tty').open()


class _FlakyTransport:
    """Fake device: opens when ``present``; reads fail when it vanishes."""

    def __init__(self):
        self.present = False
        self.is_open = False

    def open(self):
        if not self.present:
            raise TransportError('absent')
        self.is_open = True

    def close(self):
        self.is_open = False

    def read(self, max_bytes):
        if not self.present:
            raise TransportError('gone')
        return b'x'

    def write(self, data):
        if not self.present:
            raise TransportError('gone')


def test_reconnect_backoff_schedule():
    device = _FlakyTransport()
    link = ReconnectingLink(device, backoff_min=0.5, backoff_max=2.0)
    attempts = []
    for k in range(80):  # 8 s in 0.1 s steps, device absent
        t = 0.1 * k
        before = link.counters['open_failures']
        link.read(t)
        if link.counters['open_failures'] > before:
            attempts.append(round(t, 1))
    # first attempt at once, then waits of 0.5, 1.0, 2.0, 2.0 ... s
    assert attempts[:5] == [0.0, 0.5, 1.5, 3.5, 5.5]
    device.present = True
    while not link.connected:
        t += 0.1
        link.read(t)
    assert link.counters['connects'] == 1 and link.read(t) == b'x'
    device.present = False
    assert link.read(t + 0.1) == b'' and link.counters['disconnects'] == 1
    assert link.seconds_until_retry(t + 0.1) == pytest.approx(0.5)
    device.present = True
    assert link.read(t + 0.7) == b'x' and link.connected  # reopened and read at once
    assert link.counters['connects'] == 2


@pytest.mark.parametrize('mode, rms_limit_deg', [(1, 25.0), (2, 4.0)])
def test_z_score_normalisation_makes_the_calibration_speed_invariant(rng, mode, rms_limit_deg):
    """Calibrated at 1 m/s, used at 0.3 and 1.5 m/s (ring model, 15-count noise)."""
    ring = ThermistorRingModel(rng)
    recorder = WindCalibrationRecorder(samples_per_direction=20, settle_s=0.0, normalise=mode)
    heading, t = 0.0, 0.0
    while not recorder.done:
        heading += recorder.step(t, heading, ring.raw(wrap_angle(math.pi - heading), 1.0)) * 0.05
        t += 0.05
    estimator = WindDirectionEstimator(recorder.result())
    for speed in (0.3, 1.5):
        errors = [wrap_angle(estimator.estimate(ring.raw(a, speed))[0] - a)
                  for a in rng.uniform(-math.pi, math.pi, 300)]
        assert math.degrees(np.sqrt(np.mean(np.square(errors)))) < rms_limit_deg

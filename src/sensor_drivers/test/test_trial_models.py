"""The real-trial board models: MiCS counts with drift and saturation, a biased wind board.

The new parameters default to the former behaviour without a single extra noise draw, so
every other scenario's runs are unchanged.
"""

import math

import numpy as np
import pytest

from sensor_drivers.core.rigs import make_rig
from sensor_drivers.core.sim_models import OdourSensorModel, WindSensorModel


def _series(rig, values, rate=20.0):
    return [rig.sample(c, k / rate) for k, c in enumerate(values)]


def test_new_odour_parameters_default_to_the_former_samples():
    old = OdourSensorModel(np.random.default_rng(3), 0.05, noise=2.0, baseline=5.0)
    new = OdourSensorModel(np.random.default_rng(3), 0.05, noise=2.0, baseline=5.0,
                           exponent=1.0, drift_std=0.0, drift_rate=0.0, saturation=0.0,
                           quantum=0.0)
    for k in range(50):
        c = 10.0 * (k % 7)
        assert old.update(c, 0.05 * k) == new.update(c, 0.05 * k)


def test_counts_are_integer_and_saturate_at_full_scale():
    rig = make_rig('odour', {'gain': 16.0, 'baseline': 18000.0, 'noise': 60.0,
                             'saturation': 65535.0, 'quantum': 1.0, 'rise_90': 0.0},
                   np.random.default_rng(1))
    samples = _series(rig, [0.0] * 20 + [1.0e5] * 20)
    assert all(s.raw == round(s.raw) for s in samples)
    assert max(s.raw for s in samples) == 65535.0           # 18000 + 1.6e6 clipped
    assert 17500 < np.mean([s.raw for s in samples[:20]]) < 18500


def test_the_baseline_taken_before_the_start_is_ready_at_once_and_removes_the_offset():
    rig = make_rig('odour', {'baseline': 18000.0, 'noise': 60.0, 'baseline_window': 180.0,
                             'baseline_before_start': True}, np.random.default_rng(2))
    first = rig.sample(0.0, 0.0)
    assert first.ready
    assert first.raw_air == pytest.approx(18000.0, abs=10.0)  # 3600 samples of sigma 60
    late = _series(rig, [0.0] * 200)
    assert np.mean([s.value for s in late]) < 60.0            # clipped noise around 0


def test_baseline_drift_grows_as_a_random_walk():
    ends = []
    for seed in range(40):
        model = OdourSensorModel(np.random.default_rng(seed), 0.05, drift_std=8.0)
        for k in range(2000):                                  # 100 s
            raw = model.update(0.0, 0.05 * (k + 1))
        ends.append(raw)
    assert np.std(ends) == pytest.approx(8.0 * math.sqrt(100.0), rel=0.3)


def test_wind_board_bias_and_slow_error():
    flow, yaw = (-1.0, 0.0, 0.0), 0.0          # wind from +x: true direction 0
    plain = WindSensorModel(np.random.default_rng(5), 0.0, 0.11)
    biased = WindSensorModel(np.random.default_rng(5), 0.0, 0.11, direction_bias=0.17)
    for _ in range(20):
        assert biased.sample(flow, yaw)[0] == pytest.approx(plain.sample(flow, yaw)[0] + 0.17)
    slow = WindSensorModel(np.random.default_rng(6), 0.0, 0.0, drift_sigma=0.05,
                           drift_tau=20.0)
    values = np.array([slow.sample(flow, yaw, 0.5 * k)[0] for k in range(40000)])
    assert np.std(values) == pytest.approx(0.05, rel=0.2)
    lag = int(20.0 / 0.5)                      # one correlation time: exp(-1)
    correlation = np.corrcoef(values[:-lag], values[lag:])[0, 1]
    assert correlation == pytest.approx(math.exp(-1), abs=0.1)
    assert np.corrcoef(values[:-1], values[1:])[0, 1] > 0.95


def test_wind_defaults_draw_as_before():
    a = WindSensorModel(np.random.default_rng(9), 0.1, 0.11)
    b = make_rig('wind', {'sigma_axis': 0.1, 'sigma_direction': 0.11},
                 np.random.default_rng(9))
    for k in range(30):
        assert b.sample((-1.0, 0.2, 0.0), 0.3, 0.1 * k).direction == \
            a.sample((-1.0, 0.2, 0.0), 0.3)[0]

"""Tests of the simulated sensor models against hand-computed values and statistics."""

import math

import numpy as np
import pytest

from sensor_drivers.core.sim_models import (BaselineSubtractor, GpsCompassModel,
                                            OdourSensorModel, RangeBearingModel,
                                            SalinityProbeModel, WindSensorModel,
                                            compass_from_enu_heading, enu_heading_from_compass,
                                            enu_to_geodetic, freshness, geodetic_to_enu,
                                            wrap_angle)


def test_wrap_angle_range():
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(0.1 + 4 * math.pi) == pytest.approx(0.1)


@pytest.mark.parametrize('flow, yaw, expected', [
    ((-1.0, 0.0), 0.0, 0.0),                 # wind blows to -x: comes from the front
    ((-1.0, 0.0), math.pi / 2, -math.pi / 2),  # robot faces +y: wind from its right
    ((0.0, -2.0), 0.0, math.pi / 2),           # blows to -y: comes from +y = left
    ((1.0, 0.0), 0.0, math.pi),                # blows to +x: from behind
])
def test_wind_noise_free_direction(rng, flow, yaw, expected):
    model = WindSensorModel(rng, sigma_axis=0.0)
    direction, speed = model.sample(flow, yaw)
    assert wrap_angle(direction - expected) == pytest.approx(0.0, abs=1e-12)
    assert speed == pytest.approx(math.hypot(*flow))


def test_wind_statistics_7_14(rng):
    # (7.14) sigma_a = 0.1 m/s on 1 m/s: direction std ~ sigma_a / |w| = 0.1 rad,
    # speed mean ~ |w| + sigma_a^2 / (2|w|) = 1.005 m/s, speed std ~ 0.1 m/s.
    model = WindSensorModel(rng, sigma_axis=0.1)
    samples = np.array([model.sample((-1.0, 0.0), 0.0) for _ in range(20000)])
    assert np.std(samples[:, 0]) == pytest.approx(0.1, rel=0.05)
    assert np.mean(samples[:, 0]) == pytest.approx(0.0, abs=0.005)
    assert np.mean(samples[:, 1]) == pytest.approx(1.005, abs=0.003)
    assert np.std(samples[:, 1]) == pytest.approx(0.1, rel=0.05)


def test_wind_directional_noise_adds_in_quadrature(rng):
    sigma_d = math.radians(6.0)
    model = WindSensorModel(rng, sigma_axis=0.1, sigma_direction=sigma_d)
    directions = np.array([model.sample((-1.0, 0.0), 0.0)[0] for _ in range(20000)])
    assert np.std(directions) == pytest.approx(math.hypot(0.1, sigma_d), rel=0.05)
    assert model.direction_variance(1.0) == pytest.approx(0.01 + sigma_d ** 2)


def test_wind_rejects_bad_parameters(rng):
    with pytest.raises(ValueError, match='sigma_axis'):
        WindSensorModel(rng, sigma_axis=-1.0)
    with pytest.raises(ValueError, match='sigma_direction'):
        WindSensorModel(rng, sigma_direction=-0.1)


def _crossing_time(model, concentration, start, level, rising, dt=1e-3, t0=0.0):
    t = t0
    while True:
        t += dt
        raw = model.update(concentration, t)
        if (rising and raw >= level) or (not rising and raw <= level):
            return t - start


def test_odour_response_and_recovery_times(rng):
    dt = 1e-3
    model = OdourSensorModel(rng, dt=dt)
    model.update(0.0, 0.0)
    rise = _crossing_time(model, 1.0, 0.0, 0.9, True, dt)
    assert rise == pytest.approx(0.13, abs=2 * dt)
    # let it settle, then remove the odour
    t = rise
    while t < 2.0:
        t += dt
        model.update(1.0, t)
    decay = _crossing_time(model, 0.0, t, 0.1, False, dt, t0=t)
    assert decay == pytest.approx(0.41, abs=2 * dt)


def test_odour_exact_first_order_step(rng):
    # one 0.1 s step under a unit concentration: 1 - exp(-0.1 ln10 / 0.13)
    model = OdourSensorModel(rng, dt=0.1, baseline=2.0)
    model.update(0.0, 0.0)
    raw = model.update(1.0, 0.1)
    assert raw == pytest.approx(2.0 + 1.0 - 10 ** (-0.1 / 0.13))


def test_odour_noise_and_baseline_statistics(rng):
    model = OdourSensorModel(rng, dt=0.05, baseline=100.0, noise=3.0)
    raws = np.array([model.update(0.0, 0.05 * k) for k in range(10000)])
    assert np.mean(raws) == pytest.approx(100.0, abs=0.1)
    assert np.std(raws) == pytest.approx(3.0, rel=0.05)


def test_odour_rejects_bad_dt(rng):
    with pytest.raises(ValueError, match='dt'):
        OdourSensorModel(rng, dt=0.0)


def test_baseline_subtractor_window():
    sub = BaselineSubtractor(window_s=1.0)
    for k in range(10):  # t = 0.0 .. 0.9, raw alternates 4, 6: mean 5
        value, air, ready = sub.update(4.0 if k % 2 == 0 else 6.0, 0.1 * k)
        assert not ready
    assert air == pytest.approx(5.0)
    value, air, ready = sub.update(7.5, 1.0)
    assert ready and air == pytest.approx(5.0) and value == pytest.approx(2.5)
    value, _, _ = sub.update(3.0, 1.1)
    assert value == 0.0  # clipped


def test_baseline_zero_window_is_ready_at_once():
    sub = BaselineSubtractor(window_s=0.0)
    assert sub.update(3.0, 0.0) == (3.0, 0.0, True)


def test_baseline_rejects_negative_window():
    with pytest.raises(ValueError, match='window_s'):
        BaselineSubtractor(window_s=-1.0)


def test_range_bearing_noise_free_geometry(rng):
    model = RangeBearingModel(rng, range_rel_sigma=0.0, bearing_sigma=0.0,
                              emitter_bias={'k2': 1.2})
    r, b, e = model.measure((0, 0, 0, 0), (1, 1, 0, 0))
    assert (r, b, e) == pytest.approx((math.sqrt(2), math.pi / 4, 0.0))
    r, b, e = model.measure((0, 0, 0, math.pi / 2), (1, 1, 0, 0), emitter_id='k2')
    assert (r, b) == pytest.approx((1.2 * math.sqrt(2), -math.pi / 4))
    r, b, e = model.measure((0, 0, 0, 0), (3, 0, 4, 0))
    assert (r, e) == pytest.approx((5.0, math.atan2(4, 3)))
    assert model.measure((0, 0, 0, 0), (1, 1, 0, 0), visible=False) is None


def test_range_bearing_statistics(rng):
    model = RangeBearingModel(rng, emitter_bias={'k3': 0.8})
    samples = np.array([model.measure((0, 0, 0, 0), (2, 0, 0, 0)) for _ in range(20000)])
    assert np.mean(samples[:, 0]) == pytest.approx(2.0, rel=0.01)
    assert np.std(samples[:, 0]) / 2.0 == pytest.approx(0.1, rel=0.05)
    assert np.std(samples[:, 1]) == pytest.approx(0.15, rel=0.05)
    biased = np.array([model.measure((0, 0, 0, 0), (2, 0, 0, 0), emitter_id='k3')[0]
                       for _ in range(5000)])
    assert np.mean(biased) == pytest.approx(1.6, rel=0.01)


def test_range_bearing_max_range_and_bad_bias(rng):
    model = RangeBearingModel(rng, max_range=1.0)
    assert model.measure((0, 0, 0, 0), (1.5, 0, 0, 0)) is None
    with pytest.raises(ValueError, match='emitter_bias.k2'):
        RangeBearingModel(rng, emitter_bias={'k2': 0.0})


def test_salinity_probe(rng):
    probe = SalinityProbeModel(rng, sigma=0.0)
    assert probe.sample(34.7, 0.0) == (34.7, 0.0)
    lagged = SalinityProbeModel(rng, sigma=0.0, tau=1.0)
    lagged.sample(35.0, 0.0)
    value, _ = lagged.sample(25.0, 1.0)
    assert value == pytest.approx(35.0 - 10.0 * (1 - math.exp(-1.0)))
    assert freshness(34.7) == pytest.approx(15.3)  # (24.1) with S_max = 50 ppt
    noisy = SalinityProbeModel(rng, sigma=0.2, noise='gaussian')
    values = np.array([noisy.sample(30.0, 0.1 * k)[0] for k in range(5000)])
    assert np.std(values) == pytest.approx(0.2, rel=0.06)
    # (25.1) half-normal: mean excess sigma sqrt(2/pi), never above the ambient 35 ppt
    half = SalinityProbeModel(rng, sigma=0.1)
    values = np.array([half.sample(30.0, 0.1 * k)[0] for k in range(5000)])
    assert np.mean(values) - 30.0 == pytest.approx(0.1 * math.sqrt(2 / math.pi), rel=0.05)
    assert np.all(values >= 30.0)
    assert max(half.sample(34.99, 0.0)[0] for _ in range(200)) == 35.0
    with pytest.raises(ValueError, match='noise'):
        SalinityProbeModel(rng, noise='uniform')


def test_gps_compass_conversions(rng):
    lat, lon = enu_to_geodetic(100.0, 200.0, 38.7, -9.3)
    x, y = geodetic_to_enu(lat, lon, 38.7, -9.3)
    assert (x, y) == pytest.approx((100.0, 200.0), abs=1e-6)
    # 1 deg of latitude ~ 111.32 km on this sphere
    assert enu_to_geodetic(0.0, 111319.49, 0.0, 0.0)[0] == pytest.approx(1.0, abs=1e-6)
    assert enu_heading_from_compass(0.0) == pytest.approx(math.pi / 2)   # north = +y
    assert enu_heading_from_compass(90.0) == pytest.approx(0.0)          # east = +x
    assert compass_from_enu_heading(-math.pi / 2) == pytest.approx(180.0)
    model = GpsCompassModel(rng, position_sigma=0.0, heading_sigma=0.0)
    x, y, heading, lat, lon = model.sample((10.0, -5.0, 0.0, 4.0))
    assert (x, y, heading) == pytest.approx((10.0, -5.0, 4.0 - 2 * math.pi))
    with pytest.raises(ValueError, match='origin_lat_deg'):
        GpsCompassModel(rng, origin_lat_deg=95.0)

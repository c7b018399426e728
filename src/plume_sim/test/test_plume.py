"""Filament plume (7.15-7.17): kernel, cut-off hash, dt-independent statistics, width growth."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from plume_sim.core.flow import UniformFlow
from plume_sim.core.plume import (FilamentIndex, FilamentPlume, FilamentPlumeParams,
                                  concentration_from_filaments)


def test_kernel_matches_hand_calculation():
    """Two filaments, one point: s/w^3 exp(-d^2/w^2) summed, with the squared distance."""
    positions = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    widths = np.array([0.1, 0.2])
    point = np.array([[0.05, 0.0, 0.0]])
    # hand: d1 = 0.05 -> 1/0.001 * exp(-0.0025/0.01) = 1000 * e^-0.25 = 778.80078
    #       d2 = 0.95 beyond 3 widths (0.6) -> cut off
    c = concentration_from_filaments(positions, widths, point, molecules=2.0,
                                     concentration_scale=0.5)
    assert c[0] == pytest.approx(0.5 * 2.0 * 1000.0 * math.exp(-0.25), rel=1e-12)
    # with a wide cut-off the second filament adds 1/0.008 * exp(-0.9025/0.04)
    c_wide = concentration_from_filaments(positions, widths, point, molecules=1.0,
                                          cutoff_widths=10.0)
    expected = 1000.0 * math.exp(-0.25) + 125.0 * math.exp(-0.9025 / 0.04)
    assert c_wide[0] == pytest.approx(expected, rel=1e-12)


def test_hashed_sum_equals_brute_force(rng):
    """The grid hash drops nothing inside the cut-off (compared with an O(N M) sum)."""
    positions = rng.uniform([0, 0, 0], [10, 3, 1], size=(3000, 3))
    widths = rng.uniform(0.05, 0.3, size=3000)
    points = rng.uniform([0, 0, 0], [10, 3, 1], size=(200, 3))
    fast = FilamentIndex(positions, widths, cutoff_widths=3.0).kernel_sum(points)
    d2 = ((points[:, None, :] - positions[None, :, :]) ** 2).sum(-1)
    mask = d2 < (3.0 * widths[None, :]) ** 2
    brute = np.where(mask, np.exp(-d2 / widths ** 2) / widths ** 3, 0.0).sum(1)
    np.testing.assert_allclose(fast, brute, rtol=1e-10, atol=1e-12)


def test_dense_and_hashed_paths_agree(rng):
    """Few points use a dense sum, many use the grid hash: both give the same values."""
    positions = rng.uniform([0, 0, 0], [5, 2, 0.5], size=(1500, 3))
    widths = rng.uniform(0.05, 0.2, size=1500)
    points = rng.uniform([0, 0, 0], [5, 2, 0.5], size=(5, 3))
    index = FilamentIndex(positions, widths)
    dense = index.kernel_sum(points)                       # 7500 pairs: dense
    many = index.kernel_sum(np.repeat(points, 20, axis=0))  # 150000 pairs: hashed
    np.testing.assert_allclose(many.reshape(5, 20), np.repeat(dense[:, None], 20, axis=1),
                               rtol=1e-12)
    assert index._grid_built


def test_empty_snapshot_and_empty_points():
    """No filaments -> zeros; no points -> empty result."""
    assert concentration_from_filaments(np.zeros((0, 3)), np.zeros(0),
                                        np.ones((4, 3)), 1.0).tolist() == [0.0] * 4
    assert concentration_from_filaments(np.ones((2, 3)), np.ones(2) * 0.1,
                                        np.zeros((0, 3)), 1.0).shape == (0,)


def _run_plume(dt, seed, growth_rate=4e-7, random_walk_std=0.1, duration=40.0, warmup=8.0,
               sample_every=0.25, downwind=(4.0,)):
    """Run a plume in a 1 m/s wind; return the time-averaged crosswind profiles downwind.

    Returns ``ys`` and one profile per ``downwind`` distance (each averaged over +-0.2 m).
    """
    params = FilamentPlumeParams(source_position=(7.0, 0.0, 0.0), release_rate=100.0,
                                 growth_rate=growth_rate, random_walk_std=random_walk_std,
                                 concentration_scale=1.0, molecules_per_filament=1.0,
                                 max_filaments=2000)
    plume = FilamentPlume(params, (np.array([0.0, -3.0, 0.0]), np.array([8.0, 3.0, 2.0])),
                          np.random.default_rng(seed))
    flow = UniformFlow((-1.0, 0.0, 0.0)).velocity
    ys = np.arange(-1.5, 1.5001, 0.02)
    xs = np.array([7.0 - d + off for d in downwind for off in (-0.2, 0.0, 0.2)])
    points = np.array([[x, y, 0.05] for x in xs for y in ys])
    total = np.zeros(len(points))
    samples = 0
    steps = int(round((duration + warmup) / dt))
    every = int(round(sample_every / dt))
    for k in range(steps):
        plume.step(k * dt, dt, flow)
        if (k + 1) * dt >= warmup and (k + 1) % every == 0:
            total += plume.concentration(points)
            samples += 1
    profiles = (total / samples).reshape(len(downwind), 3, len(ys)).mean(axis=1)
    if len(downwind) == 1:
        return ys, profiles[0]
    return ys, profiles


def _expected_profile(ys, downwind=4.0, random_walk_std=0.1, width2=0.01, z=0.05,
                      source_radius=0.02):
    """Mean of (7.17) for a continuous release in a 1 m/s wind, 100 filaments/s.

    Filament centres are Gaussian crosswind (variance walk^2 * t + source variance) and
    reflected Gaussian in height (impermeable floor); each filament's kernel integrates to
    s pi^1.5 and is a Gaussian of variance w^2 / 2 per axis. So the mean is
    pi^1.5 * (rate / U) * N(y; var + w^2/2) * [2 N_{z'>=0}(z'; var) convolved with the kernel](z).
    """
    var = random_walk_std ** 2 * downwind / 1.0 + source_radius ** 2 / 5.0
    var_y = var + width2 / 2.0
    gauss = np.exp(-ys ** 2 / (2 * var_y)) / math.sqrt(2 * math.pi * var_y)
    zp = np.linspace(0.0, 3.0, 30001)
    density_z = 2 * np.exp(-zp ** 2 / (2 * var)) / math.sqrt(2 * math.pi * var)
    kernel_z = np.exp(-(z - zp) ** 2 / width2) / math.sqrt(math.pi * width2)
    smoothed_z = np.trapezoid(density_z * kernel_z, zp)
    return math.pi ** 1.5 * 100.0 * gauss * smoothed_z


@pytest.mark.parametrize('dt', [0.008, 0.032, 0.064])
def test_mean_profile_is_independent_of_the_time_step(dt):
    """Time-averaged crosswind profiles 2, 4 and 6 m downwind match the analytic mean."""
    distances = (2.0, 4.0, 6.0)
    ys, profiles = _run_plume(dt, seed=7, downwind=distances)
    dy = ys[1] - ys[0]
    for distance, profile in zip(distances, profiles):
        expected = _expected_profile(ys, downwind=distance)
        integral, integral_expected = profile.sum() * dy, expected.sum() * dy
        assert integral == pytest.approx(integral_expected, rel=0.06), distance
        spread = math.sqrt((profile * ys ** 2).sum() / profile.sum())
        spread_expected = math.sqrt((expected * ys ** 2).sum() / expected.sum())
        assert spread == pytest.approx(spread_expected, rel=0.06), distance


def test_widths_follow_the_growth_law_and_profile_widens_with_gamma():
    """w^2 = w0^2 + gamma * age for each filament (7.16), and a larger gamma widens the plume."""
    params = FilamentPlumeParams(source_position=(7.0, 0.0, 0.0), growth_rate=1e-3,
                                 max_filaments=2000)
    plume = FilamentPlume(params, (np.array([0.0, -3.0, 0.0]), np.array([8.0, 3.0, 2.0])),
                          np.random.default_rng(3))
    flow = UniformFlow((-1.0, 0.0, 0.0)).velocity
    dt = 0.032
    for k in range(200):
        plume.step(k * dt, dt, flow)
    _, widths = plume.filaments()
    ages = plume.ages(200 * dt)
    np.testing.assert_allclose(widths, np.sqrt(0.01 + 1e-3 * ages), rtol=1e-9)
    ys, narrow = _run_plume(0.032, seed=5, growth_rate=4e-7, random_walk_std=0.01,
                            duration=20.0)
    _, wide = _run_plume(0.032, seed=5, growth_rate=1e-3, random_walk_std=0.01, duration=20.0)

    def spread(p):
        return math.sqrt((p * ys ** 2).sum() / p.sum())
    # expected spreads: sqrt(4e-4 + w^2/2) with w^2 = 0.01 + gamma * 4 s
    assert spread(narrow) == pytest.approx(math.sqrt(4e-4 + 0.005), rel=0.1)
    assert spread(wide) == pytest.approx(math.sqrt(4e-4 + 0.007), rel=0.1)
    assert spread(wide) > spread(narrow) * 1.08


def test_random_walk_spread_scales_with_sqrt_age():
    """Filament crosswind variance equals random_walk_std^2 * age, whatever the step."""
    for dt in (0.008, 0.064):
        params = FilamentPlumeParams(source_position=(7.0, 0.0, 1.0), random_walk_std=0.2,
                                     source_radius=0.0, max_filaments=3000)
        plume = FilamentPlume(params, (np.array([-50.0, -5.0, -10.0]),
                                       np.array([8.0, 5.0, 10.0])), np.random.default_rng(11))
        flow = UniformFlow((-1.0, 0.0, 0.0)).velocity
        for k in range(int(round(10.0 / dt))):
            plume.step(k * dt, dt, flow)
        pos, _ = plume.filaments()
        ages = plume.ages(10.0)
        old = ages > 5.0
        ratio = np.var(pos[old, 1]) / np.mean(0.04 * ages[old])
        assert ratio == pytest.approx(1.0, abs=0.12)


def test_release_rate_storage_bound_and_recycling():
    """100 filaments/s are released; storage never exceeds max_filaments; exits are recycled."""
    params = FilamentPlumeParams(source_position=(4.0, 0.0, 0.0), max_filaments=500)
    plume = FilamentPlume(params, (np.array([0.0, -2.0, 0.0]), np.array([5.0, 2.0, 1.0])),
                          np.random.default_rng(1))
    flow = UniformFlow((-1.0, 0.0, 0.0)).velocity
    dt = 0.032
    for k in range(625):                      # 20 s
        plume.step(k * dt, dt, flow)
    assert plume.released == 2000
    # 4 m to the outlet at 1 m/s: about 400 filaments alive, none overwritten
    assert 360 <= plume.count <= 440
    assert plume.overwritten == 0
    pos, _ = plume.filaments()
    assert np.all(pos[:, 0] >= 0.0) and np.all(pos[:, 2] >= 0.0)
    small = FilamentPlume(FilamentPlumeParams(source_position=(4.0, 0.0, 0.0),
                                              max_filaments=100),
                          (np.array([0.0, -2.0, 0.0]), np.array([5.0, 2.0, 1.0])),
                          np.random.default_rng(1))
    for k in range(625):
        small.step(k * dt, dt, flow)
    assert small.count == 100 and small.overwritten > 0


def test_poisson_release_mean_rate():
    """The intermittent (Poisson) source releases 100/s on average."""
    params = FilamentPlumeParams(release_mode='poisson', max_filaments=5000)
    plume = FilamentPlume(params, (np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 1.0])),
                          np.random.default_rng(2))
    flow = UniformFlow((0.0, 0.0, 0.0)).velocity
    for k in range(1000):
        plume.step(k * 0.032, 0.032, flow)
    # Poisson count over 32 s: mean 3200, sd 57
    assert abs(plume.released - 3200) < 4 * 57


@pytest.mark.parametrize('field, value', [('growth_rate', -1.0), ('initial_width', 0.0),
                                          ('growth_rate', 'wide'), ('source_position', 'x'),
                                          ('release_mode', 'burst'), ('max_filaments', 0),
                                          ('source_position', (1.0, 2.0))])
def test_malformed_parameters_name_the_field(field, value):
    """A malformed plume parameter raises ValueError naming it."""
    with pytest.raises(ValueError, match=field):
        FilamentPlumeParams.from_dict({field: value})


def test_unknown_parameter_is_rejected():
    """An unknown plume key is named in the error."""
    with pytest.raises(ValueError, match='growth_rat'):
        FilamentPlumeParams.from_dict({'growth_rat': 1e-3})


@settings(max_examples=40, deadline=None)
@given(n_filaments=st.integers(1, 400), n_points=st.integers(1, 150),
       seed=st.integers(0, 2 ** 31 - 1), spread=st.floats(0.1, 20.0))
def test_kernel_sum_properties(n_filaments, n_points, seed, spread):
    """Non-negative, additive over filaments, equal on both evaluation paths."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(-spread, spread, size=(n_filaments, 3))
    widths = rng.uniform(0.02, 0.5, size=n_filaments)
    pts = rng.uniform(-spread, spread, size=(n_points, 3))
    index = FilamentIndex(pos, widths)
    total = index.kernel_sum(pts)
    assert np.all(total >= 0)
    half = n_filaments // 2
    parts = FilamentIndex(pos[:half], widths[:half]).kernel_sum(pts) + \
        FilamentIndex(pos[half:], widths[half:]).kernel_sum(pts)
    np.testing.assert_allclose(total, parts, rtol=1e-9, atol=1e-9)
    index._build_grid()
    hashed = index.kernel_sum(np.repeat(pts, max(1, FilamentIndex.DENSE_PAIRS //
                                                 (n_points * n_filaments) + 1), axis=0))
    np.testing.assert_allclose(hashed.reshape(n_points, -1)[:, 0], total, rtol=1e-9,
                               atol=1e-9)

"""The compiled filament kernel against the frozen plain-numpy reference (7.15-7.17).

Same seed -> same random draws in the same order (the generator states agree exactly), the
same filaments (positions, widths, ages, count) and the same concentrations, to
floating-point tolerance, over many steps and through every branch of the step: release,
advection, random walk, floor and ceiling reflection, recycling at the walls, ring-buffer
overwrites and storage growth. The filament state is compared at 1e-12; the concentrations
at 1e-10 relative, because the reference's few-point sum expands |p - q|^2 and loses up to
~1e-11 to cancellation (the compiled sum uses direct differences; both are held to the
direct O(N M) sum as well).
"""

import numpy as np
import pytest

from plume_sim.core import plume_kernels
from plume_sim.core.flow import MeanderingFlow, UniformFlow
from plume_sim.core.plume import FilamentIndex, FilamentPlume, FilamentPlumeParams
from plume_sim.core.plume_reference import (ReferenceFilamentIndex, ReferenceFilamentPlume,
                                            use_reference_plume)
from plume_sim.core.world import World

TOL = dict(rtol=1e-12, atol=1e-12)
CONC_TOL = dict(rtol=1e-10, atol=1e-12)


def same_generator_state(a, b):
    """Return True if generators ``a`` and ``b`` are in the same state (any bit generator)."""
    def flat(value):
        if isinstance(value, dict):
            return {k: flat(v) for k, v in value.items()}
        return np.asarray(value).tolist() if isinstance(value, np.ndarray) else value
    return flat(a.bit_generator.state) == flat(b.bit_generator.state)


def assert_same_state(fast, ref, t):
    """Filament state, counters and generator state of two plumes agree."""
    assert fast.count == ref.count
    assert fast.released == ref.released
    assert fast.overwritten == ref.overwritten
    assert same_generator_state(fast.rng, ref.rng)
    p_fast, w_fast = fast.filaments()
    p_ref, w_ref = ref.filaments()
    np.testing.assert_allclose(p_fast, p_ref, **TOL)
    np.testing.assert_allclose(w_fast, w_ref, **TOL)
    np.testing.assert_allclose(fast.ages(t), ref.ages(t), **TOL)


def query_points(rng, lo, hi, n):
    """Return ``n`` points uniform in the box near the floor of the arena."""
    lo = np.asarray(lo, float)
    hi = np.array([hi[0], hi[1], min(hi[2], lo[2] + 0.5)])
    return rng.uniform(lo, hi, size=(n, 3))


def test_world_with_fast_kernel_matches_the_reference_world():
    """The 5-robot wind tunnel, seed 3: 1500 steps (48 s, the plume fills and recycles)."""
    robots = [{'name': f'k{i}', 'platform': 'khepera4',
               'start': {'x': 0.8 + 0.3 * i, 'y': 1.4 + 0.2 * i, 'z': 0.0, 'yaw': 0.0}}
              for i in range(5)]
    fast = World.from_config({'scenario': 'wind_tunnel'}, robots, seed=3)
    ref = World.from_config({'scenario': 'wind_tunnel'}, robots, seed=3)
    use_reference_plume(ref)
    assert isinstance(ref.plume, ReferenceFilamentPlume)
    rng = np.random.default_rng(0)
    for k in range(1500):
        fast.step()
        ref.step()
        if k % 250 == 249:
            assert_same_state(fast.plume, ref.plume, fast.t)
            for n in (1, 5, 400):                     # dense and grid-hash query paths
                pts = query_points(rng, *fast.arena, n)
                np.testing.assert_allclose(fast.concentration(pts), ref.concentration(pts),
                                           **CONC_TOL)
            names = fast.robot_names
            np.testing.assert_allclose(fast.odour_concentration(names),
                                       ref.odour_concentration(names), **CONC_TOL)
    assert fast.plume.count > 1000 and fast.plume.released > fast.plume.count


@pytest.mark.parametrize('case', ['poisson_overwrite', 'ceiling_meander', 'large_step'])
def test_plume_branches_match_the_reference(case):
    """Poisson counts and ring-buffer overwrites, ceiling hits in a meandering wind, and
    releases larger than the storage (buffer growth, recycling from the young end)."""
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([6.0, 3.0, 0.6])
    kwargs = dict(source_position=(5.5, 1.5, 0.05), release_rate=100.0, max_filaments=250)
    dt, steps = 0.032, 900
    if case == 'poisson_overwrite':
        kwargs.update(release_mode='poisson', random_walk_std=0.05)
        flow = UniformFlow((-0.3, 0.0, 0.0)).velocity
    elif case == 'ceiling_meander':
        kwargs.update(random_walk_std=0.4, growth_rate=1e-3, max_filaments=4000,
                      source_position=(5.5, 1.5, 0.5))
        flow_model = MeanderingFlow((-1.0, 0.2, 0.05), np.random.default_rng(5),
                                    inlet=(6.0, 1.5, 0.3), length=8.0)
        flow = flow_model.velocity
    else:
        kwargs.update(release_rate=40000.0, max_filaments=3000, random_walk_std=1.5)
        flow = UniformFlow((-2.0, 0.5, 0.0)).velocity
        dt, steps = 0.1, 60
    params = FilamentPlumeParams(**kwargs)
    fast = FilamentPlume(params, (lo, hi), np.random.default_rng(11))
    ref = ReferenceFilamentPlume(params, (lo, hi), np.random.default_rng(11))
    rng = np.random.default_rng(1)
    for k in range(steps):
        t = k * dt
        fast.step(t, dt, flow)
        ref.step(t, dt, flow)
        if case == 'ceiling_meander':
            flow_model.step(t, dt)
        if k % (steps // 6) == 0 or k == steps - 1:
            assert_same_state(fast, ref, t + dt)
            pts = query_points(rng, lo, hi, 7)
            np.testing.assert_allclose(fast.concentration(pts), ref.concentration(pts),
                                       **CONC_TOL)
    if case == 'poisson_overwrite':
        assert fast.overwritten > 0
    if case == 'ceiling_meander':
        assert fast.filaments()[0][:, 2].max() > 0.5       # filaments reach the ceiling
    if case == 'large_step':
        assert fast.count == 3000 and fast.overwritten > 0


@pytest.mark.parametrize('seed', range(5))
def test_index_matches_the_reference_kernel_sum(seed):
    """Random snapshots and query batches: dense and hashed sums equal the reference's."""
    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 3000))
    pos = rng.uniform([0, 0, 0], [8, 3, 1], size=(m, 3))
    widths = rng.uniform(0.02, 0.4, size=m)
    for n in (1, 5, 11, 12, 30, 200):
        pts = rng.uniform([-0.5, -0.5, 0], [8.5, 3.5, 1], size=(n, 3))
        pts[0] = pos[0]                                   # a point on a filament
        fast = FilamentIndex(pos, widths).kernel_sum(pts)
        np.testing.assert_allclose(fast, ReferenceFilamentIndex(pos, widths).kernel_sum(pts),
                                   **CONC_TOL)
        # and the direct O(N M) sum (the reference's few-point sum loses ~1e-11 to cancellation)
        d2 = np.einsum('ijk,ijk->ij', pts[:, None] - pos[None], pts[:, None] - pos[None])
        brute = np.where(d2 < (3.0 * widths) ** 2, np.exp(-d2 / widths ** 2) / widths ** 3,
                         0.0).sum(1)
        np.testing.assert_allclose(fast, brute, rtol=1e-12, atol=1e-12)


def test_use_reference_plume_needs_a_fresh_world():
    """Swapping kernels mid-run would not give the reference's draws: refused."""
    world = World.from_config({'scenario': 'wind_tunnel'}, seed=1)
    world.step()
    with pytest.raises(ValueError, match='fresh world'):
        use_reference_plume(world)


def test_empty_plume_and_read_only_flow_match_the_reference():
    """No release leaves nothing to step; a flow answering one read-only (3,) vector is
    broadcast to every filament, as the reference's arithmetic does."""
    arena = (np.zeros(3), np.array([4.0, 2.0, 1.0]))
    params = FilamentPlumeParams(source_position=(3.5, 1.0, 0.0), release_rate=0.0)
    empty = FilamentPlume(params, arena, np.random.default_rng(2))
    empty.step(0.0, 0.032, UniformFlow((-1.0, 0.0, 0.0)).velocity)
    assert empty.count == 0 and empty.concentration(np.ones((3, 3))).tolist() == [0.0] * 3

    def flow(points, t):
        v = np.array([-0.5, 0.1, 0.0])
        v.flags.writeable = False
        return v
    params = FilamentPlumeParams(source_position=(3.5, 1.0, 0.0))
    fast = FilamentPlume(params, arena, np.random.default_rng(4))
    ref = ReferenceFilamentPlume(params, arena, np.random.default_rng(4))
    for k in range(200):
        fast.step(0.032 * k, 0.032, flow)
        ref.step(0.032 * k, 0.032, flow)
    assert_same_state(fast, ref, 6.4)


def test_a_nan_flow_poisons_no_other_filament():
    """A flow answering NaN for one filament: it is recycled as in the reference, and the
    reflection and recycling of every other filament are unchanged."""
    arena = (np.zeros(3), np.array([4.0, 2.0, 0.3]))
    params = FilamentPlumeParams(source_position=(3.5, 1.0, 0.1), random_walk_std=0.5)

    def flow(points, t):
        v = np.tile([-0.5, 0.0, 0.2], (len(points), 1))
        v[len(points) // 2] = np.nan
        return v
    fast = FilamentPlume(params, arena, np.random.default_rng(8))
    ref = ReferenceFilamentPlume(params, arena, np.random.default_rng(8))
    for k in range(300):
        fast.step(0.032 * k, 0.032, flow)
        ref.step(0.032 * k, 0.032, flow)
    assert_same_state(fast, ref, 9.6)
    assert np.isfinite(fast.filaments()[0]).all()


def test_a_non_finite_query_point_leaves_the_others_as_in_the_reference():
    """A NaN or infinite point among the robots' points changes no other point's value."""
    rng = np.random.default_rng(3)
    pos = rng.uniform([0, 0, 0], [4, 2, 0.5], size=(800, 3))
    widths = rng.uniform(0.05, 0.2, size=800)
    for bad in (np.nan, np.inf, -np.inf):
        pts = rng.uniform([0, 0, 0], [4, 2, 0.5], size=(5, 3))
        pts[2, 0] = bad
        with np.errstate(invalid='ignore'):         # inf - inf, in both kernels
            fast = FilamentIndex(pos, widths).kernel_sum(pts)
            ref = ReferenceFilamentIndex(pos, widths).kernel_sum(pts)
        np.testing.assert_allclose(fast, ref, **CONC_TOL)
        assert np.isfinite(fast[[0, 1, 3, 4]]).all() and fast[[0, 1, 3, 4]].max() > 0


def test_compiled_draws_are_numpys_draws():
    """The kernels' PCG64 and ziggurat give numpy's uniforms and normals, tails included,
    and leave the generator in numpy's state (later numpy calls go on from there)."""
    ours, theirs = np.random.default_rng(21), np.random.default_rng(21)
    words = plume_kernels.pcg64_words(ours)
    assert words is not None
    n, total = 50, 200000                # 600150 normals: ~1500 take the ziggurat's slow paths
    ages, directions, uniforms = np.empty(n), np.empty((n, 3)), np.empty(n)
    noise = np.empty((total, 3))
    plume_kernels.draw(words, n, total, 0.032, ages, directions, uniforms, noise)
    np.testing.assert_array_equal(ages, theirs.random(n) * 0.032)
    np.testing.assert_array_equal(directions, theirs.normal(size=(n, 3)))
    np.testing.assert_array_equal(uniforms, theirs.random((n, 1))[:, 0])
    np.testing.assert_array_equal(noise, theirs.normal(size=(total, 3)))
    assert abs(noise).max() > 3.7        # values from the tail beyond the ziggurat's base
    assert ours.bit_generator.state == theirs.bit_generator.state
    assert ours.random() == theirs.random()


def test_another_bit_generator_draws_with_numpy_and_matches_the_reference():
    """A plume given a non-PCG64 generator draws with numpy's own calls: same plume."""
    assert plume_kernels.pcg64_words(np.random.Generator(np.random.MT19937(3))) is None
    arena = (np.zeros(3), np.array([6.0, 3.0, 0.6]))
    params = FilamentPlumeParams(source_position=(5.5, 1.5, 0.05), max_filaments=300)
    fast = FilamentPlume(params, arena, np.random.Generator(np.random.MT19937(3)))
    ref = ReferenceFilamentPlume(params, arena, np.random.Generator(np.random.MT19937(3)))
    assert fast._words is None
    flow = UniformFlow((-0.6, 0.1, 0.0)).velocity
    for k in range(400):
        fast.step(0.032 * k, 0.032, flow)
        ref.step(0.032 * k, 0.032, flow)
    assert_same_state(fast, ref, 12.8)

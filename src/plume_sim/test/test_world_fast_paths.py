"""The world's fast paths give what the plain computations give.

The line-of-sight check skips bodies far from the segment before the cylinder test and
decides the clear cases in scalar arithmetic (:func:`segment_blocked_clear`), all pairs at
once in :meth:`World.lines_of_sight`; the meandering flow's frozen series is interpolated by
a compiled kernel. They are compared with the plain computations (the cylinder test for every
body; the numpy interpolation) on random configurations, to the bit.
"""

import numpy as np

from plume_sim.core.channels import segment_blocked, segment_blocked_clear
from plume_sim.core.flow import FrozenSeries, MeanderingFlow
from plume_sim.core.world import World


def plain_line_of_sight(world, a_name, b_name):
    """Every other body through the cylinder test, as the world did without the pre-check."""
    va, vb = world.vehicles[a_name], world.vehicles[b_name]
    a = va.pose()[:3] + (0.0, 0.0, 0.9 * va.height)
    b = vb.pose()[:3] + (0.0, 0.0, 0.9 * vb.height)
    return not any(segment_blocked(a, b, other.pose()[:3], other.radius, other.height)
                   for name, other in world.vehicles.items() if name not in (a_name, b_name))


def test_line_of_sight_matches_the_cylinder_test_for_every_body():
    """Crowded random teams (many occlusions and near misses): same answer for every pair."""
    rng = np.random.default_rng(4)
    blocked = 0
    for trial in range(40):
        n = int(rng.integers(3, 9))
        spread = rng.uniform(0.2, 1.5)
        robots = [{'name': f'k{i}', 'platform': 'khepera4',
                   'start': {'x': 2.0 + rng.uniform(0, spread), 'y': 1.0 + rng.uniform(0, spread),
                             'z': 0.0, 'yaw': 0.0}} for i in range(n)]
        world = World.from_config({'scenario': 'wind_tunnel'}, robots, seed=trial)
        if trial % 5 == 0:
            world.silenced.add('k0')             # its IR board is off
        every_pair = world.lines_of_sight(world.robot_names)
        for a in world.robot_names:
            for b in world.robot_names:
                if a != b:
                    expected = plain_line_of_sight(world, a, b) and \
                        not {a, b} & world.silenced
                    assert world.line_of_sight(a, b) == expected, (trial, a, b)
                    assert every_pair[(a, b)] == expected, (trial, a, b)
                    blocked += not expected
    assert blocked > 50                      # the configurations do occlude


def test_the_scalar_cylinder_test_answers_as_the_numpy_one_or_not_at_all():
    """Near misses at the radius, the bottom and the top: a scalar answer is numpy's answer."""
    rng = np.random.default_rng(11)
    undecided = 0
    for trial in range(20000):
        a = rng.uniform(-3, 3, 3)
        b = a + rng.uniform(-1, 1, 3) * (trial % 7 != 0)       # some zero-length segments
        s = rng.uniform(-0.2, 1.2)
        radius, height = rng.uniform(0.01, 0.5), rng.uniform(0.05, 0.5)
        closest = a + min(max(s, 0.0), 1.0) * (b - a)
        normal = np.array([-(b - a)[1], (b - a)[0]])
        normal = normal / (np.linalg.norm(normal) or 1.0)
        # the axis at (about) the radius from the closest point, its base near its z bounds
        offset = radius * (1.0 + rng.choice([0.0, 1e-15, -1e-15, 1e-6, -1e-6, -0.5, 0.5]))
        centre = np.r_[closest[:2] + offset * normal,
                       closest[2] - rng.choice([0.0, height, 0.5 * height, 1e-15, -1e-15])]
        expected = segment_blocked(a, b, centre, radius, height)
        answer = segment_blocked_clear(*a, *b, *centre, radius, height)
        if answer is None:
            undecided += 1
        else:
            assert answer == expected, (trial, a, b, centre, radius, height)
    assert 0 < undecided < 20000 * 0.7


def plain_at_lag(series, lag):
    """FrozenSeries.at_lag in numpy (the computation before the compiled kernel)."""
    lag = np.clip(np.asarray(lag, dtype=float), 0.0, (series.n - 2) * series.period)
    k = lag / series.period
    k0 = np.floor(k).astype(int)
    frac = (k - k0)[:, None]
    i0 = (series._head - k0) % series.n
    i1 = (series._head - k0 - 1) % series.n
    return (1 - frac) * series._buf[i0] + frac * series._buf[i1]


def test_frozen_series_lag_matches_the_numpy_interpolation():
    """Lags inside, before and beyond the kept history, as the series advances."""
    series = FrozenSeries(np.random.default_rng(2), [0.2, 0.05], 5.0, history=12.0)
    rng = np.random.default_rng(3)
    for step in range(200):
        series.advance_to(0.032 * step)
        lag = rng.uniform(-2.0, 16.0, size=50)
        np.testing.assert_array_equal(series.at_lag(lag), plain_at_lag(series, lag))
    nan = series.at_lag(np.array([np.nan, 1.0]))
    assert np.isnan(nan[0]).all() and np.isfinite(nan[1]).all()


def test_meandering_velocity_is_the_lagged_direction_and_speed():
    """v = (cos a along + sin a cross) (U + du), w = mean vz, a and du at the point's lag."""
    flow = MeanderingFlow((-1.0, 0.2, 0.01), np.random.default_rng(7), direction_std=0.3,
                          inlet=(14.0, 1.9, 0.3), length=20.0)
    for step in range(100):
        flow.step(0.032 * step, 0.032)
    pts = np.random.default_rng(1).uniform([-5, -1, 0], [20, 5, 1], size=(300, 3))
    downstream = (pts - flow.inlet) @ flow.along
    pert = plain_at_lag(flow.series, np.maximum(downstream, 0.0) / flow.speed)
    angle, speed = pert[:, 0], flow.speed + pert[:, 1]
    expected = (np.cos(angle)[:, None] * flow.along + np.sin(angle)[:, None] * flow.cross) * \
        speed[:, None]
    expected[:, 2] = flow.mean_velocity[2]
    np.testing.assert_array_equal(flow.velocity(pts, 3.2), expected)


def test_vertical_segments_are_left_to_numpy():
    """A vertical sight line: numpy's answer depends on the direction, so no scalar answer."""
    a, b, centre = (1.0, 1.0, 0.1), (1.0, 1.0, 1.0), (1.05, 1.0, 0.0)
    assert segment_blocked(np.array(a), np.array(b), np.array(centre), 0.1, 0.3)
    assert not segment_blocked(np.array(b), np.array(a), np.array(centre), 0.1, 0.3)
    assert segment_blocked_clear(*a, *b, *centre, 0.1, 0.3) is None
    assert segment_blocked_clear(*b, *a, *centre, 0.1, 0.3) is None

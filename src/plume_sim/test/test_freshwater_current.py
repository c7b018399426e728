"""The non-uniform current of the Part V plume (25.1): base + hose jet + frozen eddies."""

import math

import numpy as np
import pytest

from plume_sim.core.currents import MarineCurrent, make_marine_current
from plume_sim.core.world import World

BASE = (-0.05, 0.0, 0.0)
SOURCE = (100.0, 20.0, 0.0)


def _current(**kwargs):
    return MarineCurrent(BASE, SOURCE, np.random.default_rng(3), **kwargs)


def test_jet_decays_downstream_and_is_absent_upstream():
    """Round-jet excess speed 6.2 U0 D / xi along the current, nothing behind the hose."""
    current = _current(eddy_speed=0.0)
    axis = np.array([[95.0, 20.0, 0.0], [90.0, 20.0, 0.0], [50.0, 20.0, 0.0],
                     [105.0, 20.0, 0.0], [95.0, 25.0, 0.0]])
    jet = current.jet_velocity(axis)
    assert jet[0, 0] == pytest.approx(-6.2 * 10.0 * 0.0113 / 5.0, rel=1e-6)
    assert jet[1, 0] == pytest.approx(jet[0, 0] / 2.0, rel=1e-6)
    assert 0.01 < abs(jet[2, 0]) < 0.02                   # 1.4 cm/s 50 m down-flow
    assert np.all(jet[3] == 0.0)                          # up-flow of the hose
    assert abs(jet[4, 0]) < 1e-6                          # 5 m to the side, 5 m down-flow
    assert np.all(jet[:, 1:] == 0.0)
    near = current.jet_velocity(np.array([[99.99, 20.0, 0.0]]))
    assert near[0, 0] == pytest.approx(-10.0)             # capped at the outlet speed


def test_eddies_are_divergence_free_with_the_given_rms_and_frozen():
    """The eddy field has no sources, about the configured rms speed, and moves with the base."""
    current = _current(outlet_speed=0.0, eddy_speed=0.01, eddy_length=15.0)
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(0, 108, 4000), rng.uniform(0, 40, 4000),
                           np.zeros(4000)])
    eddy = current.eddy_velocity(pts, 0.0)
    rms = math.sqrt(np.mean(np.sum(eddy[:, :2] ** 2, axis=1)))
    assert rms == pytest.approx(0.01, rel=0.3)
    h = 1e-4
    dx = (current.eddy_velocity(pts + [h, 0, 0], 0.0) -
          current.eddy_velocity(pts - [h, 0, 0], 0.0)) / (2 * h)
    dy = (current.eddy_velocity(pts + [0, h, 0], 0.0) -
          current.eddy_velocity(pts - [0, h, 0], 0.0)) / (2 * h)
    assert np.max(np.abs(dx[:, 0] + dy[:, 1])) < 1e-8
    # frozen: what is at p at t = 0 is at p + U t at t
    later = current.eddy_velocity(pts + np.array(BASE) * 40.0, 40.0)
    assert np.allclose(later, eddy)
    total = current.velocity(pts, 0.0)
    assert np.allclose(total, np.array(BASE) + eddy)


def test_one_point_queries_match_the_array_path():
    """The vehicles' one-point queries take a float path: the same field to round-off."""
    current = _current()
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(60, 108, 300), rng.uniform(10, 30, 300),
                           -rng.uniform(0, 1, 300)])
    pts[:50, 1] = 20.0                                     # on the jet's axis
    many = current.velocity(pts, 12.5)
    one = np.vstack([current.velocity(p[None, :], 12.5) for p in pts])
    assert np.allclose(one, many, rtol=1e-12, atol=1e-15)
    assert np.allclose(current.mean_velocity, BASE)


def test_world_builds_the_marine_current_and_reports_the_base():
    """``flow: {model: marine_current}`` in a marine scenario: the mean is the base current."""
    flow = {'model': 'marine_current', 'velocity': list(BASE), 'source': list(SOURCE)}
    world = World.from_config({'scenario': 'freshwater_plume', 'overrides': {'flow': flow}},
                              [], seed=4)
    assert world.mean_flow.tolist() == list(BASE)
    local = world.flow(np.array([[95.0, 20.0, 0.0], [40.0, 10.0, 0.0]]))
    assert local[0, 0] < -0.15                            # jet 5 m from the hose
    assert 0.0 < np.linalg.norm(local[1] - BASE) < 0.05   # an eddy far from it
    world.set_mean_flow((-0.1, 0.0, 0.0))                 # mission events still work
    assert world.mean_flow.tolist() == [-0.1, 0.0, 0.0]


@pytest.mark.parametrize('cfg, match', [
    ({'model': 'marine_current', 'velocity': list(BASE)}, 'source'),
    ({'model': 'marine_current', 'source': list(SOURCE), 'swirl': 1}, 'unknown'),
    ({'model': 'marine_current', 'source': list(SOURCE), 'eddy_speed': -1}, 'eddy_speed'),
    ({'model': 'marine_current', 'source': list(SOURCE), 'eddy_length': 0}, 'eddy_length'),
    ({'model': 'marine_current', 'source': list(SOURCE), 'eddy_modes': 0}, 'eddy_modes'),
    ({'model': 'marine_current', 'source': [1, 2]}, 'source'),
])
def test_bad_configs_name_the_field(cfg, match):
    with pytest.raises(ValueError, match=match):
        make_marine_current(cfg, np.random.default_rng(0))

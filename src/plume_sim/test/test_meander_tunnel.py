"""The meandering wind-tunnel scenario keeps its plume inside the tunnel at the start line.

The centreline is measured as the mean crosswind position of the filaments in a 1 m slab
around the start line (x = 0.7 m, 13 m downwind of the source), sampled every 0.5 s after the
plume has crossed the tunnel; its offset from the source's axis must stay well inside the
walls (1.6 m and 1.9 m from the axis).
"""

import os

import numpy as np
import pytest

from plume_sim.core.scenarios import build
from plume_sim.core.world import World

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))


def centreline_offsets(cfg: dict, seed: int, duration: float, x_line: float = 0.7,
                       half_slab: float = 0.5) -> np.ndarray:
    """Return the centreline offsets (m) from the source axis at ``x_line``, every 0.5 s."""
    world = World(cfg, seed=seed)
    axis = float(cfg['source']['position'][1])
    every = int(round(0.5 / world.dt))
    offsets, step = [], 0
    while world.t < duration:
        world.step()
        step += 1
        if world.t < 25.0 or step % every:
            continue
        positions, _ = world.plume.filaments()
        near = np.abs(positions[:, 0] - x_line) < half_slab
        offsets.append(positions[near, 1].mean() - axis if near.sum() >= 3 else np.nan)
    return np.asarray(offsets)


@pytest.fixture
def in_workspace(monkeypatch):
    """Resolve config/scenarios/*.yaml from the workspace root."""
    monkeypatch.chdir(ROOT)


def test_meandering_tunnel_keeps_the_plume_inside_the_walls(in_workspace):
    cfg = build('wind_tunnel_meandering.yaml')
    assert cfg['flow']['model'] == 'meandering'
    offsets = centreline_offsets(cfg, seed=4, duration=160.0)
    wall = min(cfg['source']['position'][1] - cfg['arena']['min'][1],
               cfg['arena']['max'][1] - cfg['source']['position'][1])
    assert np.isfinite(offsets).all()            # the plume always reaches the start line
    rms = float(np.sqrt(np.mean(offsets ** 2)))
    assert 0.15 < rms < 0.5 * wall                # it meanders, well inside the walls
    assert float(np.percentile(np.abs(offsets), 95)) < 0.8 * wall
    # and it does meander: the offset changes sign over the run
    assert offsets.min() < -0.1 and offsets.max() > 0.1


def test_the_former_meander_pushed_the_plume_against_the_walls(in_workspace):
    """The check above can fail: with the former 0.15 rad direction noise the centreline
    offset at the start line reached the walls."""
    cfg = build('wind_tunnel_meandering.yaml')
    cfg['flow'] = dict(cfg['flow'], direction_std=0.15)
    offsets = centreline_offsets(cfg, seed=4, duration=160.0)
    wall = min(cfg['source']['position'][1] - cfg['arena']['min'][1],
               cfg['arena']['max'][1] - cfg['source']['position'][1])
    finite = offsets[np.isfinite(offsets)]
    assert float(np.percentile(np.abs(finite), 95)) > 0.8 * wall or not np.isfinite(
        offsets).all()

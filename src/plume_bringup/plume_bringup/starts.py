"""Start recipes of 18.2.1: where a mission's robots start when the file gives no poses.

A mission either gives every robot an explicit ``start`` pose or names a recipe::

    start: {recipe: right, x: 0.7, offset: 0.5, spacing: 0.25, yaw_jitter: 0.2,
            position_jitter: 0.03, seed: null}

``right`` / ``left``: a crosswind line centred ``offset`` m to the right (-y) / left (+y) of
the source's crosswind coordinate (or of ``y``), robots ``spacing`` m apart in formation order
of decreasing crosswind bias b_cw, facing upwind within ``yaw_jitter`` (rad), each position
jittered by ``position_jitter`` (m, the trials' placement error); ``scattered``: uniform in a
``scatter_x`` x ``2 scatter_y`` m box around the plume axis, at least ``min_separation`` m
apart, headings within +-pi/2 of upwind; ``centre``: the line on the axis. The draws come from
the stream ``start`` of the recipe's ``seed`` (default: the run's seed), so every seed of a
sweep starts differently and the graph and the headless runner start identically.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Dict, List, Mapping, Sequence, Tuple

import numpy as np

from formation_control.config import load_formation
from plume_common.seeding import stream
from plume_sim.core.scenarios import build

RECIPES = ('right', 'left', 'scattered', 'centre')
START_DEFAULTS: Dict[str, Any] = {
    'recipe': 'right', 'x': 0.7, 'y': None, 'z': 0.0, 'offset': 0.5, 'spacing': 0.25,
    'yaw_jitter': 0.2, 'position_jitter': 0.03, 'scatter_x': 0.8, 'scatter_y': 1.0,
    'min_separation': 0.22, 'seed': None}


def start_settings(values: Mapping[str, Any], where: str = 'mission.start') -> Dict[str, Any]:
    """Return validated recipe settings (defaults filled in).

    Raises
    ------
    ValueError
        Naming ``where.<field>`` for an unknown field, recipe or a non-number.
    """
    out = dict(START_DEFAULTS)
    for key, value in dict(values or {}).items():
        if key not in START_DEFAULTS:
            raise ValueError(f'{where}.{key}: unknown field; allowed: '
                             f'{", ".join(sorted(START_DEFAULTS))}')
        out[key] = value
    if out['recipe'] not in RECIPES:
        raise ValueError(f'{where}.recipe: must be one of {", ".join(RECIPES)}, got '
                         f'{out["recipe"]!r}')
    for key, value in out.items():
        if key in ('recipe',) or value is None:
            continue
        if key == 'seed':
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f'{where}.seed: expected a non-negative integer, got {value!r}')
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(float(value)):
            raise ValueError(f'{where}.{key}: expected a number, got {value!r}')
    return out


def start_poses(robot_ids: Sequence[str], crosswind_bias: Sequence[float], source_y: float,
                settings: Mapping[str, Any], seed: int) -> Dict[str, Tuple[float, float, float]]:
    """Return ``{robot: (x, y, yaw)}`` (m, m, rad) of a recipe (see the module docstring)."""
    cfg = start_settings(settings)
    rng = stream(int(cfg['seed'] if cfg['seed'] is not None else seed), 'start')
    n = len(robot_ids)
    x0 = float(cfg['x'])
    centre_y = float(source_y) if cfg.get('y') is None else float(cfg['y'])
    poses: Dict[str, Tuple[float, float, float]] = {}
    if cfg['recipe'] in ('right', 'left', 'centre'):
        sign = {'right': -1.0, 'left': 1.0, 'centre': 0.0}[cfg['recipe']]
        order = sorted(range(n), key=lambda i: -crosswind_bias[i])  # leftmost first
        for rank, i in enumerate(order):
            y = centre_y + sign * cfg['offset'] + (0.5 * (n - 1) - rank) * cfg['spacing']
            poses[robot_ids[i]] = (x0 + rng.normal(0.0, cfg['position_jitter']),
                                   y + rng.normal(0.0, cfg['position_jitter']),
                                   rng.uniform(-cfg['yaw_jitter'], cfg['yaw_jitter']))
        return poses
    placed: List[np.ndarray] = []
    for rid in robot_ids:
        for _ in range(1000):
            p = np.array([x0 + rng.uniform(-0.5, 0.5) * cfg['scatter_x'],
                          centre_y + rng.uniform(-1.0, 1.0) * cfg['scatter_y']])
            if all(np.linalg.norm(p - q) >= cfg['min_separation'] for q in placed):
                break
        placed.append(p)
        poses[rid] = (float(p[0]), float(p[1]), rng.uniform(-math.pi / 2, math.pi / 2))
    return poses


def resolve_start(mission, seed: int):
    """Return ``mission`` with a recipe's poses written into its robots (a copy).

    Without a mission-level ``start`` recipe the mission is returned unchanged. The robots of
    the formation get the recipe's ``x``, ``y`` and ``yaw``; ``z`` stays the robot's own
    (a flyer's start height). The source comes from the mission's world (scenario and
    overrides), the crosswind biases from its formation file.
    """
    if not getattr(mission, 'start', None):
        return mission
    world = dict(mission.world)
    overrides = dict(world.get('overrides') or {})
    if 'time_step' in world:
        overrides['time_step'] = world['time_step']
    source = build(world['scenario'], **overrides)['source']['position']
    names = [r.name for r in mission.robots]
    ids, bias = names, [0.0] * len(names)
    if mission.formation is not None:
        shape = load_formation(mission.formation)
        ids = [r for r in shape.robot_ids if r in names]
        bias = [shape.crosswind_bias[list(shape.robot_ids).index(r)] for r in ids]
    poses = start_poses(ids, bias, float(source[1]), mission.start, seed)
    out = copy.copy(mission)
    out.robots = [copy.deepcopy(r) for r in mission.robots]
    out.raw = copy.deepcopy(mission.raw)
    for i, robot in enumerate(out.robots):
        if robot.name in poses:
            x, y, yaw = poses[robot.name]
            robot.start.update({'x': float(x), 'y': float(y), 'yaw': float(yaw)})
            out.raw['robots'][i]['start'] = dict(robot.start)
    out.raw.pop('start', None)
    out.start = None
    return out

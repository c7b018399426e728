"""The world set-up: everything a :class:`~plume_sim.core.world.World` is built from (ROS-free).

The world node reads only this, never a mission file: the launcher resolves the mission
(overrides, start recipe, seed) and writes the set-up to ``<run_dir>/world.yaml``
(``plume_bringup.world_setup``); the headless runner builds its world from the same dict
with :func:`build_world`. File contract (a YAML mapping; units m, rad, s)::

    name: tunnel_line3            # str, the mission name (world/info ``scenario``)
    seed: 1                       # int >= 0, the world seed
    world:                        # the mission's world block (World.from_config)
      scenario: wind_tunnel
      time_step: 0.032
      overrides: {wind_speed: 1.0}
    robots:                       # every robot, with an explicit start pose
      - {name: k1, platform: khepera4, start: {x: 0.7, y: 1.2, z: 0.0, yaw: 0.1}}
    events:                       # the mission's events list as written (may be empty);
      - {t: 60.0, silence: k1}    #   the world applies its world actions (core.events)

A robot may also carry ``options`` (vehicle options, :func:`plume_sim.core.vehicles.make_vehicle`)
and ``modem`` (bool, overrides the platform's ``has_modem``). Every problem raises
``ValueError`` naming the file and the field.
"""

from __future__ import annotations

import copy
import math
import pathlib
from typing import Any, Dict, List, Mapping, Optional, Sequence

from plume_sim.core.events import Event, world_events

SETUP_KEYS = ('name', 'seed', 'world', 'robots', 'events', 'formation_edges')
ROBOT_KEYS = ('name', 'platform', 'start', 'options', 'modem')
POSE_KEYS = ('x', 'y', 'z', 'yaw')


def _number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(float(value)):
        raise ValueError(f'{where}: expected a finite number, got {value!r}')
    return float(value)


def _robot(where: str, raw: Any) -> Dict[str, Any]:
    if not isinstance(raw, Mapping):
        raise ValueError(f'{where}: expected a mapping {{name, platform, start}}, got {raw!r}')
    unknown = sorted(set(raw) - set(ROBOT_KEYS))
    if unknown:
        raise ValueError(f'{where}: unknown field(s) {unknown}; allowed: {list(ROBOT_KEYS)}')
    for key in ('name', 'platform'):
        if not isinstance(raw.get(key), str) or not raw.get(key):
            raise ValueError(f'{where}.{key}: expected a non-empty string, got '
                             f'{raw.get(key)!r}')
    start = raw.get('start')
    if not isinstance(start, Mapping) or set(start) != set(POSE_KEYS):
        raise ValueError(f'{where}.start: expected an explicit pose {{x, y, z, yaw}}, got '
                         f'{start!r}')
    robot = {'name': raw['name'], 'platform': raw['platform'],
             'start': {k: _number(f'{where}.start.{k}', start[k]) for k in POSE_KEYS}}
    if raw.get('options') is not None:
        if not isinstance(raw['options'], Mapping):
            raise ValueError(f'{where}.options: expected a mapping, got {raw["options"]!r}')
        robot['options'] = copy.deepcopy(dict(raw['options']))
    if raw.get('modem') is not None:
        if not isinstance(raw['modem'], bool):
            raise ValueError(f'{where}.modem: expected true or false, got {raw["modem"]!r}')
        robot['modem'] = raw['modem']
    return robot


def check_world_setup(data: Any, where: str = 'world set-up') -> Dict[str, Any]:
    """Validate a set-up mapping (see the module docstring) and return a normalised copy.

    Raises
    ------
    ValueError
        naming ``where`` and the offending field.
    """
    if not isinstance(data, Mapping):
        raise ValueError(f'{where}: expected a mapping with {list(SETUP_KEYS)}, got '
                         f'{type(data).__name__}')
    unknown = sorted(set(data) - set(SETUP_KEYS))
    if unknown:
        raise ValueError(f'{where}: unknown key(s) {unknown}; allowed: {list(SETUP_KEYS)}')
    missing = [k for k in ('name', 'seed', 'world', 'robots') if k not in data]
    if missing:
        raise ValueError(f'{where}: missing key(s) {missing}')
    name = data['name']
    if not isinstance(name, str) or not name:
        raise ValueError(f'{where}.name: expected a non-empty string, got {name!r}')
    seed = data['seed']
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f'{where}.seed: expected a non-negative integer, got {seed!r}')
    world = data['world']
    if not isinstance(world, Mapping) or not ('scenario' in world or 'arena' in world):
        raise ValueError(f'{where}.world: expected a world block with a scenario, got '
                         f'{world!r}')
    robots_raw = data['robots']
    if not isinstance(robots_raw, (list, tuple)):
        raise ValueError(f'{where}.robots: expected a list, got {robots_raw!r}')
    robots = [_robot(f'{where}.robots[{i}]', r) for i, r in enumerate(robots_raw)]
    names = [r['name'] for r in robots]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ValueError(f'{where}.robots: duplicate name(s) {duplicates}')
    events = data.get('events') or []
    if not isinstance(events, (list, tuple)):
        raise ValueError(f'{where}.events: expected a list, got {events!r}')
    edges = []
    for i, edge in enumerate(data.get('formation_edges') or []):
        if (not isinstance(edge, (list, tuple)) or len(edge) != 2
                or any(end not in names for end in edge)):
            raise ValueError(f'{where}.formation_edges[{i}]: expected two robot names of '
                             f'{names}, got {edge!r}')
        edges.append([str(edge[0]), str(edge[1])])
    return {'name': name, 'seed': int(seed), 'world': copy.deepcopy(dict(world)),
            'robots': robots, 'events': copy.deepcopy(list(events)), 'formation_edges': edges}


def read_world_setup(path: str) -> Dict[str, Any]:
    """Read and validate a set-up YAML file (``world_file`` of the world node).

    Raises
    ------
    ValueError
        naming the file: missing, not YAML, or not the contract of the module docstring.
    """
    import yaml
    p = pathlib.Path(path)
    if not p.is_file():
        raise ValueError(f'world_file: {path} does not exist')
    try:
        data = yaml.safe_load(p.read_text())
    except yaml.YAMLError as error:
        raise ValueError(f'world_file {path}: not valid YAML ({error})') from None
    return check_world_setup(data, where=f'world_file {path}')


def write_world_setup(path: str, setup: Mapping[str, Any]) -> pathlib.Path:
    """Validate ``setup`` and write it as YAML to ``path``; return the path."""
    import yaml
    p = pathlib.Path(path)
    p.write_text(yaml.safe_dump(check_world_setup(setup), sort_keys=False))
    return p


def parse_robot_spec(spec: str) -> Dict[str, Any]:
    """Parse ``'name platform x y z yaw'`` (the world node's ``robots`` parameter).

    Raises
    ------
    ValueError
        naming the parameter entry when it is malformed.
    """
    parts = spec.split()
    if len(parts) != 6:
        raise ValueError(f"robots: entry {spec!r} must be 'name platform x y z yaw'")
    try:
        x, y, z, yaw = (float(v) for v in parts[2:])
    except ValueError:
        raise ValueError(f'robots: entry {spec!r} has a non-numeric pose') from None
    return {'name': parts[0], 'platform': parts[1],
            'start': {'x': x, 'y': y, 'z': z, 'yaw': yaw}}


def setup_from_specs(scenario: str, robot_specs: Sequence[str] = (), seed: int = 1,
                     name: Optional[str] = None) -> Dict[str, Any]:
    """Return the set-up of a scenario and ``'name platform x y z yaw'`` robots (no file)."""
    return check_world_setup({
        'name': name or scenario, 'seed': int(seed), 'world': {'scenario': scenario},
        'robots': [parse_robot_spec(s) for s in robot_specs if s.strip()], 'events': []})


def build_world(setup: Mapping[str, Any]):
    """Build the :class:`~plume_sim.core.world.World` of a set-up (validated first)."""
    from plume_sim.core.world import World
    setup = check_world_setup(setup)
    return World.from_config(setup['world'], setup['robots'], setup['seed'])


def setup_events(setup: Mapping[str, Any], world=None) -> List[Event]:
    """Return the set-up's world events (:func:`plume_sim.core.events.world_events`).

    Controller actions (``set_mode``) are skipped; with ``world`` the events are checked
    against it.
    """
    return world_events(setup.get('events') or None, world)


__all__ = ['build_world', 'check_world_setup', 'parse_robot_spec', 'POSE_KEYS',
           'read_world_setup', 'ROBOT_KEYS', 'setup_events', 'setup_from_specs', 'SETUP_KEYS',
           'write_world_setup']

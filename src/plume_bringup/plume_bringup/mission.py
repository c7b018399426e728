"""Mission files: load, validate and resolve (ROS-free).

A mission YAML in ``config/missions/`` names the scenario, the robots, their platform, role,
start pose and sensor-driver flavours, the formation and the controller parameter files. Every
problem is reported as a :class:`MissionError` naming the file and the field (for example
``config/missions/x.yaml: mission.robots[2].drivers.wind: unknown flavour 'hw'``); the launcher
turns it into a non-zero exit *before* anything starts.

Schema (units: m, rad, s)::

    mission:
      name: tunnel_rectangle5          # str, required
      description: "..."               # str
      seed: 1                          # int >= 0
      duration: 200.0                  # s, sim-time timeout (> 0)
      world:
        scenario: wind_tunnel          # plume_sim scenario name, required
        time_step: 0.032               # s, world step
        real_time_factor: 0.0          # 0 = as fast as the slowest subscriber allows
        overrides: {}                  # scenario parameters (see plume_sim.core.scenarios)
      formation: formations/rectangle5.yaml   # path relative to config/ (tracers only)
      params: [params/tracer_tunnel.yaml]     # ROS 2 parameter files relative to config/
      end: {source_declared: true, reach_source_x: true}   # plume_bringup.end_rule: also
                                       # stop_distance, arrival_radius, success_radius (m)
      events: [{t: 30.0, set_mode: windless}, {t: 60.0, silence: k5}]   # plume_bringup.events
      record: {enabled: true, segment_duration: 30.0, storage: mcap}
      on_robot_exit: continue          # a robot host dying after the start: the rest go on
                                       # without it (continue), or the mission ends (abort)
      robots:
        - name: k1                     # ROS namespace, [a-z][a-z0-9_]*
          platform: khepera4           # khepera3 | khepera4 | flyer | medusa | unicycle
          role: tracer                 # tracer|follower|leader|marine_leader|baseline|passive
          start: {x: 1.0, y: 1.9, z: 0.0, yaw: 0.0}
          drivers: {wind: sim, odour: sim, range_bearing: sim}   # sim | serial | emulated
          hardware: {odour: {port: /dev/ttyUSB0, baud: 115200}}  # serial flavour settings
          params: {}                   # per-robot ROS parameter overrides
                                       # ({<node>: {name: value}} or {name: value} for all)

Every parameter the files and the robots' ``params`` give a node is checked against what that
node declares (:mod:`plume_bringup.param_schema`): a name no node it reaches declares (ROS
would ignore it) and a value rclpy would reject are errors too, naming the file, the section
and the parameter (``mission.params[0]: <file>: section '/**': centring_gian: ...``) or the
robot's field (``mission.robots[1].params.tracer.centring_gian: ...``).
"""

from __future__ import annotations

import copy
import dataclasses
import os
import pathlib
import re
from typing import Any, Dict, List, Mapping, Optional, Tuple

import yaml
from plume_common import yaml_io

from plume_bringup.end_rule import END_DEFAULTS, end_problem
from plume_bringup.events import validate_events
from formation_control.config import load_formation
from plume_bringup.starts import start_settings
from plume_sim.core.scenarios import build as build_scenario

PLATFORMS = ('khepera3', 'khepera4', 'flyer', 'medusa', 'unicycle')
ROLES = ('tracer', 'follower', 'leader', 'marine_leader', 'baseline', 'passive')
FLAVOURS = ('sim', 'serial', 'emulated')
#: sensors with an emulated board: the serial driver on a pty fed by the world (sim only)
EMULATED_SENSORS = ('odour', 'wind')
SENSORS = ('wind', 'odour', 'range_bearing', 'salinity', 'modem', 'gps_compass', 'base')
NAME_PATTERN = re.compile(r'[a-z][a-z0-9_]*')     # whole names only: fullmatch

MISSION_KEYS = {'name', 'description', 'seed', 'duration', 'world', 'formation', 'params',
                'end', 'record', 'robots', 'leaders', 'thesis', 'start', 'events',
                'on_robot_exit'}
#: what the launcher does when a robot's host process dies (mission.on_robot_exit)
ROBOT_EXIT_POLICIES = ('continue', 'abort')
WORLD_KEYS = {'scenario', 'time_step', 'real_time_factor', 'overrides'}
END_KEYS = set(END_DEFAULTS)     # the end rule's keys (plume_bringup.end_rule)
RECORD_KEYS = {'enabled', 'segment_duration', 'storage', 'topics'}
ROBOT_KEYS = {'name', 'platform', 'role', 'start', 'drivers', 'hardware', 'params'}
START_KEYS = {'x', 'y', 'z', 'yaw'}
HARDWARE_KEYS = {'port', 'baud', 'calibration_file', 'i2c_bus'}


class MissionError(ValueError):
    """A mission file is malformed; the message names the file and the field."""


@dataclasses.dataclass
class RobotSpec:
    """One robot of a mission."""

    name: str
    platform: str
    role: str
    start: Dict[str, float]
    drivers: Dict[str, str]
    hardware: Dict[str, Dict[str, Any]]
    params: Dict[str, Any]


@dataclasses.dataclass
class Mission:
    """A validated mission."""

    path: pathlib.Path
    name: str
    description: str
    seed: int
    duration: float
    world: Dict[str, Any]
    formation: Optional[pathlib.Path]
    params: List[pathlib.Path]
    end: Dict[str, Any]
    record: Dict[str, Any]
    robots: List[RobotSpec]
    raw: Dict[str, Any]
    #: a start recipe of 18.2.1 (plume_bringup.starts), resolved per seed; None: the robots'
    #: own start poses
    start: Optional[Dict[str, Any]] = None
    #: timed mission events (plume_bringup.events), validated, in file order
    events: List[Any] = dataclasses.field(default_factory=list)
    #: ``continue``: a robot host that dies is reported and dropped, the others go on (its
    #: neighbours drop its stale edges, 17.2.3); ``abort``: the mission ends (exit 3)
    on_robot_exit: str = 'continue'

    def formation_edges(self) -> List[Tuple[str, str]]:
        """Return the formation graph's edges as robot-name pairs (none without a formation)."""
        if self.formation is None:
            return []
        body = yaml_io.safe_load(self.formation.read_text()) or {}
        body = body.get('formation', body)
        names = body.get('robots', [])
        edges = []
        for a, b in body.get('edges', []) or []:
            a = names[a] if isinstance(a, int) else a
            b = names[b] if isinstance(b, int) else b
            edges.append((str(a), str(b)))
        return edges

    def robot(self, name: str) -> RobotSpec:
        """Return the robot called ``name`` or raise :class:`MissionError`."""
        for robot in self.robots:
            if robot.name == name:
                return robot
        raise MissionError(f'{self.path}: --robot {name}: no such robot in mission.robots '
                           f'(have: {", ".join(r.name for r in self.robots)})')


def config_root() -> pathlib.Path:
    """Return the workspace ``config/`` directory (``PLUME_CONFIG_DIR`` overrides)."""
    env = os.environ.get('PLUME_CONFIG_DIR')
    if env:
        return pathlib.Path(env)
    here = pathlib.Path(__file__).resolve()
    for parent in here.parents:
        if (parent / 'config' / 'missions').is_dir():
            return parent / 'config'
    return pathlib.Path.cwd() / 'config'


def _fail(path, field: str, problem: str) -> None:
    raise MissionError(f'{path}: {field}: {problem}')


def _check_keys(path, field: str, mapping: Any, allowed: set, required: set = frozenset()):
    if not isinstance(mapping, Mapping):
        _fail(path, field, f'expected a mapping, got {type(mapping).__name__}')
    for key in mapping:
        if key not in allowed:
            close = [a for a in sorted(allowed) if _similar(str(key), a)]
            hint = f' (did you mean {close[0]!r}?)' if close else ''
            _fail(path, f'{field}.{key}',
                  f'unknown field{hint}; allowed: {", ".join(sorted(allowed))}')
    for key in required:
        if key not in mapping:
            _fail(path, f'{field}.{key}', 'required field is missing')


def _similar(a: str, b: str) -> bool:
    """Return True for names one edit apart or equal ignoring case/underscores."""
    if a.replace('_', '').lower() == b.replace('_', '').lower():
        return True
    if abs(len(a) - len(b)) > 1:
        return False
    previous = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        current = [i]
        for j, cb in enumerate(b, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (ca != cb)))
        previous = current
    return previous[-1] <= 1


def _number(path, field: str, value: Any, minimum: Optional[float] = None,
            strictly: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(path, field, f'expected a number, got {value!r}')
    value = float(value)
    if minimum is not None and (value < minimum or (strictly and value == minimum)):
        _fail(path, field, f'must be {">" if strictly else ">="} {minimum}, got {value}')
    return value


def resolve_mission_path(path, config_dir: Optional[pathlib.Path] = None) -> pathlib.Path:
    """Return the mission file ``path`` names: a path, or a name in ``config/missions``."""
    config_dir = pathlib.Path(config_dir) if config_dir else config_root()
    path = pathlib.Path(path)
    if not path.exists() and (config_dir / 'missions' / path).exists():
        path = config_dir / 'missions' / path
    if not path.exists() and (config_dir / 'missions' / f'{path}.yaml').exists():
        path = config_dir / 'missions' / f'{path}.yaml'
    return path


def read_mission_document(path) -> Dict[str, Any]:
    """Read a mission file's YAML document (``{mission: {...}}``), naming the file on error."""
    path = pathlib.Path(path)
    try:
        document = yaml_io.safe_load(path.read_text())
    except OSError as error:
        raise MissionError(f'{path}: cannot read mission file: {error.strerror}') from error
    except yaml.YAMLError as error:
        raise MissionError(f'{path}: not valid YAML: {error}') from error
    if not isinstance(document, Mapping):
        _fail(path, 'mission', 'top-level key "mission" is missing')
    return dict(document)


def parse_override(text: str) -> tuple:
    """Parse one ``--set key.path=value`` option: the value is read as YAML (``1.5``, ``true``,
    ``[1, 2]``, ``{a: 1}``, plain text).
    """
    if '=' not in text:
        raise MissionError(f'--set {text}: expected key.path=value')
    key, value = text.split('=', 1)
    try:
        parsed = yaml.safe_load(value)
    except yaml.YAMLError:
        parsed = value
    return key.strip(), parsed


def apply_overrides(document: Mapping, overrides: Optional[Mapping[str, Any]], path=''
                    ) -> Dict[str, Any]:
    """Return a deep copy of a mission document with dotted-key overrides applied.

    Keys are paths below ``mission``: ``duration``, ``world.overrides.wind_speed``,
    ``robots[2].start.x``, ``robots.k2.params.tracer.centring_gain`` (a robot by name) or
    ``robots.*.params.tracer.centring_gain`` (every robot). Intermediate mappings are created;
    a list index outside the list, or a path through a non-mapping, is a :class:`MissionError`
    naming the key. The result is validated by the loader like a file.
    """
    document = copy.deepcopy(dict(document))
    for key, value in (overrides or {}).items():
        tokens = [t for t in re.split(r'\.|\[(\d+)\]', str(key)) if t]
        if tokens and tokens[0] == 'mission':
            tokens = tokens[1:]
        if not tokens:
            raise MissionError(f'{path}: override {key!r}: empty key')
        targets = [document.setdefault('mission', {})]
        for i, token in enumerate(tokens):
            last = i == len(tokens) - 1
            following = []
            for target in targets:
                if isinstance(target, list):
                    if token == '*':
                        items = list(range(len(target)))
                    elif token.isdigit() and int(token) < len(target):
                        items = [int(token)]
                    else:
                        named = [j for j, r in enumerate(target)
                                 if isinstance(r, Mapping) and r.get('name') == token]
                        if not named:
                            raise MissionError(f'{path}: override {key!r}: no list item '
                                               f'{token!r}')
                        items = named
                    for j in items:
                        if last:
                            target[j] = copy.deepcopy(value)
                        else:
                            following.append(target[j])
                elif isinstance(target, dict):
                    if last:
                        target[token] = copy.deepcopy(value)
                    else:
                        if target.get(token) is None:
                            target[token] = {}
                        following.append(target[token])
                else:
                    raise MissionError(f'{path}: override {key!r}: {token!r} is below a '
                                       f'{type(target).__name__}, not a mapping')
            targets = following
    return document


def load_mission(path, config_dir: Optional[pathlib.Path] = None,
                 check_ports: bool = True,
                 overrides: Optional[Mapping[str, Any]] = None) -> Mission:
    """Load and validate a mission YAML.

    Parameters
    ----------
    path : str or pathlib.Path or mapping
        Mission file (absolute, or relative to the working directory or to ``config/missions``),
        or an already-read document ``{mission: {...}}`` (then relative files resolve against
        ``config_dir``).
    config_dir : pathlib.Path, optional
        Root for relative ``formation`` and ``params`` paths (default :func:`config_root`).
    check_ports : bool
        Open every serial port a ``serial`` driver names, to fail before anything starts.
    overrides : mapping, optional
        Dotted-key overrides (see :func:`apply_overrides`), applied before validation.

    Raises
    ------
    MissionError
        On any malformed, unknown or inconsistent field, naming the file and the field.
    """
    config_dir = pathlib.Path(config_dir) if config_dir else config_root()
    if isinstance(path, Mapping):
        document = dict(path)
        path = config_dir / 'missions' / f'{(document.get("mission") or {}).get("name", "x")}'
    else:
        path = resolve_mission_path(path, config_dir)
        document = read_mission_document(path)
    if overrides:
        document = apply_overrides(document, overrides, path)
    if not isinstance(document, Mapping) or 'mission' not in document:
        _fail(path, 'mission', 'top-level key "mission" is missing')
    raw = document['mission']
    _check_keys(path, 'mission', raw, MISSION_KEYS, {'name', 'world', 'robots'})
    name = raw['name']
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        _fail(path, 'mission.name', f'expected a lower-case identifier, got {name!r}')
    seed = raw.get('seed', 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        _fail(path, 'mission.seed', f'expected a non-negative integer, got {seed!r}')
    duration = _number(path, 'mission.duration', raw.get('duration', 300.0), 0.0, strictly=True)

    world = raw['world']
    _check_keys(path, 'mission.world', world, WORLD_KEYS, {'scenario'})
    if not isinstance(world['scenario'], str):
        _fail(path, 'mission.world.scenario', 'expected a scenario name')
    _number(path, 'mission.world.time_step', world.get('time_step', 0.032), 0.0, strictly=True)
    _number(path, 'mission.world.real_time_factor', world.get('real_time_factor', 0.0), 0.0)
    if not isinstance(world.get('overrides', {}), Mapping):
        _fail(path, 'mission.world.overrides', 'expected a mapping')

    end = dict(raw.get('end', {}) or {})
    _check_keys(path, 'mission.end', end, END_KEYS)
    problem = end_problem(end)
    if problem:
        _fail(path, f'mission.end.{problem[0]}', problem[1])
    record = {'enabled': True, 'segment_duration': 30.0, 'storage': 'mcap', 'topics': 'all'}
    record.update(raw.get('record', {}) or {})
    _check_keys(path, 'mission.record', record, RECORD_KEYS)
    _number(path, 'mission.record.segment_duration', record['segment_duration'], 0.0, True)
    if record['storage'] not in ('mcap', 'sqlite3'):
        _fail(path, 'mission.record.storage',
              f"expected 'mcap' or 'sqlite3', got {record['storage']!r}")

    formation = None
    if raw.get('formation') is not None:
        formation = _resolve_file(path, 'mission.formation', raw['formation'], config_dir)
    params_field = raw.get('params', []) or []
    if isinstance(params_field, str):
        params_field = [params_field]
    params = [_resolve_file(path, f'mission.params[{i}]', p, config_dir)
              for i, p in enumerate(params_field)]
    for i, param_file in enumerate(params):
        _check_param_file(path, f'mission.params[{i}]', param_file)

    robots_raw = raw['robots']
    if not isinstance(robots_raw, list) or not robots_raw:
        _fail(path, 'mission.robots', 'expected a non-empty list of robots')
    robots = [_robot(path, i, r) for i, r in enumerate(robots_raw)]
    names = [r.name for r in robots]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        _fail(path, 'mission.robots', f'duplicate robot names: {", ".join(duplicates)}')
    _check_parameters(path, params, robots)
    if formation is not None:
        members = [r.name for r in robots if r.role in ('tracer', 'marine_leader', 'follower')]
        _check_formation(path, formation, members)
        _check_formation_model(path, formation, members)
    _check_world(path, world)
    if check_ports:
        for i, robot in enumerate(robots):
            for sensor, flavour in robot.drivers.items():
                if flavour == 'serial':
                    _check_port(path, f'mission.robots[{i}].hardware.{sensor}.port',
                                robot.hardware.get(sensor, {}).get('port'))
    try:
        events = validate_events(raw.get('events'), {r.name: r.role for r in robots})
    except ValueError as error:
        raise MissionError(f'{path}: {error}') from None
    on_robot_exit = raw.get('on_robot_exit', 'continue')
    if on_robot_exit not in ROBOT_EXIT_POLICIES:
        _fail(path, 'mission.on_robot_exit',
              f'expected one of {", ".join(ROBOT_EXIT_POLICIES)}, got {on_robot_exit!r}')
    start = None
    if raw.get('start') is not None:
        try:
            start = start_settings(raw['start'])
        except ValueError as error:
            raise MissionError(f'{path}: {error}') from None
    return Mission(path=path, name=name, description=str(raw.get('description', '')),
                   seed=seed, duration=duration, world=dict(world), formation=formation,
                   params=params, end=end, record=record, robots=robots, raw=dict(raw),
                   start=start, events=events, on_robot_exit=on_robot_exit)


def _resolve_file(path, field: str, value: Any, config_dir: pathlib.Path) -> pathlib.Path:
    if not isinstance(value, str):
        _fail(path, field, f'expected a file path, got {value!r}')
    candidate = pathlib.Path(value)
    for option in (candidate, config_dir / candidate, path.parent / candidate):
        if option.is_file():
            return option.resolve()
    _fail(path, field, f'file {value!r} not found (looked in {config_dir} and {path.parent})')


def _check_param_file(path, field: str, param_file: pathlib.Path) -> None:
    try:
        data = yaml_io.safe_load(param_file.read_text())
    except yaml.YAMLError as error:
        _fail(path, field, f'{param_file} is not valid YAML: {error}')
    if not isinstance(data, Mapping) or not all(
            isinstance(v, Mapping) and 'ros__parameters' in v for v in data.values()):
        _fail(path, field, f'{param_file} is not a ROS 2 parameter file '
                           '(expected <node or /**>: {ros__parameters: {...}})')


def _check_parameters(path, param_files: List[pathlib.Path], robots: List[RobotSpec]) -> None:
    """Check every parameter the mission gives a node: the files' and each robot's ``params``.

    Unknown names (ROS would ignore them) and values rclpy would reject are reported together,
    one line each; a robot's ``params`` come back with integers for doubles made floats
    (see :mod:`plume_bringup.param_schema`).
    """
    from plume_bringup.param_schema import parameter_file_problems, robot_parameter_problems
    problems = []
    for i, param_file in enumerate(param_files):
        problems += [f'{path}: mission.params[{i}]: {problem}'
                     for problem in parameter_file_problems(param_file, robots)]
    for i, robot in enumerate(robots):
        robot.params, found = robot_parameter_problems(robot)
        problems += [f'{path}: mission.robots[{i}].{field}: {problem}'
                     for field, problem in found]
    if problems:
        raise MissionError('\n'.join(problems))


def _robot(path, index: int, raw: Any) -> RobotSpec:
    field = f'mission.robots[{index}]'
    _check_keys(path, field, raw, ROBOT_KEYS, {'name', 'platform', 'role'})
    name = raw['name']
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        _fail(path, f'{field}.name', f'expected a lower-case identifier, got {name!r}')
    if raw['platform'] not in PLATFORMS:
        _fail(path, f'{field}.platform',
              f'unknown platform {raw["platform"]!r}; expected one of {", ".join(PLATFORMS)}')
    if raw['role'] not in ROLES:
        _fail(path, f'{field}.role',
              f'unknown role {raw["role"]!r}; expected one of {", ".join(ROLES)}')
    start = {'x': 0.0, 'y': 0.0, 'z': 0.0, 'yaw': 0.0}
    start_raw = raw.get('start', {}) or {}
    _check_keys(path, f'{field}.start', start_raw, START_KEYS)
    for key, value in start_raw.items():
        start[key] = _number(path, f'{field}.start.{key}', value)
    drivers = dict(raw.get('drivers', {}) or {})
    _check_keys(path, f'{field}.drivers', drivers, set(SENSORS))
    for sensor, flavour in drivers.items():
        problem = flavour_problem(sensor, flavour)
        if problem:
            _fail(path, f'{field}.drivers.{sensor}', problem)
    hardware = dict(raw.get('hardware', {}) or {})
    _check_keys(path, f'{field}.hardware', hardware, set(SENSORS))
    for sensor, settings in hardware.items():
        _check_keys(path, f'{field}.hardware.{sensor}', settings, HARDWARE_KEYS)
        if 'baud' in settings and (not isinstance(settings['baud'], int) or settings['baud'] <= 0):
            _fail(path, f'{field}.hardware.{sensor}.baud',
                  f'expected a positive integer, got {settings["baud"]!r}')
    params = dict(raw.get('params', {}) or {})
    return RobotSpec(name=name, platform=raw['platform'], role=raw['role'], start=start,
                     drivers=drivers, hardware=hardware, params=params)


def _check_world(path, world: Mapping) -> None:
    """Build the scenario with the mission's overrides, so a bad name or value fails now."""
    overrides = dict(world.get('overrides') or {})
    if 'time_step' in world:
        overrides['time_step'] = world['time_step']
    try:
        build_scenario(world['scenario'], **overrides)
    except (ValueError, TypeError, KeyError) as error:
        field = 'mission.world.scenario' if 'unknown scenario' in str(error) else \
            'mission.world.overrides'
        _fail(path, field, str(error))


def _check_formation_model(path, formation: pathlib.Path, robot_names: List[str]) -> None:
    """Load the formation as the tracer does and check its members are mission robots.

    The tracer's loader checks the bias arrays against the formation's robots and the
    graph's connectivity.
    """
    try:
        shape = load_formation(formation)
    except ValueError as error:
        _fail(path, 'mission.formation', str(error))
    missing = [r for r in shape.robot_ids if r not in robot_names and r != shape.follower_id]
    if missing:
        _fail(path, 'mission.formation', f'{formation.name}: formation robots {missing} are not '
                                         f'tracer robots of the mission '
                                         f'(have: {", ".join(robot_names)})')


def _check_formation(path, formation: pathlib.Path, robot_names: List[str]) -> None:
    try:
        data = yaml_io.safe_load(formation.read_text())
    except yaml.YAMLError as error:
        _fail(path, 'mission.formation', f'{formation} is not valid YAML: {error}')
    if not isinstance(data, Mapping):
        _fail(path, 'mission.formation', f'{formation}: expected a mapping')
    body = data.get('formation', data)
    members = body.get('robots') or body.get('members') or body.get('nodes')
    edges = body.get('edges', []) or []
    known = set(robot_names)
    if isinstance(members, list) and members and all(isinstance(m, str) for m in members):
        known_members = set(members)
        missing = sorted(set(robot_names) - known_members) if robot_names else []
        if missing and len(members) == len(robot_names):
            _fail(path, 'mission.formation', f'{formation}: robots {missing} are not members')
        known = known_members
    for i, edge in enumerate(edges):
        if not isinstance(edge, (list, tuple)) or len(edge) != 2:
            _fail(path, f'mission.formation.edges[{i}]', f'{formation}: expected a pair')
        for end in edge:
            if isinstance(end, str) and end not in known:
                _fail(path, f'mission.formation.edges[{i}]',
                      f'{formation}: edge names unknown robot {end!r}')
            if isinstance(end, int) and not 0 <= end < max(len(known), 1):
                _fail(path, f'mission.formation.edges[{i}]',
                      f'{formation}: edge index {end} outside 0..{len(known) - 1}')


def flavour_problem(sensor: str, flavour: Any) -> str:
    """Return why ``flavour`` is not a driver flavour of ``sensor`` ('' when it is)."""
    if flavour not in FLAVOURS:
        return f"unknown flavour {flavour!r}; expected 'sim', 'serial' or 'emulated'"
    if flavour == 'emulated' and sensor not in EMULATED_SENSORS:
        return (f"flavour 'emulated' exists for {' and '.join(EMULATED_SENSORS)} only "
                f'(an emulated board behind the serial driver), not {sensor}')
    return ''


def _check_port(path, field: str, port: Any) -> None:
    if not isinstance(port, str) or not port:
        _fail(path, field, 'a serial driver needs a port (device path or pyserial URL)')
    try:
        import serial
        handle = serial.serial_for_url(port, do_not_open=False, timeout=0)
        handle.close()
    except Exception as error:  # noqa: BLE001 - any failure to open is reported the same way
        _fail(path, field, f'cannot open serial port {port!r}: {error}')

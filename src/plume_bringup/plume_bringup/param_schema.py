"""Parameter schemas of the nodes a mission starts, and the check of a mission's parameters.

ROS-free. ROS ignores a parameter-file entry no node declares, so a typo (``centring_gian``)
runs a whole mission with the default; and rclpy rejects a value whose type differs from the
declared one when the node starts, after the world has. :func:`parameter_file_problems` and
:func:`robot_parameter_problems` find both before anything starts; the mission loader
(:func:`plume_bringup.mission.load_mission`) raises them as ``MissionError``.

Schemas
    A node's schema is ``{parameter: default}``; the default's ROS type is the parameter's
    type. Each is collected from the ROS-free table the node declares from:

    ======================== =====================================================================
    node                     table
    ======================== =====================================================================
    ``tracer``               ``formation_control.core.tracer.TracerParams`` fields and
                             ``formation_control.config.NODE_PARAMETERS``
    ``follower``             ``range_follower.core.follower.FollowerParams`` fields and
                             ``NODE_DEFAULTS``
    ``leader``               ``range_follower.leader.LEADER_PARAMETERS``
    ``baseline``             ``formation_control.core.baselines.BaselineParams`` fields and
                             ``NODE_PARAMETERS``
    sim ``*_driver``         ``sensor_drivers.core.parameters.sim_driver_parameters`` (the
                             rig's dataclass, ``sensor_drivers.core.rigs``)
    serial ``*_driver``      ``sensor_drivers.core.parameters.serial_driver_parameters``
    ``emulated_*_board``     ``sensor_drivers.core.parameters.emulated_board_parameters``
    ``wind_calibration``     ``sensor_drivers.core.parameters.WIND_CALIBRATION_PARAMETERS``
    ``world``                ``plume_sim.node_parameters.WORLD_NODE_PARAMETERS``
    ``recorder``             ``plume_bringup.bagfiles.RECORDER_PARAMETERS``
    ======================== =====================================================================

    plus what rclpy declares on every node (:data:`RCLPY_PARAMETERS`, ``use_sim_time`` among
    them). Which nodes run on a robot is :func:`plume_bringup.nodes_registry.node_modules`
    (role and driver flavours).

Which nodes a section reaches
    A parameter-file section key selects nodes as rcl does
    (:func:`plume_bringup.params.key_matches`): ``/**`` reaches every node of every robot, so
    a ``/**`` key is unknown only if none of them declares it; ``/**/<node>`` or ``<node>``
    reaches the nodes of that name. A section that reaches no node of the mission is checked
    against every node of that name that exists (a shared file may configure drivers the
    mission does not run); a node name that exists nowhere is an error.

Types (as rcl reads the file and rclpy applies it)
    A plain YAML scalar is typed by ``rcl_yaml_param_parser``: ``true``/``yes``/``on``/``y``
    (any of its spellings) are bools, what ``strtoll`` reads whole is an integer, what
    ``strtod`` reads whole a double (``1e3`` too), anything else, and every quoted scalar, a
    string. A list must hold one type. rclpy then accepts only the declared type: an integer
    for a double parameter is rejected (``gain: 10`` -> write ``10.0``), and an empty list
    leaves the parameter unset. The per-robot ``params`` of a mission are written by the
    launcher, so there an integer for a double is accepted and written as a float
    (:func:`robot_parameter_problems` returns the values with the conversion made).
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import pathlib
import re
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import yaml

from formation_control.config import NODE_PARAMETERS as TRACER_NODE_PARAMETERS
from formation_control.core.baselines import BaselineParams
from formation_control.core.baselines import NODE_PARAMETERS as BASELINE_NODE_PARAMETERS
from formation_control.core.tracer import TracerParams
from plume_bringup.params import key_matches
from plume_sim.node_parameters import WORLD_NODE_PARAMETERS
from range_follower.core.follower import FollowerParams
from range_follower.core.follower import NODE_DEFAULTS as FOLLOWER_NODE_DEFAULTS
from range_follower.leader import LEADER_PARAMETERS
from sensor_drivers.core import parameters
from sensor_drivers.core.parameters import HARDWARE_SETTINGS, WIND_CALIBRATION_PARAMETERS

#: parameters rclpy declares on every node (``start_type_description_service`` since Jazzy)
RCLPY_PARAMETERS: Dict[str, Any] = {'use_sim_time': False,
                                    'start_type_description_service': True}

SCALAR_TYPES = ('bool', 'integer', 'double', 'string')


@dataclasses.dataclass(frozen=True)
class NodeSchema:
    """The declared parameters of one node class.

    Attributes
    ----------
    name : str
        the node's name (``tracer``, ``odour_driver``, ...).
    module : str
        the node's module as :mod:`plume_bringup.nodes_registry` names it (``module`` or
        ``module:Class``).
    parameters : mapping
        parameter name -> default (ROS form: lists, not tuples), rclpy's own included.
    """

    name: str
    module: str
    parameters: Mapping[str, Any]


# ----------------------------------------------------------------------------- schemas
def _ros_default(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def dataclass_defaults(cls: type) -> Dict[str, Any]:
    """Return ``{field: default}`` of a parameters dataclass (tuples as lists, as declared)."""
    values = {}
    for field in dataclasses.fields(cls):
        default = field.default if field.default is not dataclasses.MISSING \
            else field.default_factory()
        values[field.name] = _ros_default(default)
    return values


def _tracer() -> Dict[str, Any]:
    return {**dataclass_defaults(TracerParams),
            **{name: default for name, (default, _) in TRACER_NODE_PARAMETERS.items()}}


def _follower() -> Dict[str, Any]:
    return {**dataclass_defaults(FollowerParams), **FOLLOWER_NODE_DEFAULTS}


def _leader() -> Dict[str, Any]:
    return {name: default for name, (default, _, _) in LEADER_PARAMETERS.items()}


def _baseline() -> Dict[str, Any]:
    return {**dataclass_defaults(BaselineParams),
            **{name: default for name, (default, _) in BASELINE_NODE_PARAMETERS.items()}}


#: controller node module -> (node name, schema builder)
_CONTROLLERS = {
    'formation_control.tracer_node': ('tracer', _tracer),
    'range_follower.follower_node': ('follower', _follower),
    'range_follower.leader_node': ('leader', _leader),
    'formation_control.baseline_node': ('baseline', _baseline),
}


def _world() -> Dict[str, Any]:
    return WORLD_NODE_PARAMETERS


def _recorder() -> Dict[str, Any]:
    from plume_bringup.bagfiles import RECORDER_PARAMETERS
    return RECORDER_PARAMETERS


def _wind_calibration() -> Dict[str, Any]:
    return WIND_CALIBRATION_PARAMETERS


def _driver(kind: str, sensor: str):
    def build() -> Dict[str, Any]:
        return {'sim': parameters.sim_driver_parameters,
                'serial': parameters.serial_driver_parameters,
                'emulated': parameters.emulated_board_parameters}[kind](sensor)
    return build


#: serial driver node names (``sensor_drivers.core.parameters.SERIAL_DRIVER_NODE_NAMES``,
#: which are ``sensor_drivers.core.rigs.DRIVER_NODE_NAMES`` and the base) without importing
#: the drivers: the test of this module checks them against the node classes
_DRIVER_NODE_NAMES = {'wind': 'wind_driver', 'odour': 'odour_driver',
                      'range_bearing': 'range_bearing_driver', 'salinity': 'salinity_driver',
                      'modem': 'modem_driver', 'gps_compass': 'gps_compass_driver',
                      'base': 'base_driver'}


@functools.lru_cache(maxsize=None)
def node_specs() -> Dict[str, Tuple[str, Any]]:
    """Return module -> (node name, schema builder) of every node a mission can start.

    Every controller and driver module of :mod:`plume_bringup.nodes_registry` has one; the
    world, the recorder and the wind calibration command too. Nothing is imported until a
    schema is built (:func:`node_schema`).
    """
    from plume_bringup.nodes_registry import CONTROLLERS, DRIVERS
    specs: Dict[str, Tuple[str, Any]] = {}
    for module in CONTROLLERS.values():
        if module:
            specs[module] = _CONTROLLERS[module]
    for sensor, flavours in DRIVERS.items():
        for flavour, spec in flavours.items():
            for module in ((spec,) if isinstance(spec, str) else spec):
                if not module or module in specs:
                    continue
                if flavour == 'sim':
                    specs[module] = (_DRIVER_NODE_NAMES[sensor], _driver('sim', sensor))
                elif module == flavours.get('serial'):
                    specs[module] = (_DRIVER_NODE_NAMES[sensor], _driver('serial', sensor))
                else:                   # the emulated board in front of the serial driver
                    specs[module] = (f'emulated_{sensor}_board', _driver('emulated', sensor))
    specs.update({'plume_sim.world_node': ('world', _world),
                  'plume_bringup.recorder': ('recorder', _recorder),
                  'sensor_drivers.nodes.wind_calibration_node': ('wind_calibration',
                                                                 _wind_calibration)})
    return specs


@functools.lru_cache(maxsize=None)
def node_schema(module: str) -> NodeSchema:
    """Return the :class:`NodeSchema` of a node module (a key of :func:`node_specs`)."""
    name, build = node_specs()[module]
    parameters = {k: _ros_default(v) for k, v in build().items()}
    return NodeSchema(name, module, {**RCLPY_PARAMETERS, **parameters})


def node_schemas() -> Dict[str, NodeSchema]:
    """Return module -> :class:`NodeSchema` of every node of :func:`node_specs`."""
    return {module: node_schema(module) for module in node_specs()}


def robot_nodes(robot) -> List[NodeSchema]:
    """Return the schemas of the nodes ``robot`` (a mission RobotSpec) runs, controller first.

    Raises
    ------
    plume_bringup.mission.MissionError
        If a driver flavour has no implementation.
    """
    from plume_bringup.nodes_registry import node_modules
    return [node_schema(module) for module in node_modules(robot)]


def robot_parameter_names(robot) -> set:
    """Return the names of every parameter some node of ``robot`` declares."""
    return {name for schema in robot_nodes(robot) for name in schema.parameters}


# ----------------------------------------------------------------------------- types
def ros_type(value: Any) -> Optional[str]:
    """Return the ROS parameter type of a value (``'double'``, ``'string[]'``, ...).

    None for what has no ROS type: an empty or mixed list, a mapping, None.
    """
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'integer'
    if isinstance(value, float):
        return 'double'
    if isinstance(value, str):
        return 'string'
    if isinstance(value, (list, tuple)):
        kinds = {ros_type(v) for v in value}
        if len(kinds) == 1 and next(iter(kinds)) in SCALAR_TYPES:
            return f'{kinds.pop()}[]'
    return None


def _describe(value: Any) -> str:
    kind = ros_type(value)
    if kind is not None:
        return f'{kind} {value!r}'
    if isinstance(value, (list, tuple)):
        if not value:
            return 'an empty list'
        kinds = sorted({ros_type(v) or type(v).__name__ for v in value})
        return f'a list mixing {" and ".join(kinds)}: {value!r}'
    return f'{type(value).__name__} {value!r}'


def value_problem(default: Any, value: Any, integer_for_double: bool = False) -> str:
    """Return why rclpy would reject ``value`` for a parameter declared with ``default``.

    Parameters
    ----------
    default : object
        the declared default (its ROS type is the parameter's).
    value : object
        the value as rcl reads it (see :func:`rcl_document`, :func:`rcl_value_of`).
    integer_for_double : bool
        accept integers for a double (or double[]) parameter: for values the launcher
        writes, after :func:`coerced`.

    Returns
    -------
    str
        '' when the value is accepted.
    """
    expected, got = ros_type(default), ros_type(value)
    if got == expected or expected is None:
        return ''
    numbers = isinstance(value, (list, tuple)) and bool(value) and all(
        ros_type(v) in ('integer', 'double') for v in value)
    if integer_for_double and ((expected == 'double' and got == 'integer') or
                               (expected == 'double[]' and numbers)):
        return ''
    problem = f'expected a {expected} (declared default {default!r}), got {_describe(value)}'
    if isinstance(value, (list, tuple)) and not value and expected.endswith('[]'):
        return (f'{problem}: ROS cannot type an empty list and leaves the parameter unset; '
                f'give at least one {expected[:-2]}')
    if expected == 'double' and got == 'integer':
        return (f'{problem}: write {value}.0 (rcl reads {value} as an integer, which rclpy '
                'rejects for a double parameter)')
    if expected == 'double[]' and numbers:
        return f'{problem}: write every element with a decimal point'
    return problem


def coerced(default: Any, value: Any) -> Any:
    """Return ``value`` with integers made floats where ``default`` is a double (or double[])."""
    kind = ros_type(default)
    if kind == 'double' and ros_type(value) == 'integer':
        return float(value)
    if kind == 'double[]' and isinstance(value, (list, tuple)) and all(
            ros_type(v) in ('integer', 'double') for v in value):
        return [float(v) for v in value]
    return value


# ----------------------------------------------------------------------------- rcl reading
_RCL_TRUE = {'Y', 'y', 'yes', 'Yes', 'YES', 'true', 'True', 'TRUE', 'on', 'On', 'ON'}
_RCL_FALSE = {'N', 'n', 'no', 'No', 'NO', 'false', 'False', 'FALSE', 'off', 'Off', 'OFF'}
_RCL_SPECIAL = {f'{sign}.{word}' for sign in ('', '+', '-') for word in ('inf', 'Inf', 'INF')} \
    | {'.nan', '.NaN', '.NAN'}
#: what strtoll(text, base 0) reads whole
_INTEGER = re.compile(r'[+-]?(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)\Z')
#: what strtod reads whole: decimal, inf/infinity, nan[(chars)], hexadecimal
_DECIMAL = re.compile(r'[+-]?(([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|inf(inity)?'
                      r'|nan(\([0-9A-Za-z_]*\))?)\Z', re.IGNORECASE)
_HEXADECIMAL = re.compile(r'[+-]?0[xX]([0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)'
                          r'([pP][+-]?[0-9]+)?\Z')
_STR_TAG = 'tag:yaml.org,2002:str'


class _RclLoader(yaml.SafeLoader):
    """Composes YAML nodes and keeps each scalar's explicit tag (rcl types the rest itself)."""

    def compose_scalar_node(self, anchor):  # noqa: D102 - yaml.composer.Composer's
        tag = self.peek_event().tag
        node = super().compose_scalar_node(anchor)
        node.explicit_tag = tag
        return node


def rcl_scalar(text: str, style: Optional[str] = None, tag: Optional[str] = None) -> Any:
    """Return a YAML scalar typed as ``rcl_yaml_param_parser`` types it.

    Parameters
    ----------
    text : str
        the scalar as written (without quotes).
    style : str, optional
        its YAML style: None (plain), ``"'"`` or ``'"'`` (quoted: always a string), ``|``, ``>``.
    tag : str, optional
        its explicit tag (``!!str`` makes a string).

    Raises
    ------
    ValueError
        for an empty plain value, which rcl rejects (the whole file then fails to load).
    """
    if tag == _STR_TAG or style in ("'", '"'):
        return text
    if text == '':
        raise ValueError("no value (rcl rejects an empty value; write '' for an empty string)")
    if text in _RCL_TRUE:
        return True
    if text in _RCL_FALSE:
        return False
    if _INTEGER.match(text):
        body = text.lstrip('+-')
        base = 16 if body[:2] in ('0x', '0X') else 8 if len(body) > 1 and body[0] == '0' else 10
        value = int(body, base) * (-1 if text[0] == '-' else 1)
        if -2 ** 63 <= value < 2 ** 63:
            return value
    if text in _RCL_SPECIAL:
        return float(text.replace('.', ''))
    if _DECIMAL.match(text) or _HEXADECIMAL.match(text):
        value = float.fromhex(text) if _HEXADECIMAL.match(text) else \
            math.nan if 'nan' in text.lower() else float(text)
        if not (math.isinf(value) and 'inf' not in text.lower()):    # overflow: a string
            return value
    return text


def _rcl_node(node: yaml.Node) -> Any:
    line = node.start_mark.line + 1
    if isinstance(node, yaml.ScalarNode):
        try:
            return rcl_scalar(node.value, node.style, getattr(node, 'explicit_tag', None))
        except ValueError as error:
            raise ValueError(f'line {line}: {error}') from None
    if isinstance(node, yaml.SequenceNode):
        if not all(isinstance(item, yaml.ScalarNode) for item in node.value):
            raise ValueError(f'line {line}: rcl reads lists of scalars only')
        values = [_rcl_node(item) for item in node.value]
        kinds = sorted({ros_type(v) for v in values})
        if len(kinds) > 1:
            raise ValueError(f'line {line}: the list mixes {" and ".join(kinds)} values, which '
                             'rcl rejects (write every element alike, e.g. 1.0 not 1)')
        return values
    return {str(key.value): _rcl_node(value) for key, value in node.value}


def rcl_document(text: str) -> Dict[str, Dict[str, Any]]:
    """Read a ROS 2 parameter file's text as rcl does: ``{node key: {parameter: value}}``.

    Nested node keys (``k1: {tracer: {ros__parameters: ...}}``) are joined with ``/``;
    parameters stay nested where the file nests them (rcl's dotted names).

    Raises
    ------
    ValueError
        for what makes rcl reject the file (empty value, mixed list, ...), naming the line.
    """
    root = yaml.compose(text, Loader=_RclLoader)
    sections: Dict[str, Dict[str, Any]] = {}

    def walk(node: yaml.Node, prefix: str) -> None:
        if not isinstance(node, yaml.MappingNode):
            return
        for key, value in node.value:
            name = str(key.value)
            if name == 'ros__parameters':
                params = _rcl_node(value) if isinstance(value, yaml.MappingNode) else {}
                sections.setdefault(prefix or '/', {}).update(params)
            else:
                walk(value, f'{prefix}/{name}' if prefix else name)

    if root is not None:
        walk(root, '')
    return sections


def rcl_value_of(value: Any) -> Any:
    """Return a Python value as rcl reads it back from ``yaml.safe_dump`` (the launcher's file).

    Mappings and lists are converted element by element (a mixed list stays mixed, for
    :func:`value_problem` to judge).
    """
    if isinstance(value, Mapping):
        return {str(k): rcl_value_of(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [rcl_value_of(v) for v in value]
    if hasattr(value, 'item') and not isinstance(value, (str, bytes)):
        value = value.item()                    # numpy scalars
    node = yaml.compose(yaml.safe_dump(value), Loader=_RclLoader)
    if not isinstance(node, yaml.ScalarNode):
        return value
    try:
        return _rcl_node(node)
    except ValueError:
        return value


# ----------------------------------------------------------------------------- checks
def did_you_mean(name: str, known: Iterable[str]) -> str:
    """Return `` (did you mean 'x'?)`` for the closest known name, or ''."""
    from plume_bringup.mission import _similar
    known = sorted(set(known))
    close = [k for k in known if _similar(name, k)] or \
        difflib.get_close_matches(name, known, n=1, cutoff=0.75)
    return f' (did you mean {close[0]!r}?)' if close else ''


def _unique(schemas: Iterable[NodeSchema]) -> List[NodeSchema]:
    seen: Dict[str, NodeSchema] = {}
    for schema in schemas:
        seen.setdefault(schema.module, schema)
    return list(seen.values())


def _unknown(name: str, targets: Sequence[NodeSchema]) -> str:
    nodes = sorted({s.name for s in targets})
    hint = did_you_mean(name, (p for s in targets for p in s.parameters))
    who = f'node {nodes[0]} does not declare it' if len(nodes) == 1 else \
        f'none of the nodes it applies to ({", ".join(nodes)}) declares it'
    return f'unknown parameter: {who}{hint}; ROS would ignore it'


def check_values(values: Mapping[str, Any], targets: Sequence[NodeSchema],
                 integer_for_double: bool = False, prefix: str = ''
                 ) -> Tuple[List[Tuple[str, str]], Dict[str, Any]]:
    """Check parameter values against the nodes they reach.

    Parameters
    ----------
    values : mapping
        parameter name -> value as rcl reads it; a nested mapping is a dotted name.
    targets : sequence of NodeSchema
        the nodes the values reach; a name is unknown if none declares it, and a value must
        have the type of every node that declares it.
    integer_for_double : bool
        see :func:`value_problem`.
    prefix : str
        dotted prefix of ``values`` (for nested mappings).

    Returns
    -------
    tuple
        ``([(parameter, problem)], values)`` with :func:`coerced` applied when
        ``integer_for_double``.
    """
    problems: List[Tuple[str, str]] = []
    out: Dict[str, Any] = {}
    targets = _unique(targets)
    for key, value in values.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            nested, out[key] = check_values(value, targets, integer_for_double, f'{name}.')
            problems += nested
            continue
        out[key] = value
        declarers = [s for s in targets if name in s.parameters]
        if not declarers:
            problems.append((name, _unknown(name, targets)))
            continue
        reported = set()
        for schema in declarers:
            default = schema.parameters[name]
            problem = value_problem(default, value, integer_for_double)
            if problem and problem not in reported:
                reported.add(problem)
                problems.append((name, f'{problem} [node {schema.name}]'))
        if integer_for_double and not reported:
            kinds = {ros_type(s.parameters[name]) for s in declarers}
            if len(kinds) == 1:
                out[key] = coerced(declarers[0].parameters[name], value)
    return problems, out


def section_targets(key: str, robots: Sequence[Any]) -> Tuple[List[NodeSchema], str]:
    """Return the nodes a parameter-file section key reaches, and '' or why it reaches none.

    The mission's nodes the key matches (rcl wildcards); if none, every known node of the
    key's node name (a shared file may configure drivers this mission does not run).
    """
    matched = [schema for robot in robots for schema in robot_nodes(robot)
               if key_matches(key, robot.name, schema.name)]
    if matched:
        return _unique(matched), ''
    token = str(key).rstrip('/').split('/')[-1] or '**'
    specs = node_specs()
    candidates = [node_schema(module) for module, (name, _) in specs.items()
                  if token == '**' or key_matches(f'/**/{token}', '', name)]
    if candidates:
        return _unique(candidates), ''
    names = sorted({name for name, _ in specs.values()})
    return [], (f'no node is called {token!r}{did_you_mean(token, names)}; ROS would ignore '
                f'the section (nodes: {", ".join(names)})')


def parameter_file_problems(param_file, robots: Sequence[Any]) -> List[str]:
    """Return what is wrong with the parameters a file gives a mission's nodes.

    Parameters
    ----------
    param_file : path
        a ROS 2 parameter file.
    robots : sequence of RobotSpec
        the mission's robots (their nodes are the targets of the sections).

    Returns
    -------
    list of str
        ``"<file>: section '<key>': <parameter>: <problem>"``, empty when all is well.
    """
    param_file = pathlib.Path(param_file)
    try:
        sections = rcl_document(param_file.read_text())
    except (OSError, ValueError, yaml.YAMLError) as error:
        return [f'{param_file}: rcl cannot load it: {error}']
    problems = []
    for key, values in sections.items():
        targets, why = section_targets(key, robots)
        if why:
            problems.append(f"{param_file}: section '{key}': {why}")
            continue
        for name, problem in check_values(values, targets)[0]:
            problems.append(f"{param_file}: section '{key}': {name}: {problem}")
    return problems


def robot_parameter_problems(robot) -> Tuple[Dict[str, Any], List[Tuple[str, str]]]:
    """Check a robot's mission ``params`` (and ``hardware`` settings) against its nodes.

    The launcher writes ``params`` into the robot's parameter file: a mapping value is the
    section ``/**/<node>`` of that node, any other value goes under ``/**`` (every node of the
    robot). ``hardware.<sensor>.<key>`` become the serial drivers' ``<sensor>_<key>``.

    Returns
    -------
    tuple
        ``(params, [(field, problem)])``: the params with integers for doubles made floats,
        and the problems, ``field`` relative to the robot (``params.tracer.centring_gian``,
        ``hardware.odour.i2c_bus``).
    """
    nodes = robot_nodes(robot)
    problems: List[Tuple[str, str]] = []
    params: Dict[str, Any] = {}
    shared = {}
    for key, value in (robot.params or {}).items():
        if not isinstance(value, Mapping):
            shared[key] = value
            continue
        targets = [s for s in nodes if s.name == key]
        if not targets:
            names = sorted({s.name for s in nodes})
            problems.append((f'params.{key}', (
                f'robot {robot.name} runs no node {key!r}{did_you_mean(str(key), names)}; '
                f'its nodes: {", ".join(names) or "none"}')))
            params[key] = value
            continue
        found, checked = check_values(rcl_value_of(value), targets, integer_for_double=True)
        problems += [(f'params.{key}.{name}', problem) for name, problem in found]
        params[key] = checked
    if shared:
        if nodes:
            found, checked = check_values(rcl_value_of(shared), nodes, integer_for_double=True)
            problems += [(f'params.{name}', problem) for name, problem in found]
            params.update(checked)
        else:
            problems += [(f'params.{key}', f'robot {robot.name} runs no node')
                         for key in shared]
            params.update(shared)
    params = {key: params[key] for key in (robot.params or {})}    # the mission's order
    for sensor, settings in (robot.hardware or {}).items():
        for key, value in (settings or {}).items():
            if key in HARDWARE_SETTINGS:
                problem = value_problem(HARDWARE_SETTINGS[key], rcl_value_of(value))
                if problem:
                    problems.append((f'hardware.{sensor}.{key}', problem))
    return params, problems


__all__ = ['NodeSchema', 'RCLPY_PARAMETERS', 'check_values', 'coerced', 'dataclass_defaults',
           'did_you_mean', 'node_schema', 'node_schemas', 'node_specs',
           'parameter_file_problems', 'rcl_document', 'rcl_scalar', 'rcl_value_of',
           'robot_nodes', 'robot_parameter_names', 'robot_parameter_problems', 'ros_type',
           'section_targets', 'value_problem']

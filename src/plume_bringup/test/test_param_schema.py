"""The ROS-free parameter schemas are what the nodes really declare; rcl typing is mirrored."""

import math
import pathlib

import pytest
import yaml

from plume_bringup.mission import load_mission
from plume_bringup.param_schema import (node_schemas, rcl_document, rcl_scalar, rcl_value_of,
                                        RCLPY_PARAMETERS, robot_nodes, ros_type, value_problem)

ROOT = pathlib.Path(__file__).resolve().parents[3]
MISSIONS = sorted((ROOT / 'config' / 'missions').glob('*.yaml'))


def _overrides(module, tmp_path):
    """Harmless values a node needs to start without hardware (a loopback port, tmp paths)."""
    if '.serial_' in module:
        return {'port': 'loop://'}
    if 'emulated_board_node' in module:
        return {'link_path': str(tmp_path / 'board.pty')}
    if module == 'plume_bringup.recorder':
        return {'bag_path': str(tmp_path / 'bag')}
    if module == 'range_follower.leader_node':
        return {'partner_id': 'leader_b'}
    return {}


def _ros_type_name(parameter_type) -> str:
    from rclpy.parameter import Parameter
    names = {Parameter.Type.BOOL: 'bool', Parameter.Type.INTEGER: 'integer',
             Parameter.Type.DOUBLE: 'double', Parameter.Type.STRING: 'string',
             Parameter.Type.BOOL_ARRAY: 'bool[]', Parameter.Type.INTEGER_ARRAY: 'integer[]',
             Parameter.Type.DOUBLE_ARRAY: 'double[]',
             Parameter.Type.STRING_ARRAY: 'string[]'}
    return names.get(Parameter.Type(parameter_type), str(parameter_type))


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, (list, tuple)) or hasattr(a, 'typecode'):
        return list(a) == list(b)
    return a == b and type(a) is type(b)


@pytest.mark.ros
@pytest.mark.parametrize('module', sorted(node_schemas()), ids=lambda m: m.split('.')[-1])
def test_schema_is_what_the_node_declares(rclpy_context, tmp_path, monkeypatch, module):
    """Instantiate the node class in-process: names, types and defaults equal the schema."""
    from rclpy.parameter import Parameter

    from plume_bringup.robot_host import node_class
    monkeypatch.chdir(tmp_path)              # nothing a node writes lands in the tree
    schema = node_schemas()[module]
    overrides = _overrides(module, tmp_path)
    node = node_class(module)(context=rclpy_context, namespace='k1', parameter_overrides=[
        Parameter(name, value=value) for name, value in overrides.items()])
    try:
        assert node.get_name() == schema.name
        declared = {name: node.get_parameter(name) for name in node._parameters}
        assert set(declared) - {'use_sim_time'} == set(schema.parameters) - {'use_sim_time'}
        for name, parameter in declared.items():
            default = schema.parameters[name]
            assert _ros_type_name(node.describe_parameter(name).type) == ros_type(default), \
                f'{schema.name}.{name}'
            if name not in overrides:
                assert _same(parameter.value, default), \
                    f'{schema.name}.{name}: node {parameter.value!r}, schema {default!r}'
    finally:
        node.destroy_node()


def test_every_registry_module_has_a_schema():
    """Each controller and driver the launcher can start has a schema with rclpy's own."""
    from plume_bringup.nodes_registry import CONTROLLERS, DRIVERS
    modules = {m for m in CONTROLLERS.values() if m}
    for flavours in DRIVERS.values():
        for spec in flavours.values():
            modules |= {m for m in ((spec,) if isinstance(spec, str) else spec) if m}
    assert modules <= set(node_schemas())
    for schema in node_schemas().values():
        assert set(RCLPY_PARAMETERS) <= set(schema.parameters)
    from plume_bringup.param_schema import _DRIVER_NODE_NAMES
    from sensor_drivers.core.parameters import SERIAL_DRIVER_NODE_NAMES
    assert _DRIVER_NODE_NAMES == SERIAL_DRIVER_NODE_NAMES


@pytest.mark.parametrize('text, style, expected', [
    ('true', None, True), ('y', None, True), ('Off', None, False), ('10', None, 10),
    ('0x1F', None, 31), ('010', None, 8), ('08', None, 8.0), ('1e3', None, 1000.0),
    ('10.', None, 10.0), ('-.inf', None, -math.inf), ('1_000', None, '1_000'),
    ('10', "'", '10'), ('true', '"', 'true'), ('null', None, 'null'), ('fast', None, 'fast'),
])
def test_rcl_scalar_typing(text, style, expected):
    """Plain scalars are typed as rcl_yaml_param_parser does; quoted ones are strings."""
    value = rcl_scalar(text, style)
    assert value == expected and type(value) is type(expected)


def test_rcl_document_rejects_what_rcl_rejects():
    """An empty value and a list mixing integers and doubles make rcl refuse the file."""
    with pytest.raises(ValueError, match='line 3: no value'):
        rcl_document('/**:\n  ros__parameters:\n    gain:\n')
    with pytest.raises(ValueError, match='line 3: the list mixes double and integer'):
        rcl_document('/**:\n  ros__parameters:\n    gains: [1.0, 2]\n')
    document = rcl_document("k1:\n  tracer:\n    ros__parameters:\n      a: {b: '1'}\n")
    assert document == {'k1/tracer': {'a': {'b': '1'}}}


def test_value_types_mirror_rclpy():
    """rclpy's static typing: an integer for a double only where the launcher writes it."""
    assert value_problem(0.5, 1) and 'write 1.0' in value_problem(0.5, 1)
    assert value_problem(0.5, 1, integer_for_double=True) == ''
    assert value_problem(1, 1.0)                                  # never a double for an int
    assert value_problem([''], []).endswith('give at least one string')
    assert value_problem(['a'], ['b', 'c']) == ''
    assert value_problem([0.0], [1, 2.5], integer_for_double=True) == ''
    # what the launcher's yaml.safe_dump makes of mission values, read back by rcl
    assert rcl_value_of('yes') == 'yes' and value_problem(True, rcl_value_of('yes'))
    assert rcl_value_of('y') is True                  # written plain: rcl reads a bool
    assert rcl_value_of(7) == 7 and rcl_value_of('7') == '7'


@pytest.mark.parametrize('path', MISSIONS, ids=[p.stem for p in MISSIONS])
def test_launcher_generated_files_pass_validation(path, tmp_path):
    """The per-robot file the launcher writes sets only what the robot's nodes declare."""
    from plume_bringup.launcher import parameter_sources
    from plume_bringup.param_schema import check_values, section_targets
    mission = load_mission(path, check_ports=False)
    for robot in mission.robots:
        generated = parameter_sources(mission, robot, 1, tmp_path)[-1]
        sections = rcl_document(yaml.safe_dump(generated))
        assert sections, robot.name
        for key, values in sections.items():
            targets, why = section_targets(key, [robot])
            assert not why and targets, f'{robot.name}: {key}: {why}'
            assert {t.module for t in targets} <= {n.module for n in robot_nodes(robot)}
            problems, _ = check_values(values, targets)
            assert not problems, f'{path.name}: {robot.name}: {key}: {problems}'

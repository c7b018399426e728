"""Mission validation names the file and the field, before anything starts."""

import pathlib

import pytest
import yaml

from plume_bringup.mission import MissionError, load_mission

GOOD = {
    'mission': {
        'name': 'unit_mission', 'seed': 3, 'duration': 50.0,
        'world': {'scenario': 'wind_tunnel', 'time_step': 0.032},
        'formation': 'formations/line3.yaml',
        'params': ['params/tracer.yaml'],
        'robots': [
            {'name': 'k1', 'platform': 'khepera4', 'role': 'tracer',
             'start': {'x': 1.0, 'y': 1.0}, 'drivers': {'wind': 'sim'}},
            {'name': 'k2', 'platform': 'khepera4', 'role': 'tracer'},
            {'name': 'k3', 'platform': 'khepera4', 'role': 'tracer'},
        ],
    }
}


@pytest.fixture
def config_dir(tmp_path):
    """A config/ tree with one formation and one parameter file."""
    (tmp_path / 'formations').mkdir()
    (tmp_path / 'params').mkdir()
    (tmp_path / 'missions').mkdir()
    (tmp_path / 'formations' / 'line3.yaml').write_text(yaml.safe_dump(
        {'formation': {'robots': ['k1', 'k2', 'k3'], 'upwind_bias': [0.0, 0.0, 0.0],
                       'crosswind_bias': [0.5, 0.0, -0.5],
                       'edges': [['k1', 'k2'], ['k2', 'k3']]}}))
    (tmp_path / 'params' / 'tracer.yaml').write_text(yaml.safe_dump(
        {'/**': {'ros__parameters': {'linear_gain': 1.0}}}))
    return tmp_path


def write(config_dir: pathlib.Path, document) -> pathlib.Path:
    """Write a mission document and return its path."""
    path = config_dir / 'missions' / 'm.yaml'
    path.write_text(yaml.safe_dump(document) if not isinstance(document, str) else document)
    return path


def mutated(change):
    """Return a deep copy of GOOD with ``change(mission)`` applied."""
    import copy
    document = copy.deepcopy(GOOD)
    change(document['mission'])
    return document


def test_good_mission_loads(config_dir):
    """A well-formed mission loads with defaults filled in."""
    mission = load_mission(write(config_dir, GOOD), config_dir=config_dir)
    assert [r.name for r in mission.robots] == ['k1', 'k2', 'k3']
    assert mission.robots[0].start == {'x': 1.0, 'y': 1.0, 'z': 0.0, 'yaw': 0.0}
    assert mission.seed == 3 and mission.duration == 50.0
    assert mission.formation.name == 'line3.yaml'
    assert mission.record['storage'] == 'mcap'


@pytest.mark.parametrize('change, field, words', [
    (lambda m: m.update(durration=3.0), 'mission.durration', 'did you mean'),
    (lambda m: m['robots'][1].update(platfrom='khepera4'), 'mission.robots[1].platfrom',
     'unknown field'),
    (lambda m: m['robots'][2].update(platform='roomba'), 'mission.robots[2].platform',
     'unknown platform'),
    (lambda m: m['robots'][0]['drivers'].update(wind='hw'), 'mission.robots[0].drivers.wind',
     'unknown flavour'),
    (lambda m: m['robots'][0]['drivers'].update(range_bearing='emulated'),
     'mission.robots[0].drivers.range_bearing', "'emulated' exists for odour and wind only"),
    (lambda m: m['robots'][0]['start'].update(x='left'), 'mission.robots[0].start.x',
     'expected a number'),
    (lambda m: m.update(duration=-1), 'mission.duration', 'must be >'),
    (lambda m: m.pop('robots'), 'mission.robots', 'required field is missing'),
    (lambda m: m.update(robots=[]), 'mission.robots', 'non-empty'),
    (lambda m: m['robots'].append(dict(m['robots'][0])), 'mission.robots', 'duplicate'),
    (lambda m: m.update(formation='formations/none.yaml'), 'mission.formation', 'not found'),
    (lambda m: m['world'].pop('scenario'), 'mission.world.scenario', 'missing'),
    (lambda m: m.update(seed=1.5), 'mission.seed', 'integer'),
    (lambda m: m.update(on_robot_exit='ignore'), 'mission.on_robot_exit', 'continue, abort'),
    (lambda m: m.update(end={'stop_distance': -1.0}), 'mission.end.stop_distance', '>= 0'),
    (lambda m: m.update(end={'arrival_radus': 5.0}), 'mission.end.arrival_radus',
     'did you mean'),
    (lambda m: m.update(events=[{'t': 5.0, 'silence': 'k7'}]), 'mission.events[0].silence',
     'no robot'),
    (lambda m: m.update(events=[{'t': 1.0, 'outage': 'radio', 'until': 2.0},
                                {'t': 9.0, 'outage': 'radio', 'until': 2.0}]),
     'mission.events[1].until', 'must be >'),
])
def test_bad_field_is_named(config_dir, change, field, words):
    """Each malformed field raises MissionError naming the file and the field."""
    path = write(config_dir, mutated(change))
    with pytest.raises(MissionError) as error:
        load_mission(path, config_dir=config_dir)
    message = str(error.value)
    assert message.startswith(f'{path}: {field}'), message
    assert words in message


@pytest.mark.parametrize('bad', ['k1\n', 'k1 #x', 'k:1', '../k1', 'k 1', 'K1', '', 'k1/x'])
@pytest.mark.parametrize('field', ['mission.name', 'mission.robots[0].name'])
def test_names_must_match_whole(config_dir, field, bad):
    """Names become node namespaces, file names and YAML keys: only whole identifiers pass.

    A trailing newline, a comment mark, a colon, a path or a space is rejected with the field
    named (a `$`-anchored pattern used to accept ``'k1\n'``).
    """
    def change(m):
        if field == 'mission.name':
            m['name'] = bad
        else:
            m['robots'][0]['name'] = bad
    path = write(config_dir, mutated(change))
    with pytest.raises(MissionError) as error:
        load_mission(path, config_dir=config_dir)
    assert str(error.value).startswith(f'{path}: {field}'), error.value
    assert 'lower-case identifier' in str(error.value)


def test_events_and_end_rule_keys_load(config_dir):
    """A mission's events come validated, in file order; the end block takes every rule key."""
    def change(m):
        m['end'] = {'reach_source_x': True, 'stop_distance': 0.2, 'arrival_radius': 1.0,
                    'success_radius': 0.3, 'source_declared': False}
        m['events'] = [{'t': 60.0, 'silence': 'k3'}, {'t': 30.0, 'set_mode': 'windless'}]
    mission = load_mission(write(config_dir, mutated(change)), config_dir=config_dir)
    assert [(e.t, e.action) for e in mission.events] == [(60.0, 'silence'), (30.0, 'set_mode')]
    assert mission.end['arrival_radius'] == 1.0
    assert load_mission(write(config_dir, GOOD), config_dir=config_dir).events == []


def test_edge_naming_unknown_robot(config_dir):
    """A formation edge naming a robot that is not in the formation is rejected."""
    (config_dir / 'formations' / 'line3.yaml').write_text(yaml.safe_dump(
        {'formation': {'robots': ['k1', 'k2', 'k3'], 'edges': [['k1', 'k9']]}}))
    with pytest.raises(MissionError, match=r'mission\.formation\.edges\[0\].*unknown robot'):
        load_mission(write(config_dir, GOOD), config_dir=config_dir)


def test_unopenable_serial_port(config_dir):
    """A serial driver whose port cannot be opened fails validation, naming the port field."""
    def change(m):
        m['robots'][0]['drivers']['odour'] = 'serial'
        m['robots'][0]['hardware'] = {'odour': {'port': '/dev/does-not-exist', 'baud': 115200}}
    with pytest.raises(MissionError, match=r'mission\.robots\[0\]\.hardware\.odour\.port: '
                                           r'cannot open serial port'):
        load_mission(write(config_dir, mutated(change)), config_dir=config_dir)


def test_serial_port_that_opens_is_accepted(config_dir):
    """pyserial URLs such as loop:// are accepted, so tests and emulators can stand in."""
    def change(m):
        m['robots'][0]['drivers']['odour'] = 'serial'
        m['robots'][0]['hardware'] = {'odour': {'port': 'loop://', 'baud': 115200}}
    mission = load_mission(write(config_dir, mutated(change)), config_dir=config_dir)
    assert mission.robots[0].drivers['odour'] == 'serial'


def test_not_yaml_and_not_a_param_file(config_dir):
    """Broken YAML and a parameter file without ros__parameters are reported."""
    with pytest.raises(MissionError, match='not valid YAML'):
        load_mission(write(config_dir, 'mission: [unclosed'), config_dir=config_dir)
    (config_dir / 'params' / 'tracer.yaml').write_text('linear_gain: 1.0\n')
    with pytest.raises(MissionError, match=r'mission\.params\[0\].*not a ROS 2 parameter'):
        load_mission(write(config_dir, GOOD), config_dir=config_dir)


def test_emulated_drivers_get_a_pty_and_matching_scales(config_dir, tmp_path):
    """The emulated flavour runs board emulator + serial driver on a pty under the run dir."""
    from plume_bringup.launcher import EMULATED_COUNTS_PER_UNIT, robot_parameters
    from plume_bringup.nodes_registry import nodes_for_robot

    (config_dir / 'params' / 'drivers.yaml').write_text(yaml.safe_dump(
        {'/**/wind_driver': {'ros__parameters': {'rate': 10.0, 'sigma_axis': 0.0,
                                                 'sigma_direction': 0.11}},
         '/**/odour_driver': {'ros__parameters': {'rise_90': 0.2, 'baseline': 0.0}}}))

    def change(m):
        m['params'] = ['params/tracer.yaml', 'params/drivers.yaml']
        m['robots'][0]['drivers'] = {'odour': 'emulated', 'wind': 'emulated'}
        m['robots'][0]['hardware'] = {'odour': {'i2c_bus': '/dev/i2c-1', 'baud': 9600}}
    mission = load_mission(write(config_dir, mutated(change)), config_dir=config_dir)
    robot = mission.robots[0]
    modules = nodes_for_robot(robot)
    assert modules.index('sensor_drivers.nodes.emulated_board_node:EmulatedOdourBoardNode') < \
        modules.index('sensor_drivers.nodes.serial_odour_node')
    assert 'sensor_drivers.nodes.sim_odour_node' not in modules
    assert 'sensor_drivers.nodes.serial_wind_node' in modules
    document = robot_parameters(mission, robot, 1, tmp_path / 'devices')
    shared = document['/**']['ros__parameters']
    assert shared['odour_port'] == str(tmp_path / 'devices' / 'k1_odour.pty')
    assert shared['wind_calibration_file'] == str(tmp_path / 'devices' / 'k1_wind.cal')
    board = document['/**/emulated_odour_board']['ros__parameters']
    driver = document['/**/odour_driver']['ros__parameters']
    assert board['link_path'] == shared['odour_port']
    assert board['counts_per_unit'] == driver['counts_per_unit'] == EMULATED_COUNTS_PER_UNIT
    assert driver['baseline_window'] == 0.0
    wind_board = document['/**/emulated_wind_board']['ros__parameters']
    assert wind_board['calibration_output'] == shared['wind_calibration_file']
    # the sim drivers' noise and response settings move to the boards that replace them
    assert (wind_board['rate'], wind_board['sigma_axis'], wind_board['sigma_direction']) == \
        (10.0, 0.0, 0.11)
    assert board['rise_90'] == 0.2 and 'baseline' not in board
    # a hardware block cannot send an emulated driver to a real bus
    assert 'odour_i2c_bus' not in shared and 'odour_baud' not in shared


def _param_file(config_dir, document) -> None:
    (config_dir / 'params' / 'tracer.yaml').write_text(
        document if isinstance(document, str) else yaml.safe_dump(document))


def test_parameter_typo_is_named_with_did_you_mean(config_dir):
    """A name no node declares (ROS would ignore it) names file, section and parameter."""
    _param_file(config_dir, {'/**': {'ros__parameters': {'linear_gain': 1.0,
                                                         'centring_gian': 10.0}}})
    path = write(config_dir, GOOD)
    with pytest.raises(MissionError) as error:
        load_mission(path, config_dir=config_dir)
    message = str(error.value)
    assert message.startswith(f'{path}: mission.params[0]: ')
    assert "tracer.yaml: section '/**': centring_gian: unknown parameter" in message
    assert "did you mean 'centring_gain'?" in message


@pytest.mark.parametrize('text, words', [
    ('rate: "fast"', "rate: expected a double (declared default 10.0), got string 'fast'"),
    ('rate: 10', 'rate: expected a double (declared default 10.0), got integer 10: write 10.0'),
    ('sigma_axis: [0.1]', 'sigma_axis: expected a double'),
    ('rate:', 'rcl cannot load it: line 3: no value'),
])
def test_parameter_of_the_wrong_type_is_named(config_dir, text, words):
    """A value rclpy would reject when the node starts fails the mission before it starts."""
    _param_file(config_dir, f'/**/wind_driver:\n  ros__parameters:\n    {text}\n')
    path = write(config_dir, GOOD)
    with pytest.raises(MissionError) as error:
        load_mission(path, config_dir=config_dir)
    message = str(error.value)
    assert message.startswith(f'{path}: mission.params[0]: ')
    assert words in message, message
    if 'section' in message:
        assert "section '/**/wind_driver'" in message and '[node wind_driver]' in message


def test_unknown_node_section_is_named(config_dir):
    """A section for a node that exists nowhere (``/**/odur_driver``) is an error."""
    _param_file(config_dir, {'/**/odur_driver': {'ros__parameters': {'rate': 10.0}}})
    with pytest.raises(MissionError, match=r"section '/\*\*/odur_driver': no node is called "
                                           r"'odur_driver' \(did you mean 'odour_driver'\?\)"):
        load_mission(write(config_dir, GOOD), config_dir=config_dir)


def test_shared_file_may_configure_drivers_the_mission_does_not_run(config_dir):
    """A driver section for a sensor no robot has is checked against that driver, not refused;
    a /** key counts if any node it reaches declares it."""
    _param_file(config_dir, {
        '/**': {'ros__parameters': {'linear_gain': 1.0, 'rate': 5.0, 'use_sim_time': True}},
        '/**/salinity_driver': {'ros__parameters': {'ambient': 35.0, 'noise': 'half_normal'}}})
    load_mission(write(config_dir, GOOD), config_dir=config_dir)
    _param_file(config_dir, {'/**/salinity_driver': {'ros__parameters': {'ambiant': 35.0}}})
    with pytest.raises(MissionError, match=r"ambiant: unknown parameter: node salinity_driver "
                                           r"does not declare it \(did you mean 'ambient'\?\)"):
        load_mission(write(config_dir, GOOD), config_dir=config_dir)


@pytest.mark.parametrize('params, field, words', [
    ({'tracer': {'centring_gian': 10.0}}, 'mission.robots[1].params.tracer.centring_gian',
     "unknown parameter: node tracer does not declare it (did you mean 'centring_gain'?)"),
    ({'tracer': {'initial_mode': 3}}, 'mission.robots[1].params.tracer.initial_mode',
     'expected a string'),
    ({'leader': {'leader_index': 1}}, 'mission.robots[1].params.leader',
     "robot k2 runs no node 'leader'"),
    ({'control_perod': 0.2}, 'mission.robots[1].params.control_perod',
     "did you mean 'control_period'?"),
])
def test_per_robot_parameter_problems_are_named(config_dir, params, field, words):
    """A robot's ``params`` are checked against the nodes that robot runs."""
    def change(m):
        m['robots'][1]['params'] = params
    path = write(config_dir, mutated(change))
    with pytest.raises(MissionError) as error:
        load_mission(path, config_dir=config_dir)
    message = str(error.value)
    assert message.startswith(f'{path}: {field}: '), message
    assert words in message, message


def test_per_robot_integers_for_doubles_are_written_as_floats(config_dir, tmp_path):
    """The launcher writes a robot's params: an integer for a double becomes a float there."""
    from plume_bringup.launcher import robot_parameters

    def change(m):
        m['robots'][1]['params'] = {'tracer': {'centring_gain': 10, 'max_filter_samples': 7},
                                    'control_period': 1}
        m['robots'][1]['hardware'] = {'odour': {'port': '/dev/ttyUSB0'}}
    mission = load_mission(write(config_dir, mutated(change)), config_dir=config_dir)
    robot = mission.robots[1]
    assert robot.params == {'tracer': {'centring_gain': 10.0, 'max_filter_samples': 7},
                            'control_period': 1.0}
    assert type(robot.params['tracer']['max_filter_samples']) is int
    document = robot_parameters(mission, robot, 1, tmp_path)
    shared = document['/**']['ros__parameters']
    assert shared['control_period'] == 1.0 and shared['robot_id'] == 'k2'
    # only what the robot's nodes declare: its odour driver is simulated, so no odour_port
    assert 'odour_port' not in shared and 'formation_file' in shared and 'seed' in shared
    assert document['/**/tracer']['ros__parameters']['centring_gain'] == 10.0


def test_hardware_setting_of_the_wrong_type_is_named(config_dir):
    """``hardware.<sensor>.<key>`` becomes a serial driver's string parameter."""
    def change(m):
        m['robots'][0]['hardware'] = {'odour': {'i2c_bus': 1}}
    with pytest.raises(MissionError, match=r'mission\.robots\[0\]\.hardware\.odour\.i2c_bus: '
                                           r'expected a string'):
        load_mission(write(config_dir, mutated(change)), config_dir=config_dir)

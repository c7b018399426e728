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
        {'formation': {'robots': ['k1', 'k2', 'k3'], 'edges': [['k1', 'k2'], ['k2', 'k3']]}}))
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
])
def test_bad_field_is_named(config_dir, change, field, words):
    """Each malformed field raises MissionError naming the file and the field."""
    path = write(config_dir, mutated(change))
    with pytest.raises(MissionError) as error:
        load_mission(path, config_dir=config_dir)
    message = str(error.value)
    assert message.startswith(f'{path}: {field}'), message
    assert words in message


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

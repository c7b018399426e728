"""The drivers' parameter files only use parameters the nodes declare; calibration files load."""

import pathlib
import re

import pytest
import yaml

from sensor_drivers.core.ir_board import IrBoardModel
from sensor_drivers.core.wind_estimator import WindCalibration

ROOT = pathlib.Path(__file__).resolve().parents[3]
NODES = ROOT / 'src' / 'sensor_drivers' / 'sensor_drivers' / 'nodes'
MODULES = {
    'wind_driver': ['sim_wind_node', 'serial_wind_node'],
    'odour_driver': ['sim_odour_node', 'serial_odour_node'],
    'range_bearing_driver': ['sim_range_bearing_node', 'serial_range_bearing_node'],
    'salinity_driver': ['sim_salinity_node', 'serial_salinity_node'],
    'gps_compass_driver': ['sim_gps_compass_node', 'serial_gps_compass_node'],
    'modem_driver': ['sim_modem_node', 'serial_modem_node'],
    'base_driver': ['serial_base_node'],
}
DECLARE = re.compile(r"declare_parameter\('(\w+)'")


def _declared(node_name):
    import dataclasses

    from sensor_drivers.core.rigs import DRIVER_NODE_NAMES, PARAMS_TYPES
    names = {'use_sim_time'}
    for module in MODULES[node_name] + ['common', 'sim_base']:
        names |= set(DECLARE.findall((NODES / f'{module}.py').read_text()))
    # the sim drivers declare their rig's parameters from its dataclass
    for sensor, driver in DRIVER_NODE_NAMES.items():
        if driver == node_name:
            names |= {f.name for f in dataclasses.fields(PARAMS_TYPES[sensor])}
    # the serial drivers declare theirs from the ROS-free tables
    from sensor_drivers.core.parameters import (SERIAL_DRIVER_NODE_NAMES,
                                                serial_driver_parameters)
    for sensor, driver in SERIAL_DRIVER_NODE_NAMES.items():
        if driver == node_name:
            names |= set(serial_driver_parameters(sensor))
    return names


@pytest.mark.parametrize('path', sorted((ROOT / 'config' / 'params').glob('drivers_*.yaml')),
                         ids=lambda p: p.name)
def test_parameter_files_use_declared_parameters(path):
    data = yaml.safe_load(path.read_text())
    assert data, f'{path} is empty'
    for key, block in data.items():
        node_name = key.split('/')[-1]
        assert node_name in MODULES, f'{path}: unknown node {key}'
        unknown = set(block['ros__parameters']) - _declared(node_name)
        assert not unknown, f'{path}: {key} sets undeclared parameters {sorted(unknown)}'


def test_example_calibration_files_load():
    cal = ROOT / 'config' / 'calibration'
    assert WindCalibration.load(cal / 'wind_synthetic_ring.cal').directions == 64
    model = IrBoardModel.from_file(cal / 'relativepositionboard.example', robot_id=1)
    assert model.sectors[0].alpha == 2.66

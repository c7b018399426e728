"""Which nodes run on a robot: controller by role, one driver per sensor and flavour.

A robot's nodes are listed as importable module names; ``plume_bringup.robot_host`` finds the
``rclpy.node.Node`` subclass each module defines and runs them all in one executor under the
robot's namespace. Swapping a simulated sensor for hardware is the mission's
``drivers: {<sensor>: serial}`` (or ``plume-launch --driver <sensor>=serial``): the output
topics and messages are the same, so the controller cannot tell. The ``emulated`` flavour
(odour, wind) runs the serial driver against an emulated board on a pseudo-terminal fed by the
simulated world, so the hardware driver path is exercised in a simulated mission.
"""

from __future__ import annotations

import importlib.util
from typing import Dict, List, Tuple, Union

from plume_bringup.mission import MissionError

CONTROLLERS: Dict[str, str] = {
    'tracer': 'formation_control.tracer_node',
    'marine_leader': 'formation_control.tracer_node',
    'follower': 'range_follower.follower_node',
    'leader': 'range_follower.leader_node',
    'baseline': 'formation_control.baseline_node',
    'passive': '',
}

_EMULATOR = 'sensor_drivers.nodes.emulated_board_node'
#: sensor -> flavour -> node module(s); the emulator comes first so its pty exists when the
#: serial driver opens it (the driver reconnects anyway)
DRIVERS: Dict[str, Dict[str, Union[str, Tuple[str, ...]]]] = {
    'wind': {'sim': 'sensor_drivers.nodes.sim_wind_node',
             'serial': 'sensor_drivers.nodes.serial_wind_node',
             'emulated': (f'{_EMULATOR}:EmulatedWindBoardNode',
                          'sensor_drivers.nodes.serial_wind_node')},
    'odour': {'sim': 'sensor_drivers.nodes.sim_odour_node',
              'serial': 'sensor_drivers.nodes.serial_odour_node',
              'emulated': (f'{_EMULATOR}:EmulatedOdourBoardNode',
                           'sensor_drivers.nodes.serial_odour_node')},
    'range_bearing': {'sim': 'sensor_drivers.nodes.sim_range_bearing_node',
                      'serial': 'sensor_drivers.nodes.serial_range_bearing_node'},
    'salinity': {'sim': 'sensor_drivers.nodes.sim_salinity_node',
                 'serial': 'sensor_drivers.nodes.serial_salinity_node'},
    'modem': {'sim': 'sensor_drivers.nodes.sim_modem_node',
              'serial': 'sensor_drivers.nodes.serial_modem_node'},
    'gps_compass': {'sim': 'sensor_drivers.nodes.sim_gps_compass_node',
                    'serial': 'sensor_drivers.nodes.serial_gps_compass_node'},
    # In simulation the world is the robot base (it integrates cmd_vel / reference and
    # publishes wheel encoders and navigation state); on hardware a base driver does.
    'base': {'sim': '', 'serial': 'sensor_drivers.nodes.serial_base_node'},
}

DEFAULT_SENSORS: Dict[str, List[str]] = {
    'tracer': ['wind', 'odour', 'range_bearing'],
    'marine_leader': ['salinity', 'gps_compass', 'modem'],
    'follower': ['salinity', 'modem'],
    'leader': ['modem'],
    'baseline': ['wind', 'odour'],
    'passive': [],
}


def drivers_of(robot) -> Dict[str, str]:
    """Return sensor -> flavour for a robot: role defaults, then the mission's choices."""
    drivers = {sensor: 'sim' for sensor in DEFAULT_SENSORS[robot.role]}
    drivers.update(robot.drivers)
    return drivers


def node_modules(robot) -> List[str]:
    """Return the node modules of ``robot`` (a mission RobotSpec), without importing them.

    Raises
    ------
    MissionError
        If a driver flavour has no implementation.
    """
    modules = []
    controller = CONTROLLERS[robot.role]
    if controller:
        modules.append(controller)
    for sensor, flavour in sorted(drivers_of(robot).items()):
        if flavour not in DRIVERS[sensor]:
            raise MissionError(f'robot {robot.name}: sensor {sensor} has no {flavour!r} driver')
        module = DRIVERS[sensor][flavour]        # one module, a tuple of them, or '' (none)
        modules.extend(m for m in ((module,) if isinstance(module, str) else module) if m)
    return modules


def nodes_for_robot(robot) -> List[str]:
    """Return the node modules to start for ``robot`` (a mission RobotSpec).

    Raises
    ------
    MissionError
        If a driver flavour has no implementation in this installation.
    """
    modules = node_modules(robot)
    for module in modules:
        if importlib.util.find_spec(module.split(':')[0]) is None:
            raise MissionError(f'robot {robot.name}: node module {module} is not installed')
    return modules

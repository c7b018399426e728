"""The ROS parameters of the driver nodes, ROS-free: name -> default (the default's type is the
parameter's type; tuples are ROS lists).

The nodes declare their parameters from these tables, and a mission loader checks parameter
files against them before anything starts (``plume_bringup.param_schema``):

* every serial driver (``SerialDriverNode`` and its ``serial_*_node`` subclasses):
  :data:`SERIAL_TRANSPORT_PARAMETERS`, the mission hardware settings
  ``<sensor>_<key>`` of :data:`HARDWARE_SETTINGS` and the device's own
  :data:`SERIAL_DEVICE_PARAMETERS`; :func:`serial_driver_parameters` joins them;
* every simulated driver: :data:`SIM_NODE_PARAMETERS` (the modem without ``seed``) and its
  rig's parameters dataclass (:mod:`sensor_drivers.core.rigs`); :func:`sim_driver_parameters`;
* the emulated boards (:func:`emulated_board_parameters`) and the wind calibration command
  (:data:`WIND_CALIBRATION_PARAMETERS`).

Units: SI (s, m, rad, Hz); ``*_ms`` in milliseconds.
"""

from __future__ import annotations

import math
from typing import Any, Dict

from sensor_drivers.core.rigs import DRIVER_NODE_NAMES, parameter_defaults

#: parameters of every serial driver's transport (``baud_rate`` is the device's default from
#: :data:`SERIAL_BAUD_RATES`)
SERIAL_TRANSPORT_PARAMETERS: Dict[str, Any] = {
    'robot_id': '',                 # '' = the namespace
    'port': '',                     # device path, pyserial URL or i2c:///dev/i2c-N[?address=]
    'baud_rate': 115200,
    'reconnect_backoff_min': 0.5,   # s
    'reconnect_backoff_max': 5.0,   # s
    'diagnostic_period': 1.0,       # s
    'poll_period': 0.01,            # s, how often received bytes are processed
    'stale_timeout': 2.0,           # s without a valid record -> WARN (node clock)
    'rx_queue_bytes': 1048576,      # received bytes held for the executor; oldest dropped
    'poll_byte_budget': 32768,      # bytes handed to the parser per poll at most
}

#: a mission's ``hardware: {<sensor>: {<key>: ...}}``, which the launcher passes to the robot's
#: nodes as ``<sensor>_<key>``; each serial driver declares its sensor's four (empty / 0 =
#: unset: ``port``, ``baud_rate`` and ``calibration_file`` apply)
HARDWARE_SETTINGS: Dict[str, Any] = {'port': '', 'baud': 0, 'calibration_file': '',
                                     'i2c_bus': ''}

#: default baud rate of each serial device
SERIAL_BAUD_RATES: Dict[str, int] = {
    'wind': 115200, 'odour': 115200, 'range_bearing': 115200, 'base': 115200,
    'salinity': 9600, 'modem': 9600, 'gps_compass': 9600,
}

#: node name of each serial driver (the simulated drivers' names, plus the robot base)
SERIAL_DRIVER_NODE_NAMES: Dict[str, str] = {**DRIVER_NODE_NAMES, 'base': 'base_driver'}

#: each serial device's own parameters (see the node classes for their meaning)
SERIAL_DEVICE_PARAMETERS: Dict[str, Dict[str, Any]] = {
    'wind': {
        'protocol': 'binary',           # binary | nmea
        'calibration_file': '',         # 64-direction calibration file
        'sample_interval_ms': 50,       # board stream period
        'mounting_offset': 0.0,         # rad, board zero direction in the robot frame
    },
    'odour': {
        'protocol': 'binary',
        'sensor_index': 0,              # 0..2
        'baseline_window': 180.0,       # s, start-up clean-air baseline (5.3.2)
        'invert': False,                # value = raw_air - raw
        'pump_id': 1,                   # 0..2
        'pump_speed': 0,                # 0 fastest .. 4096 off
        'sample_interval_ms': 50,
        'counts_per_unit': 1.0,         # raw counts per published unit
    },
    'range_bearing': {
        'protocol': 'binary',
        'calibration_file': '',         # toolbox format, '' = toolbox defaults
        'board_id': -1,                 # own emitter id 0..31, -1 = own index in the names
        'robot_ids': [''],              # robot name of each emitter id ([''] = team)
        'team': [''],                   # the mission's robots, in order (the launcher's)
        'rate': 10.0,                   # Hz
        'range_rel_sigma': 0.1,
        'bearing_sigma': 0.15,          # rad
        'sample_interval_ms': 100,
    },
    'salinity': {
        'protocol': 'nmea',
        'probe_depth': 0.0,             # m
        'sigma': 0.1,                   # ppt
    },
    'modem': {
        'role': 'master',               # master | slave
        'peer_id': '',                  # vehicle at the other end
        'sound_speed': 1500.0,          # m/s, informative (the modem converts)
        'reply_wait': 1.0,              # s
        'range_timeout': 6.0,           # s
        'auto_reply': True,
        'send_mode_command': False,     # write %MS / %SL on connect
        'block_check': True,            # resynchronise received blocks on their CRC-4
    },
    'gps_compass': {
        'heading_offset': 0.0,          # rad
        'heading_sigma': 0.01,          # rad
        'position_sigma': 0.02,         # m
    },
    'base': {
        'platform': 'khepera',          # khepera | medusa
        'axle_length': 0.0841,          # m
        'ticks_per_metre': 147816.0,
        'max_wheel_speed': 0.3,         # m/s
        'command_period': 0.1,          # s
        'command_timeout': 0.5,         # s
    },
}

#: parameters of every simulated driver node besides its rig's (``seed`` -1: the world's)
SIM_NODE_PARAMETERS: Dict[str, Any] = {'robot_id': '', 'seed': -1, 'diagnostic_period': 1.0}

#: the simulated modem has no noise of its own (the world's medium has it): no ``seed``
SIM_MODEM_NODE_PARAMETERS: Dict[str, Any] = {
    k: v for k, v in SIM_NODE_PARAMETERS.items() if k != 'seed'}

#: parameters of an emulated DISAL board (``EmulatedBoardNode``), besides
#: :data:`SIM_NODE_PARAMETERS`; ``device`` defaults to the board's kind
EMULATED_BOARD_PARAMETERS: Dict[str, Any] = {
    'rate': 20.0,                       # Hz, frames per second on the pty
    'device': 'odour',                  # odour | wind
    'link_path': '/tmp/plume_emulated_board',
    'counts_per_unit': 1000.0,          # odour counts per world unit
    'baseline_counts': 0,
    'rise_90': 0.13,                    # s (5.3.2)
    'decay_10': 0.41,                   # s (5.3.2)
    'sigma_axis': 0.1,                  # m/s, (7.14)
    'sigma_direction': 0.0,             # rad
    'calibration_output': '',           # wind: write the ring's calibration file here
}

#: parameters of the wind board calibration command (``wind_calibration_node``)
WIND_CALIBRATION_PARAMETERS: Dict[str, Any] = {
    'output_file': 'wind_calibration.txt',
    'directions': 64,
    'samples_per_direction': 20,
    'settle_s': 1.0,                    # s
    'turn_rate': 0.5,                   # rad/s
    'initial_direction': math.pi,       # rad, looking downwind
    'normalise': 2,
    'axle_length': 0.0841,              # m
    'control_period': 0.05,             # s
}


def serial_transport_parameters(sensor: str) -> Dict[str, Any]:
    """Return ``{name: default}`` of a serial driver's transport and mission hardware keys.

    Parameters
    ----------
    sensor : str
        a key of :data:`SERIAL_DEVICE_PARAMETERS` (``wind``, ``odour``, ``range_bearing``,
        ``salinity``, ``modem``, ``gps_compass``, ``base``).

    Returns
    -------
    dict
        :data:`SERIAL_TRANSPORT_PARAMETERS` with the device's ``baud_rate``, and
        ``<sensor>_<key>`` for every key of :data:`HARDWARE_SETTINGS`.
    """
    values = dict(SERIAL_TRANSPORT_PARAMETERS, baud_rate=SERIAL_BAUD_RATES[sensor])
    values.update({f'{sensor}_{key}': default for key, default in HARDWARE_SETTINGS.items()})
    return values


def serial_driver_parameters(sensor: str) -> Dict[str, Any]:
    """Return ``{name: default}`` of every parameter the serial driver of ``sensor`` declares."""
    return {**serial_transport_parameters(sensor), **SERIAL_DEVICE_PARAMETERS[sensor]}


def sim_driver_parameters(sensor: str) -> Dict[str, Any]:
    """Return ``{name: default}`` of every parameter the simulated driver of ``sensor`` declares.

    Parameters
    ----------
    sensor : str
        a key of ``sensor_drivers.core.rigs.PARAMS_TYPES`` (the five rigs and ``modem``).
    """
    node = SIM_MODEM_NODE_PARAMETERS if sensor == 'modem' else SIM_NODE_PARAMETERS
    return {**node, **parameter_defaults(sensor)}


def emulated_board_parameters(device: str) -> Dict[str, Any]:
    """Return ``{name: default}`` of every parameter an emulated ``device`` board declares."""
    return {**SIM_NODE_PARAMETERS, **EMULATED_BOARD_PARAMETERS, 'device': device}


__all__ = ['EMULATED_BOARD_PARAMETERS', 'HARDWARE_SETTINGS', 'SERIAL_BAUD_RATES',
           'SERIAL_DEVICE_PARAMETERS', 'SERIAL_DRIVER_NODE_NAMES', 'SERIAL_TRANSPORT_PARAMETERS',
           'SIM_MODEM_NODE_PARAMETERS', 'SIM_NODE_PARAMETERS', 'WIND_CALIBRATION_PARAMETERS',
           'emulated_board_parameters', 'serial_driver_parameters',
           'serial_transport_parameters', 'sim_driver_parameters']

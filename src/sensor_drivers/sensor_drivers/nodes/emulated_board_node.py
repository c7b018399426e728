"""Emulated DISAL board on a pty, fed from the world's truth (hardware driver in the sim graph).

Creates a pseudo-terminal behind ``link_path`` and, every ``1/rate`` s of sim time, writes the
frames the real board's serial bridge would send (PROTOCOLS.md section 2):

- ``device: odour``: the world's (7.17) concentration at the robot's odour sensor
  (``ground_truth/odour``, plume_msgs/OdourConcentration) through the MiCS first-order
  response (5.3.2), as ODOR_VOC counts ``baseline_counts + counts_per_unit * c``;
- ``device: wind``: the flow (``ground_truth/flow`` when the world publishes it, else
  ``/world/info`` ``mean_flow``) seen from the robot, as six raw
  NTC values of ``ThermistorRingModel``; with ``calibration_output`` set, the node first
  writes a calibration file of that model (a simulated 64-heading turn, no noise on the
  turntable) for ``serial_wind_node``.

Run ``serial_odour_node`` / ``serial_wind_node`` with ``port:=<link_path>`` next to it. The
launcher does that for a mission driver flavour ``emulated`` (``EmulatedOdourBoardNode`` /
``EmulatedWindBoardNode``, one per device, with their own node names so both fit in one robot
host). The wind ring (and its calibration file) is built at start-up from the ``seed``
parameter (or 0), so the serial driver started after it finds the calibration file.
"""

from __future__ import annotations

import math
from typing import Any, List, Optional

import numpy as np
from geometry_msgs.msg import Vector3Stamped
from plume_msgs.msg import OdourConcentration, WorldInfo

from sensor_drivers.core.parameters import EMULATED_BOARD_PARAMETERS, emulated_board_parameters
from sensor_drivers.core.sampling import flow_problem, value_problem
from sensor_drivers.core.sim_models import OdourSensorModel, WindSensorModel, wrap_angle
from sensor_drivers.core.wind_estimator import ThermistorRingModel, WindCalibrationRecorder
from sensor_drivers.emulator import OdourBoardEmulator, PtyDevice, WindBoardEmulator
from sensor_drivers.nodes.common import run_node, SENSOR_QOS, SNAPSHOT_QOS
from sensor_drivers.nodes.sim_base import SimDriverNode


class EmulatedBoardNode(SimDriverNode):
    """Emulated board.

    Parameters: ``device`` (odour/wind), ``link_path`` (symlink to the pty), ``rate`` (Hz),
    ``counts_per_unit``, ``baseline_counts`` (odour), ``rise_90``, ``decay_10`` (s, odour),
    ``sigma_axis`` (m/s, wind), ``sigma_direction`` (rad, wind), ``calibration_output``
    (path, wind).
    """

    default_rate = EMULATED_BOARD_PARAMETERS['rate']

    def __init__(self, node_name: str = 'emulated_board', device: str = 'odour',
                 **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        for name, default in emulated_board_parameters(device).items():
            if not self.has_parameter(name):      # robot_id, seed, ...: SimDriverNode's
                self.declare_parameter(name, default)
        self.device_kind = self.get_parameter('device').value
        if self.device_kind not in ('odour', 'wind'):
            raise ValueError(f"emulated_board: parameter device must be 'odour' or 'wind', "
                             f'got {self.device_kind!r}')
        self.device = PtyDevice(self.get_parameter('link_path').value)
        self.snapshot = None
        self.model = None
        self.board = None
        self.local_flow = None
        self.ring = None
        if self.device_kind == 'wind':
            # the board's thermistor ring is hardware: fixed at start-up, from ``seed``
            seed = max(int(self.get_parameter('seed').value), 0)
            self.ring = ThermistorRingModel(np.random.default_rng([seed, 0x57494E44]))
            output = self.get_parameter('calibration_output').value
            if output:
                write_ring_calibration(self.ring, output)
        self.create_subscription(OdourConcentration, 'ground_truth/odour',
                                 self.guarded(self._on_odour), SNAPSHOT_QOS)
        self.create_subscription(Vector3Stamped, 'ground_truth/flow',
                                 self.guarded(self._on_flow), SENSOR_QOS)

    def _on_flow(self, msg: Vector3Stamped) -> None:
        v = msg.vector
        if self.truth_ok(msg, flow_problem(v.x, v.y, v.z)):
            self.local_flow = (v.x, v.y, v.z)

    def _on_odour(self, msg: OdourConcentration) -> None:
        if self.truth_ok(msg, value_problem(msg.concentration, 'odour')):
            self.snapshot = msg

    def on_world_ready(self, info: WorldInfo) -> None:
        """Build the board emulator with this node's generator."""
        if self.device_kind == 'odour':
            self.model = OdourSensorModel(self.rng, 1.0 / self.sample_rate,
                                          float(self.get_parameter('rise_90').value),
                                          float(self.get_parameter('decay_10').value))
            self.board = OdourBoardEmulator(int(self.get_parameter('baseline_counts').value),
                                            float(self.get_parameter('counts_per_unit').value))
        else:
            self.model = WindSensorModel(self.rng, float(self.get_parameter('sigma_axis').value),
                                         float(self.get_parameter('sigma_direction').value))
            self.board = WindBoardEmulator(self.ring)

    def sample(self, t: float) -> None:
        """Write one frame to the pty."""
        t_ms = int(t * 1000.0)
        if self.device_kind == 'odour':
            c_true = self.snapshot.concentration if self.snapshot is not None else 0.0
            self.device.write(self.board.frame(self.model.update(c_true, t), t_ms))
        else:
            f = self.world_info.mean_flow
            flow = self.local_flow if self.local_flow is not None else (f.x, f.y, f.z)
            direction, speed = self.model.sample(flow, float(self.pose[3]))
            self.device.write(self.board.frame(direction, speed, t_ms))
        self.published()

    def destroy_node(self) -> None:
        """Remove the pty and its symlink."""
        self.device.close()
        super().destroy_node()


class EmulatedOdourBoardNode(EmulatedBoardNode):
    """Emulated VOC board (node ``emulated_odour_board``), the ``emulated`` odour flavour."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('emulated_odour_board', 'odour', **kwargs)


class EmulatedWindBoardNode(EmulatedBoardNode):
    """Emulated wind board (node ``emulated_wind_board``), the ``emulated`` wind flavour."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('emulated_wind_board', 'wind', **kwargs)


def write_ring_calibration(ring: ThermistorRingModel, path: str, speed: float = 1.0) -> None:
    """Write a 64-heading calibration of ``ring`` (ideal turntable, 1 m/s flow) to ``path``."""
    recorder = WindCalibrationRecorder(samples_per_direction=10, settle_s=0.0)
    heading, t = 0.0, 0.0
    while not recorder.done:
        omega = recorder.step(t, heading, ring.raw(wrap_angle(math.pi - heading), speed))
        heading += omega * 0.05
        t += 0.05
    recorder.result().save(path)


def main(args: Optional[List[str]] = None) -> None:
    """Run the emulated board."""
    run_node(EmulatedBoardNode, args)


if __name__ == '__main__':
    main()

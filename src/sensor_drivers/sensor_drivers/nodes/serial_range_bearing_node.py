"""IR range-and-bearing board over a serial bridge: 8 sector strengths -> range and bearing.

Reads RAB_RAW stream blocks (binary frames or ``$RAB`` lines), converts each with the board's
public model and the per-sector ``calibration_file`` (toolbox format, see
``sensor_drivers.core.ir_board``), and publishes at ``rate`` Hz one ``range_bearing``
(plume_msgs/RangeBearingArray, sensor data) with the latest measurement of every emitter heard
during the cycle. Emitter ids are mapped to robot names by ``robot_ids`` (index = emitter id).
"""

from __future__ import annotations

from typing import Any, List, Optional
import math

from plume_common.guards import finite
from plume_msgs.msg import RangeBearing, RangeBearingArray

from sensor_drivers.core.ir_board import IrBoardModel
from sensor_drivers.core.parsers import DeviceParser
from sensor_drivers.core.records import stream_command
from sensor_drivers.nodes.common import run_node, SENSOR_QOS, SerialDriverNode


class SerialRangeBearingNode(SerialDriverNode):
    """Serial IR board driver.

    Parameters: ``protocol``, ``calibration_file`` (path, '' = toolbox defaults),
    ``board_id`` (own emitter id 0..31, selects calibration lines; -1 = own index in the
    names), ``robot_ids`` (string[], robot name of each emitter id; empty = ``team``, the
    launcher's mission order), ``rate`` (Hz), ``range_rel_sigma``, ``bearing_sigma`` (rad),
    ``sample_interval_ms``.
    """

    sensor_key = 'range_bearing'

    i2c_device = 'ir'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('range_bearing_driver', **kwargs)

    def configure(self) -> None:
        """Read the IR parameters (declared from the ROS-free table); load the calibration."""
        ids = [n for n in self.get_parameter('robot_ids').value]
        team = [n for n in self.get_parameter('team').value]
        # emitter id k is robot_ids[k]; without robot_ids, the mission's team order (the
        # launcher's shared ``team``), which is also the sim driver's neighbour_number
        self.names = ids if any(ids) else team
        board_id = int(self.get_parameter('board_id').value)
        if board_id < 0:
            board_id = self.names.index(self.robot_id) if self.robot_id in self.names else 0
        if not 0 <= board_id <= 31:
            raise ValueError(f'range_bearing_driver: parameter board_id must be 0..31, got '
                             f'{board_id}')
        rate = float(self.get_parameter('rate').value)
        if not rate > 0:
            raise ValueError(f'range_bearing_driver: parameter rate must be > 0 Hz, got {rate}')
        path = self.setting('calibration_file')
        self.model = IrBoardModel.from_file(path, board_id) if path else IrBoardModel()
        self.protocol = self.get_parameter('protocol').value
        self.interval_ms = int(self.get_parameter('sample_interval_ms').value)
        self._parser = DeviceParser('ir', self.protocol)
        self.latest = {}
        self.publisher = self.create_publisher(RangeBearingArray, 'range_bearing', SENSOR_QOS)
        self.create_timer(1.0 / rate, self.guarded(self._publish_cycle))

    def on_connect(self) -> bytes:
        """Start the stream (binary protocol)."""
        return stream_command(0, True, self.interval_ms) if self.protocol == 'binary' else b''

    def name_of(self, sender_id: int) -> str:
        """Robot name of an emitter id."""
        if sender_id < len(self.names) and self.names[sender_id]:
            return self.names[sender_id]
        return f'robot{sender_id}'

    def on_bytes(self, data: bytes, t: float) -> None:
        """Convert stream blocks into measurements (kept until the next cycle)."""
        for record in self.parser.feed(data):
            result = self.model.estimate(record.rssi)
            if result is None:
                continue
            if not self.rejects.check(None if finite(*result[:2])
                                      else 'estimate_not_finite'):
                continue
            self.latest[record.sender_id] = result
            self.record_received(t)

    def _publish_cycle(self) -> None:
        out = RangeBearingArray()
        out.header.stamp = self.get_clock().now().to_msg()
        out.header.frame_id = f'{self.robot_id}/base_link'
        out.observer_id = self.robot_id
        rel = float(self.get_parameter('range_rel_sigma').value)
        bearing_var = float(self.get_parameter('bearing_sigma').value) ** 2
        for sender_id, (range_m, bearing, rho) in sorted(self.latest.items()):
            out.measurements.append(RangeBearing(
                header=out.header, observer_id=self.robot_id, neighbour_id=self.name_of(sender_id),
                neighbour_number=sender_id, range=max(range_m, 0.0), bearing=bearing,
                elevation=0.0, range_variance=(rel * range_m) ** 2,
                bearing_variance=bearing_var, signal_strength=rho if math.isfinite(rho) else 0.0))
        self.latest = {}
        self.publisher.publish(out)


def main(args: Optional[List[str]] = None) -> None:
    """Run the driver."""
    run_node(SerialRangeBearingNode, args)


if __name__ == '__main__':
    main()

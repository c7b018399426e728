"""Salinity probe over serial: ``$SAL,<sample>,<ppt>,<degC>,<S/m>*hh`` lines (or binary).

Publishes ``salinity`` (plume_msgs/SalinityReading, sensor data) and ``/diagnostics``.
"""

from __future__ import annotations

from typing import Any, List, Optional
from plume_msgs.msg import SalinityReading

from sensor_drivers.core.parsers import DeviceParser
from sensor_drivers.nodes.common import run_node, sec_to_stamp, SENSOR_QOS, SerialDriverNode


class SerialSalinityNode(SerialDriverNode):
    """Serial salinity driver (parameters ``protocol``, ``probe_depth`` m, ``sigma`` ppt)."""

    sensor_key = 'salinity'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('salinity_driver', **kwargs)

    def configure(self) -> None:
        """Read the probe parameters (declared from SERIAL_DEVICE_PARAMETERS)."""
        self._parser = DeviceParser('salinity', self.get_parameter('protocol').value)
        self.publisher = self.create_publisher(SalinityReading, 'salinity', SENSOR_QOS)

    def on_bytes(self, data: bytes, t: float) -> None:
        """Decode samples and publish readings, stamped at receipt ``t``."""
        for record in self.parser.feed(data):
            msg = SalinityReading()
            msg.header.stamp = sec_to_stamp(t)
            msg.header.frame_id = f'{self.robot_id}/salinity_probe'
            msg.robot_id = self.robot_id
            msg.salinity = float(record.salinity)
            msg.salinity_variance = float(self.get_parameter('sigma').value) ** 2
            msg.depth = float(self.get_parameter('probe_depth').value)
            msg.temperature, msg.conductivity = float(record.temperature), \
                float(record.conductivity)
            self.publisher.publish(msg)
            self.record_received(t)


def main(args: Optional[List[str]] = None) -> None:
    """Run the driver."""
    run_node(SerialSalinityNode, args)


if __name__ == '__main__':
    main()

"""GPS receiver and compass over NMEA 0183 (GGA/RMC, HDT/HDG), checksum mandatory.

Publishes ``gps/fix`` (sensor_msgs/NavSatFix) and ``compass`` (plume_msgs/CompassHeading, ENU
heading in rad, CCW from east = map x) with sensor-data QoS, and ``/diagnostics``.
"""

from __future__ import annotations

from typing import Any, List, Optional
import math

from plume_msgs.msg import CompassHeading
from sensor_msgs.msg import NavSatFix, NavSatStatus

from sensor_drivers.core.parsers import GpsCompassParser, GpsFix
from sensor_drivers.core.sim_models import enu_heading_from_compass, wrap_angle
from sensor_drivers.nodes.common import run_node, sec_to_stamp, SENSOR_QOS, SerialDriverNode


class SerialGpsCompassNode(SerialDriverNode):
    """Serial GPS/compass.

    Parameters: ``heading_offset`` (rad), ``heading_sigma`` (rad), ``position_sigma`` (m).
    """

    sensor_key = 'gps_compass'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('gps_compass_driver', **kwargs)

    def configure(self) -> None:
        """Read the GPS/compass parameters (declared from SERIAL_DEVICE_PARAMETERS)."""
        self._parser = GpsCompassParser()
        self.fix_publisher = self.create_publisher(NavSatFix, 'gps/fix', SENSOR_QOS)
        self.compass_publisher = self.create_publisher(CompassHeading, 'compass', SENSOR_QOS)

    def on_bytes(self, data: bytes, t: float) -> None:
        """Decode sentences and publish fixes and headings, stamped at receipt ``t``."""
        stamp = sec_to_stamp(t)
        for item in self.parser.feed(data):
            if isinstance(item, GpsFix):
                fix = NavSatFix()
                fix.header.stamp, fix.header.frame_id = stamp, f'{self.robot_id}/gps'
                fix.status.service = NavSatStatus.SERVICE_GPS
                fix.status.status = (NavSatStatus.STATUS_NO_FIX if item.quality == 0 else
                                     NavSatStatus.STATUS_GBAS_FIX if item.quality in (4, 5)
                                     else NavSatStatus.STATUS_FIX)
                fix.latitude, fix.longitude, fix.altitude = item.latitude, item.longitude, \
                    item.altitude
                variance = float(self.get_parameter('position_sigma').value) ** 2
                if math.isfinite(item.hdop):
                    variance *= max(item.hdop, 1.0) ** 2
                fix.position_covariance = [variance, 0.0, 0.0, 0.0, variance, 0.0, 0.0, 0.0,
                                           4.0 * variance]
                fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_APPROXIMATED
                self.fix_publisher.publish(fix)
            else:
                msg = CompassHeading()
                msg.header.stamp, msg.header.frame_id = stamp, f'{self.robot_id}/base_link'
                msg.heading = wrap_angle(enu_heading_from_compass(item.heading_deg) +
                                         float(self.get_parameter('heading_offset').value))
                msg.heading_variance = float(self.get_parameter('heading_sigma').value) ** 2
                self.compass_publisher.publish(msg)
            self.record_received(t)


def main(args: Optional[List[str]] = None) -> None:
    """Run the driver."""
    run_node(SerialGpsCompassNode, args)


if __name__ == '__main__':
    main()

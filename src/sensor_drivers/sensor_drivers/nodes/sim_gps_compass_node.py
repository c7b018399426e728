"""Simulated GPS receiver and compass of a surface vehicle (24.1), from ground truth.

A thin adapter around :class:`sensor_drivers.core.rigs.GpsCompassRig`. Subscribes
``ground_truth/odom`` and ``/world/info``; publishes ``gps/fix`` (sensor_msgs/NavSatFix, local
tangent plane around ``origin_lat_deg``/``origin_lon_deg``) and ``compass``
(plume_msgs/CompassHeading, ENU heading) at ``rate`` Hz, sensor-data QoS.
"""

from __future__ import annotations

from typing import Any, List, Optional, Tuple

from builtin_interfaces.msg import Time as TimeMsg
from plume_msgs.msg import CompassHeading
from sensor_msgs.msg import NavSatFix, NavSatStatus

from sensor_drivers.core.rigs import DRIVER_NODE_NAMES, GpsCompassSample
from sensor_drivers.nodes.common import run_node, sec_to_stamp, SENSOR_QOS
from sensor_drivers.nodes.sim_base import SimDriverNode


def gps_compass_messages(sample: GpsCompassSample, robot_id: str, stamp: TimeMsg
                         ) -> Tuple[NavSatFix, CompassHeading]:
    """Return the NavSatFix and CompassHeading of one rig sample."""
    fix = NavSatFix()
    fix.header.stamp, fix.header.frame_id = stamp, f'{robot_id}/gps'
    fix.status.status = NavSatStatus.STATUS_GBAS_FIX
    fix.status.service = NavSatStatus.SERVICE_GPS
    fix.latitude, fix.longitude, fix.altitude = sample.latitude, sample.longitude, \
        sample.altitude
    variance = sample.position_variance
    fix.position_covariance = [variance, 0.0, 0.0, 0.0, variance, 0.0, 0.0, 0.0, variance]
    fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
    compass = CompassHeading()
    compass.header.stamp, compass.header.frame_id = stamp, f'{robot_id}/base_link'
    compass.heading, compass.heading_variance = sample.heading, sample.heading_variance
    return fix, compass


class SimGpsCompassNode(SimDriverNode):
    """Simulated GPS + compass; parameters: the fields of ``GpsCompassRigParams`` (5 Hz)."""

    sensor = 'gps_compass'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(DRIVER_NODE_NAMES['gps_compass'], **kwargs)
        self.fix_publisher = self.create_publisher(NavSatFix, 'gps/fix', SENSOR_QOS)
        self.compass_publisher = self.create_publisher(CompassHeading, 'compass', SENSOR_QOS)

    def sample(self, t: float) -> None:
        """Publish one fix and one heading stamped ``t``."""
        fix, compass = gps_compass_messages(self.rig.sample(self.pose, t), self.robot_id,
                                            sec_to_stamp(t))
        self.fix_publisher.publish(fix)
        self.compass_publisher.publish(compass)
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated GPS/compass driver."""
    run_node(SimGpsCompassNode, args)


if __name__ == '__main__':
    main()

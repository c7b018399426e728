"""Simulated GPS receiver and compass of a surface vehicle (24.1), from ground truth.

Subscribes ``ground_truth/odom`` and ``/world/info``; publishes ``gps/fix``
(sensor_msgs/NavSatFix, local tangent plane around ``origin_lat_deg``/``origin_lon_deg``) and
``compass`` (plume_msgs/CompassHeading, ENU heading) at ``rate`` Hz, sensor-data QoS.
"""

from __future__ import annotations

from typing import Any, List, Optional
import numpy as np
from plume_msgs.msg import CompassHeading
from sensor_msgs.msg import NavSatFix, NavSatStatus

from sensor_drivers.core.sim_models import GpsCompassModel
from sensor_drivers.nodes.common import run_node, SENSOR_QOS
from sensor_drivers.nodes.sim_base import SimDriverNode


class SimGpsCompassNode(SimDriverNode):
    """Simulated GPS + compass.

    Parameters: ``position_sigma`` (m), ``heading_sigma`` (rad), ``origin_lat_deg``,
    ``origin_lon_deg`` (deg), ``rate`` (Hz, default 5).
    """

    default_rate = 5.0

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('gps_compass_driver', **kwargs)
        self.declare_parameter('position_sigma', 0.02)
        self.declare_parameter('heading_sigma', 0.01)
        self.declare_parameter('origin_lat_deg', 38.7)
        self.declare_parameter('origin_lon_deg', -9.3)
        self.model = None
        self.fix_publisher = self.create_publisher(NavSatFix, 'gps/fix', SENSOR_QOS)
        self.compass_publisher = self.create_publisher(CompassHeading, 'compass', SENSOR_QOS)
        self.validate()

    def make_model(self, rng: np.random.Generator) -> GpsCompassModel:
        """The GPS/compass model from the declared parameters."""
        return GpsCompassModel(
            rng, *(float(self.get_parameter(n).value) for n in (
                'position_sigma', 'heading_sigma', 'origin_lat_deg', 'origin_lon_deg')))

    def sample(self, t: float) -> None:
        """Publish one fix and one heading."""
        x, y, heading, lat, lon = self.model.sample(self.pose)
        stamp = self.get_clock().now().to_msg()
        fix = NavSatFix()
        fix.header.stamp, fix.header.frame_id = stamp, f'{self.robot_id}/gps'
        fix.status.status = NavSatStatus.STATUS_GBAS_FIX
        fix.status.service = NavSatStatus.SERVICE_GPS
        fix.latitude, fix.longitude, fix.altitude = lat, lon, float(self.pose[2])
        variance = self.model.position_sigma ** 2
        fix.position_covariance = [variance, 0.0, 0.0, 0.0, variance, 0.0, 0.0, 0.0, variance]
        fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
        self.fix_publisher.publish(fix)
        compass = CompassHeading()
        compass.header.stamp, compass.header.frame_id = stamp, f'{self.robot_id}/base_link'
        compass.heading, compass.heading_variance = heading, self.model.heading_sigma ** 2
        self.compass_publisher.publish(compass)
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated GPS/compass driver."""
    run_node(SimGpsCompassNode, args)


if __name__ == '__main__':
    main()

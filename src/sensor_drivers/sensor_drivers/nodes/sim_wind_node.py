"""Simulated anemometer: the flow at the robot, in the robot frame, with the noise of (7.14).

A thin adapter around :class:`sensor_drivers.core.rigs.WindRig`. Subscribes
``ground_truth/odom`` (nav_msgs/Odometry), ``/world/info`` (plume_msgs/WorldInfo:
``mean_flow``, the laminar wind of 7.2.1) and ``ground_truth/flow``
(geometry_msgs/Vector3Stamped, the local flow the world publishes; it overrides
``mean_flow``). Publishes ``wind`` (plume_msgs/WindReading, sensor-data QoS) at ``rate`` Hz.
"""

from __future__ import annotations

from typing import Any, List, Optional
import numpy as np
from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import Vector3Stamped
from plume_msgs.msg import WindReading

from sensor_drivers.core.rigs import DRIVER_NODE_NAMES, WindSample
from sensor_drivers.core.sampling import flow_problem, TruthHistory
from sensor_drivers.nodes.common import run_node, sec_to_stamp, SENSOR_QOS, stamp_to_sec
from sensor_drivers.nodes.sim_base import SimDriverNode


def wind_message(sample: WindSample, robot_id: str, stamp: TimeMsg) -> WindReading:
    """Return the WindReading of one rig sample (robot frame ``<robot_id>/base_link``)."""
    msg = WindReading()
    msg.header.stamp = stamp
    msg.header.frame_id = f'{robot_id}/base_link'
    msg.robot_id = robot_id
    msg.direction = sample.direction
    msg.direction_variance = sample.direction_variance
    msg.speed = sample.speed
    msg.speed_variance = sample.speed_variance
    msg.log_likelihood = 0.0
    return msg


class SimWindNode(SimDriverNode):
    """Simulated wind sensor; parameters: the fields of ``WindRigParams``."""

    sensor = 'wind'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(DRIVER_NODE_NAMES['wind'], **kwargs)
        self.local_flow: Optional[np.ndarray] = None
        self.flows = TruthHistory()
        self.publisher = self.create_publisher(WindReading, 'wind', SENSOR_QOS)
        self.create_subscription(Vector3Stamped, 'ground_truth/flow',
                                 self.guarded(self._on_flow), SENSOR_QOS)

    def _on_flow(self, msg: Vector3Stamped) -> None:
        v = msg.vector
        if self.truth_ok(msg, flow_problem(v.x, v.y, v.z)):
            self.flows.add(stamp_to_sec(msg.header.stamp), np.array([v.x, v.y, v.z]))
            self.local_flow = self.flows.latest()

    def truth_histories(self) -> list:
        """The pose and the local flow."""
        return [self.poses, self.flows]

    def select_truth(self, t: float) -> None:
        """The local flow in force at ``t``."""
        if self.flows:
            self.local_flow = self.flows.at(t)

    def flow(self) -> np.ndarray:
        """The latest true flow at the robot (m/s, map frame): local, else the mean flow."""
        if self.local_flow is not None:
            return self.local_flow
        f = self.world_info.mean_flow
        return np.array([f.x, f.y, f.z])

    def sample(self, t: float) -> None:
        """Publish one noisy wind reading stamped ``t``."""
        sample = self.rig.sample(self.flow(), float(self.pose[3]), t)
        self.publisher.publish(wind_message(sample, self.robot_id, sec_to_stamp(t)))
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated wind driver."""
    run_node(SimWindNode, args)


if __name__ == '__main__':
    main()

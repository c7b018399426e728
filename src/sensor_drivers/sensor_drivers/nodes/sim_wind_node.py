"""Simulated anemometer: the flow at the robot, in the robot frame, with the noise of (7.14).

Subscribes ``ground_truth/odom`` (nav_msgs/Odometry), ``/world/info`` (plume_msgs/WorldInfo:
``mean_flow``, the laminar wind of 7.2.1) and optionally ``ground_truth/flow``
(geometry_msgs/Vector3Stamped, the local flow if the world publishes it; it overrides
``mean_flow``). Publishes ``wind`` (plume_msgs/WindReading, sensor-data QoS) at ``rate`` Hz.
"""

from __future__ import annotations

from typing import Any, List, Optional
import numpy as np
from geometry_msgs.msg import Vector3Stamped
from plume_msgs.msg import WindReading

from sensor_drivers.core.sim_models import WindSensorModel
from sensor_drivers.nodes.common import run_node, SENSOR_QOS
from sensor_drivers.nodes.sim_base import SimDriverNode


class SimWindNode(SimDriverNode):
    """Simulated wind sensor (parameters: ``sigma_axis`` m/s, ``sigma_direction`` rad)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('wind_driver', **kwargs)
        self.declare_parameter('sigma_axis', 0.1)
        self.declare_parameter('sigma_direction', 0.0)
        for name in ('sigma_axis', 'sigma_direction'):
            if not float(self.get_parameter(name).value) >= 0.0:
                raise ValueError(f'wind_driver: parameter {name} must be >= 0')
        self.model = None
        self.local_flow = None
        self.publisher = self.create_publisher(WindReading, 'wind', SENSOR_QOS)
        self.validate()
        self.create_subscription(Vector3Stamped, 'ground_truth/flow', self._on_flow,
                                 SENSOR_QOS)

    def make_model(self, rng: np.random.Generator) -> WindSensorModel:
        """The (7.14) model from the declared parameters."""
        return WindSensorModel(rng, float(self.get_parameter('sigma_axis').value),
                               float(self.get_parameter('sigma_direction').value))

    def _on_flow(self, msg: Vector3Stamped) -> None:
        self.local_flow = np.array([msg.vector.x, msg.vector.y, msg.vector.z])

    def sample(self, t: float) -> None:
        """Publish one noisy wind reading."""
        if self.local_flow is not None:
            flow = self.local_flow
        else:
            f = self.world_info.mean_flow
            flow = np.array([f.x, f.y, f.z])
        direction, speed = self.model.sample(flow, float(self.pose[3]))
        msg = WindReading()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = f'{self.robot_id}/base_link'
        msg.robot_id = self.robot_id
        msg.direction = direction
        msg.direction_variance = self.model.direction_variance(speed)
        msg.speed = speed
        msg.speed_variance = self.model.sigma_axis ** 2
        msg.log_likelihood = 0.0
        self.publisher.publish(msg)
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated wind driver."""
    run_node(SimWindNode, args)


if __name__ == '__main__':
    main()

"""Simulated salinity probe: the world's salinity at the probe + (25.1) half-normal noise.

Subscribes ``ground_truth/odom`` (probe depth = -z), ``/world/info`` and
``ground_truth/salinity`` (plume_msgs/SalinityReading, the noise-free salinity at the vehicle
as published by the world). Publishes ``salinity`` (plume_msgs/SalinityReading, sensor data)
at ``rate`` Hz.
"""

from __future__ import annotations

from typing import Any, List, Optional
import math

import numpy as np
from plume_msgs.msg import SalinityReading

from sensor_drivers.core.sim_models import SalinityProbeModel
from sensor_drivers.nodes.common import run_node, RELIABLE_QOS, SENSOR_QOS
from sensor_drivers.nodes.sim_base import SimDriverNode


class SimSalinityNode(SimDriverNode):
    """Simulated probe (parameters ``sigma`` ppt, ``tau`` s, ``noise``, ``ambient`` ppt)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('salinity_driver', **kwargs)
        self.declare_parameter('sigma', 0.1)
        self.declare_parameter('tau', 0.0)
        self.declare_parameter('noise', 'half_normal')
        self.declare_parameter('ambient', 35.0)
        self.truth = None
        self.model = None
        self.publisher = self.create_publisher(SalinityReading, 'salinity', SENSOR_QOS)
        self.validate()
        self.create_subscription(SalinityReading, 'ground_truth/salinity', self._on_truth,
                                 RELIABLE_QOS)

    def make_model(self, rng: np.random.Generator) -> SalinityProbeModel:
        """The probe model from the declared parameters."""
        return SalinityProbeModel(
            rng, float(self.get_parameter('sigma').value),
            float(self.get_parameter('tau').value), str(self.get_parameter('noise').value),
            float(self.get_parameter('ambient').value))

    def _on_truth(self, msg: SalinityReading) -> None:
        self.truth = msg

    def ready(self) -> bool:
        """Also wait for the first salinity truth."""
        return super().ready() and self.truth is not None

    def sample(self, t: float) -> None:
        """Publish one probe reading."""
        value, variance = self.model.sample(self.truth.salinity, t)
        msg = SalinityReading()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = f'{self.robot_id}/salinity_probe'
        msg.robot_id = self.robot_id
        msg.salinity, msg.salinity_variance = value, variance
        msg.depth = max(-float(self.pose[2]), 0.0)
        msg.temperature = self.truth.temperature if self.truth.temperature else math.nan
        msg.conductivity = math.nan
        self.publisher.publish(msg)
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated salinity driver."""
    run_node(SimSalinityNode, args)


if __name__ == '__main__':
    main()

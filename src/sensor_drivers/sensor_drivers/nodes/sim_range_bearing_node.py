"""Simulated IR range-and-bearing board (5.3.3) from the world's ground truth.

Subscribes ``ground_truth/odom`` (own pose), ``/world/info`` (robot ids) and
``/<id>/ground_truth/odom`` of every other robot. At ``rate`` Hz (10 Hz; 5 Hz in the tunnel
trials) publishes ``range_bearing`` (plume_msgs/RangeBearingArray, sensor-data QoS) with one
measurement per visible neighbour: 10 % range and 0.15 rad bearing error, per-emitter power
bias (``emitter_bias_ids`` / ``emitter_bias_factors``), occlusion by a third robot (disc of
``robot_radius``), optional range limit.
"""

from __future__ import annotations

from typing import Any, List, Optional
import math

import numpy as np
from nav_msgs.msg import Odometry
from plume_msgs.msg import RangeBearing, RangeBearingArray, WorldInfo

from sensor_drivers.core.sim_models import RangeBearingModel, segment_occluded
from sensor_drivers.nodes.common import run_node, RELIABLE_QOS, SENSOR_QOS, yaw_from_quaternion
from sensor_drivers.nodes.sim_base import SimDriverNode


class SimRangeBearingNode(SimDriverNode):
    """Simulated IR board.

    Parameters: ``range_rel_sigma``, ``bearing_sigma`` (rad), ``elevation_sigma`` (rad),
    ``max_range`` (m, 0 = unlimited), ``robot_radius`` (m, occluder size, 0 = no occlusion),
    ``emitter_bias_ids`` (string[]), ``emitter_bias_factors`` (double[]), ``rate`` (Hz).
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('range_bearing_driver', **kwargs)
        self.declare_parameter('range_rel_sigma', 0.1)
        self.declare_parameter('bearing_sigma', 0.15)
        self.declare_parameter('elevation_sigma', 0.0)
        self.declare_parameter('max_range', 0.0)
        self.declare_parameter('robot_radius', 0.065)
        self.declare_parameter('emitter_bias_ids', [''])
        self.declare_parameter('emitter_bias_factors', [1.0])
        ids = [i for i in self.get_parameter('emitter_bias_ids').value if i]
        factors = list(self.get_parameter('emitter_bias_factors').value)[:len(ids)] \
            if ids else []
        if len(ids) != len(factors):
            raise ValueError('range_bearing_driver: emitter_bias_ids and emitter_bias_factors '
                             f'must have the same length ({len(ids)} ids, {len(factors)} '
                             'factors)')
        self.emitter_bias = dict(zip(ids, factors))
        self.model = None
        self.neighbours = {}
        self.publisher = self.create_publisher(RangeBearingArray, 'range_bearing', SENSOR_QOS)
        self.validate()

    def make_model(self, rng: np.random.Generator) -> RangeBearingModel:
        """The IR board model from the declared parameters."""
        max_range = float(self.get_parameter('max_range').value)
        return RangeBearingModel(
            rng, float(self.get_parameter('range_rel_sigma').value),
            float(self.get_parameter('bearing_sigma').value), self.emitter_bias,
            float(self.get_parameter('elevation_sigma').value),
            max_range if max_range > 0 else math.inf)

    def on_world_ready(self, info: WorldInfo) -> None:
        """Create the model and subscribe to the other robots' ground truth."""
        self.model = self.make_model(self.rng)
        for number, other in enumerate(info.robot_ids):
            if other == self.robot_id:
                continue
            self.create_subscription(
                Odometry, f'/{other}/ground_truth/odom',
                lambda msg, name=other, n=number: self._on_neighbour(name, n, msg),
                RELIABLE_QOS)

    def _on_neighbour(self, name: str, number: int, msg: Odometry) -> None:
        p = msg.pose.pose.position
        self.neighbours[name] = (number, np.array(
            [p.x, p.y, p.z, yaw_from_quaternion(msg.pose.pose.orientation)]))

    def sample(self, t: float) -> None:
        """Publish one board cycle."""
        radius = float(self.get_parameter('robot_radius').value)
        out = RangeBearingArray()
        out.header.stamp = self.get_clock().now().to_msg()
        out.header.frame_id = f'{self.robot_id}/base_link'
        out.observer_id = self.robot_id
        for name in sorted(self.neighbours):
            number, pose = self.neighbours[name]
            others = [p for n, (_, p) in self.neighbours.items() if n != name]
            visible = radius <= 0 or not segment_occluded(self.pose, pose, others, radius)
            result = self.model.measure(self.pose, pose, visible, emitter_id=name)
            if result is None:
                continue
            measured_range, bearing, elevation = result
            range_var, bearing_var = self.model.variances(measured_range)
            out.measurements.append(RangeBearing(
                header=out.header, observer_id=self.robot_id, neighbour_id=name,
                neighbour_number=number % 32, range=measured_range, bearing=bearing,
                elevation=elevation, range_variance=range_var, bearing_variance=bearing_var,
                signal_strength=0.0))
        self.publisher.publish(out)
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated IR range-and-bearing driver."""
    run_node(SimRangeBearingNode, args)


if __name__ == '__main__':
    main()

"""Simulated salinity probe: the world's salinity at the probe + (25.1) half-normal noise.

A thin adapter around :class:`sensor_drivers.core.rigs.SalinityRig`. Subscribes
``ground_truth/odom`` (probe depth = -z), ``/world/info`` and ``ground_truth/salinity``
(plume_msgs/SalinityReading, the noise-free salinity at the vehicle as published by the world).
Publishes ``salinity`` (plume_msgs/SalinityReading, sensor data) at ``rate`` Hz.
"""

from __future__ import annotations

from typing import Any, List, Optional
import math

from builtin_interfaces.msg import Time as TimeMsg
from plume_msgs.msg import SalinityReading

from sensor_drivers.core.rigs import DRIVER_NODE_NAMES, SalinitySample
from sensor_drivers.core.sampling import SALINITY_RANGE, TruthHistory, value_problem
from sensor_drivers.nodes.common import (run_node, RELIABLE_QOS, sec_to_stamp, SENSOR_QOS,
                                         stamp_to_sec)
from sensor_drivers.nodes.sim_base import SimDriverNode


def salinity_message(sample: SalinitySample, robot_id: str, depth: float, temperature: float,
                     stamp: TimeMsg) -> SalinityReading:
    """Return the SalinityReading of one rig sample (depth m, positive down; degC or NaN)."""
    msg = SalinityReading()
    msg.header.stamp = stamp
    msg.header.frame_id = f'{robot_id}/salinity_probe'
    msg.robot_id = robot_id
    msg.salinity, msg.salinity_variance = sample.salinity, sample.salinity_variance
    msg.depth = depth
    msg.temperature = temperature
    msg.conductivity = math.nan
    return msg


class SimSalinityNode(SimDriverNode):
    """Simulated probe; parameters: the fields of ``SalinityRigParams``."""

    sensor = 'salinity'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(DRIVER_NODE_NAMES['salinity'], **kwargs)
        self.truth: Optional[SalinityReading] = None
        self.truths = TruthHistory()
        self.publisher = self.create_publisher(SalinityReading, 'salinity', SENSOR_QOS)
        self.create_subscription(SalinityReading, 'ground_truth/salinity',
                                 self.guarded(self._on_truth), RELIABLE_QOS)

    def _on_truth(self, msg: SalinityReading) -> None:
        problem = value_problem(msg.salinity, 'salinity', *SALINITY_RANGE)
        if problem is None and math.isinf(msg.temperature):
            problem = 'temperature_not_finite'   # NaN: unknown, allowed
        if self.truth_ok(msg, problem):
            self.truths.add(stamp_to_sec(msg.header.stamp), msg)
            self.truth = self.truths.latest()

    def truth_histories(self) -> list:
        """The pose and the salinity truth."""
        return [self.poses, self.truths]

    def select_truth(self, t: float) -> None:
        """The salinity truth in force at ``t``."""
        self.truth = self.truths.at(t)

    def ready(self) -> bool:
        """Also wait for the first salinity truth."""
        return super().ready() and bool(self.truths)

    def sample(self, t: float) -> None:
        """Publish one probe reading stamped ``t``."""
        sample = self.rig.sample(self.truth.salinity, t)
        temperature = self.truth.temperature if self.truth.temperature else math.nan
        self.publisher.publish(salinity_message(sample, self.robot_id,
                                                max(-float(self.pose[2]), 0.0), temperature,
                                                sec_to_stamp(t)))
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated salinity driver."""
    run_node(SimSalinityNode, args)


if __name__ == '__main__':
    main()

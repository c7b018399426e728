"""Simulated MiCS-5521 VOC board: the world's concentration -> first-order sensor -> baseline.

A thin adapter around :class:`sensor_drivers.core.rigs.OdourRig` (5.3.2). Subscribes
``ground_truth/odom``, ``/world/info`` and ``ground_truth/odour``
(plume_msgs/OdourConcentration: the world's (7.17) concentration at this robot's odour sensor,
``World.odour_concentration``; the world alone decides the sensor point, from the vehicle's
``odour_sensor_height``). Publishes ``odour`` (plume_msgs/OdourReading, sensor-data QoS) at
``rate`` Hz with raw, baseline and subtracted values.

Staleness: the world publishes the truth after every world step, just before that step's
``/clock``, so a reading at time t normally uses the concentration at t, and never one more
than a world step (plus DDS delivery) old; the concentration is held between truths. The
subscription keeps only the latest truth (reliable, depth 1), so a busy executor never works
through a backlog of old ones.
"""

from __future__ import annotations

from typing import Any, List, Optional
from builtin_interfaces.msg import Time as TimeMsg
from plume_msgs.msg import OdourConcentration, OdourReading

from sensor_drivers.core.rigs import DRIVER_NODE_NAMES, OdourSample
from sensor_drivers.core.sampling import TruthHistory, value_problem
from sensor_drivers.nodes.common import (run_node, sec_to_stamp, SENSOR_QOS, SNAPSHOT_QOS,
                                         stamp_to_sec)
from sensor_drivers.nodes.sim_base import SimDriverNode


def odour_message(sample: OdourSample, robot_id: str, stamp: TimeMsg) -> OdourReading:
    """Return the OdourReading of one rig sample."""
    msg = OdourReading()
    msg.header.stamp = stamp
    msg.header.frame_id = f'{robot_id}/base_link'
    msg.robot_id = robot_id
    msg.technology = OdourReading.TECHNOLOGY_SIMULATED
    msg.mpn = 'MiCS-5521 (simulated)'
    msg.raw_units = 'concentration'
    msg.raw, msg.raw_air = sample.raw, sample.raw_air
    msg.value, msg.baseline_ready = sample.value, sample.ready
    msg.pump_state = 255
    return msg


class SimOdourNode(SimDriverNode):
    """Simulated odour sensor; parameters: the fields of ``OdourRigParams`` (rate 20 Hz)."""

    sensor = 'odour'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(DRIVER_NODE_NAMES['odour'], **kwargs)
        self.truth: Optional[OdourConcentration] = None
        self.truths = TruthHistory()
        self.publisher = self.create_publisher(OdourReading, 'odour', SENSOR_QOS)
        self.create_subscription(OdourConcentration, 'ground_truth/odour',
                                 self.guarded(self._on_truth), SNAPSHOT_QOS)

    def _on_truth(self, msg: OdourConcentration) -> None:
        if self.truth_ok(msg, value_problem(msg.concentration, 'odour')):
            self.truths.add(stamp_to_sec(msg.header.stamp), msg)
            self.truth = self.truths.latest()

    def truth_histories(self) -> list:
        """The pose and the odour truth."""
        return [self.poses, self.truths]

    def select_truth(self, t: float) -> None:
        """The odour truth in force at ``t``."""
        self.truth = self.truths.at(t)

    def ready(self) -> bool:
        """Also wait for the first odour truth."""
        return super().ready() and bool(self.truths)

    def sample(self, t: float) -> None:
        """Publish one odour reading stamped ``t``."""
        sample = self.rig.sample(self.truth.concentration, t)
        self.publisher.publish(odour_message(sample, self.robot_id, sec_to_stamp(t)))
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated odour driver."""
    run_node(SimOdourNode, args)


if __name__ == '__main__':
    main()

"""Simulated IR range-and-bearing board (5.3.3) from the world's ground truth.

A thin adapter around :class:`sensor_drivers.core.rigs.RangeBearingRig`. Subscribes
``ground_truth/odom`` (own pose), ``/world/info`` (robot ids), ``/<id>/ground_truth/odom`` of
every other robot and ``ground_truth/line_of_sight`` (plume_msgs/LineOfSight: the world's
``World.line_of_sight`` from this robot, the one occlusion model, with the world's vehicle
radii and heights; published with the odometry, so it belongs to the same poses). Each reading
takes the own pose, the neighbours' poses and the line of sight in force at its instant, all
from the same world tick (a history per stream, as the other sim drivers keep theirs), and
waits until every stream has delivered that tick: with the newest neighbour pose instead, a
neighbour read one odometry period ahead of the own pose (about 1 cm at 0.1 m/s), which the
formation feedback of (17.5) turned into a forward push of the whole team. At ``rate``
Hz (10 Hz; 5 Hz in the tunnel trials) publishes ``range_bearing``
(plume_msgs/RangeBearingArray, sensor-data QoS) with one measurement per visible neighbour:
10 % range and 0.15 rad bearing error, per-emitter power bias (``emitter_bias_ids`` /
``emitter_bias_factors``), optional range limit.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence

from builtin_interfaces.msg import Time as TimeMsg
from nav_msgs.msg import Odometry
from plume_msgs.msg import LineOfSight, RangeBearing, RangeBearingArray, WorldInfo

from sensor_drivers.core.rigs import DRIVER_NODE_NAMES, RangeBearingSample
from sensor_drivers.core.sampling import pose_problem, TruthHistory
from sensor_drivers.nodes.common import (run_node, RELIABLE_QOS, sec_to_stamp, SENSOR_QOS,
                                         stamp_to_sec)
from sensor_drivers.nodes.sim_base import pose_of, SimDriverNode


def visibility(msg: LineOfSight) -> Dict[str, bool]:
    """Return ``{robot id: visible}`` of a LineOfSight truth."""
    return {name: bool(seen) for name, seen in zip(msg.robot_ids, msg.visible)}


def range_bearing_message(samples: Sequence[RangeBearingSample], robot_id: str,
                          stamp: TimeMsg) -> RangeBearingArray:
    """Return the RangeBearingArray of one board cycle (neighbour numbers modulo 32)."""
    out = RangeBearingArray()
    out.header.stamp = stamp
    out.header.frame_id = f'{robot_id}/base_link'
    out.observer_id = robot_id
    for s in samples:
        out.measurements.append(RangeBearing(
            header=out.header, observer_id=robot_id, neighbour_id=s.neighbour_id,
            neighbour_number=s.number % 32, range=s.range, bearing=s.bearing,
            elevation=s.elevation, range_variance=s.range_variance,
            bearing_variance=s.bearing_variance, signal_strength=0.0))
    return out


class SimRangeBearingNode(SimDriverNode):
    """Simulated IR board; parameters: the fields of ``RangeBearingRigParams``."""

    sensor = 'range_bearing'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(DRIVER_NODE_NAMES['range_bearing'], **kwargs)
        self.neighbours: Dict[str, tuple] = {}       # name -> (number, pose at the instant)
        self.visible: Optional[Dict[str, bool]] = None
        self.neighbour_poses: Dict[str, TruthHistory] = {}
        self._numbers: Dict[str, int] = {}
        self.sights = TruthHistory()
        self.publisher = self.create_publisher(RangeBearingArray, 'range_bearing', SENSOR_QOS)
        self.create_subscription(LineOfSight, 'ground_truth/line_of_sight',
                                 self.guarded(self._on_sight), RELIABLE_QOS)

    def on_world_ready(self, info: WorldInfo) -> None:
        """Create the rig and subscribe to the other robots' ground truth."""
        super().on_world_ready(info)
        for number, other in enumerate(info.robot_ids):
            if other == self.robot_id:
                continue
            self.create_subscription(
                Odometry, f'/{other}/ground_truth/odom', self.guarded(
                    lambda msg, name=other, n=number: self._on_neighbour(name, n, msg),
                    'neighbour_odom'), RELIABLE_QOS)

    def _on_neighbour(self, name: str, number: int, msg: Odometry) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        if self.truth_ok(msg, pose_problem(p.x, p.y, p.z, (q.x, q.y, q.z, q.w))):
            history = self.neighbour_poses.setdefault(name, TruthHistory())
            history.add(stamp_to_sec(msg.header.stamp), pose_of(msg))
            self._numbers[name] = number
            self.neighbours[name] = (number, history.latest())

    def _on_sight(self, msg: LineOfSight) -> None:
        problem = None if len(msg.robot_ids) == len(msg.visible) else 'sight_lengths'
        if self.truth_ok(msg, problem):
            self.sights.add(stamp_to_sec(msg.header.stamp), visibility(msg))
            self.visible = self.sights.latest()

    def truth_histories(self) -> list:
        """The own pose, every neighbour's pose and the line of sight."""
        return [self.poses, *self.neighbour_poses.values(), self.sights]

    def select_truth(self, t: float) -> None:
        """The neighbours' poses and the line of sight in force at ``t``."""
        self.neighbours = {name: (self._numbers[name], history.at(t))
                           for name, history in self.neighbour_poses.items()}
        if self.sights:
            self.visible = self.sights.at(t)

    def ready(self) -> bool:
        """Also wait for the first line-of-sight truth."""
        return super().ready() and self.visible is not None

    def sample(self, t: float) -> None:
        """Publish one board cycle stamped ``t``."""
        samples = self.rig.sample(self.pose, self.neighbours, self.visible, t)
        self.publisher.publish(range_bearing_message(samples, self.robot_id, sec_to_stamp(t)))
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated IR range-and-bearing driver."""
    run_node(SimRangeBearingNode, args)


if __name__ == '__main__':
    main()

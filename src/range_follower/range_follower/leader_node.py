"""ROS 2 node of a Part III leader: lawnmower path following with along-path coordination.

Thin wrapper around :class:`range_follower.leader.LeaderCore`; relative names:

Subscribes
    ``navigation/odom`` (nav_msgs/Odometry, reliable 10): own position (map frame, GPS-based
    on the real ASV) and heading (compass);
    ``/formation/share`` (plume_msgs/FormationShare, reliable 20): the partner leader's
    position, projected on the shared path to get its coordination state;
    ``modem/rx`` (plume_msgs/AcousticFrame, reliable 10): ranging requests (the follower's
    relayed odour, 24.1, is logged in the share's ``relayed_odour``).
Publishes
    ``reference`` (plume_msgs/SpeedHeadingReference, reliable 10);
    ``modem/tx`` (plume_msgs/AcousticFrame, reliable 10): a KIND_RANGE_REPLY every control
    cycle, which arms the modem's transponder reply with the current heading (11.2.3);
    ``/formation/share`` (plume_msgs/FormationShare, reliable 20): own position and heading.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np
from nav_msgs.msg import Odometry
from plume_msgs.msg import AcousticFrame, FormationShare, SpeedHeadingReference
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from range_follower.core.payload import decode_request, PayloadError
from range_follower.follower_node import RELIABLE_QOS, seconds_stamp, yaw_of
from range_follower.leader import LawnmowerPath, LeaderCore, LeaderParams
from sensor_drivers.nodes.common import run_node

SHARE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=20,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)

#: name -> (default, unit, description)
LEADER_PARAMETERS = {
    'robot_id': ('', '-', "this vehicle's id; '' = namespace"),
    'partner_id': ('', '-', 'id of the other leader (its FormationShare is used)'),
    'leader_index': (0, '-', '0 = leader A (right / front), 1 = leader B (left / back)'),
    'arrangement': ('side_by_side', '-', "'side_by_side' (11.1) or 'in_line' (13)"),
    'leader_separation': (13.0, 'm', 'd between the leaders'),
    'speed': (0.5, 'm/s', 'v_f, nominal centre-path speed'),
    'path_start_x': (300.0, 'm', 'lawnmower centre-path start, map x'),
    'path_start_y': (160.0, 'm', 'lawnmower centre-path start, map y'),
    'path_heading': (math.pi, 'rad', 'heading of the first leg'),
    'leg_length': (60.0, 'm', 'length of each straight leg'),
    'legs': (3, '-', 'number of legs'),
    'turn_radius': (20.0, 'm', 'radius of the turns'),
    'first_turn': ('left', '-', "'left' or 'right'"),
    'lookahead': (6.0, 'm', 'line-of-sight lookahead distance'),
    'coordination_gain': (0.2, 'm/s', 'k_coord of the tanh along-path synchronisation'),
    'speed_max': (1.0, 'm/s', 'speed saturation'),
    'control_period': (0.1, 's', 'control loop period'),
}


class LeaderNode(Node):
    """One lawnmower leader."""

    def __init__(self, **kwargs) -> None:
        super().__init__('leader', **kwargs)
        for name, (default, unit, text) in LEADER_PARAMETERS.items():
            self.declare_parameter(name, default,
                                   ParameterDescriptor(description=f'{text} [{unit}]'))
        get = lambda name: self.get_parameter(name).value  # noqa: E731
        self.robot_id = get('robot_id') or self.get_namespace().strip('/').split('/')[-1]
        self.partner_id = get('partner_id')
        index = int(get('leader_index'))
        if index not in (0, 1):
            raise ValueError(f'leader_index: must be 0 or 1, got {index}')
        arrangement = get('arrangement')
        d = float(get('leader_separation'))
        if not d > 0.0:
            raise ValueError('leader_separation: must be > 0 m')
        if arrangement == 'side_by_side':
            offsets = [(-0.5 * d, 0.0), (0.5 * d, 0.0)]
        elif arrangement == 'in_line':
            offsets = [(0.0, 0.0), (0.0, -d)]
        else:
            raise ValueError(f"arrangement: must be 'side_by_side' or 'in_line', got "
                             f'{arrangement!r}')
        self.path = LawnmowerPath((float(get('path_start_x')), float(get('path_start_y'))),
                                  float(get('path_heading')), float(get('leg_length')),
                                  int(get('legs')), float(get('turn_radius')),
                                  get('first_turn'))
        self.core = LeaderCore(self.path, LeaderParams(
            lateral_offset=offsets[index][0], along_offset=offsets[index][1],
            speed=float(get('speed')), lookahead=float(get('lookahead')),
            coordination_gain=float(get('coordination_gain')),
            speed_max=float(get('speed_max')), address=index))
        self.partner = LeaderCore(self.path, LeaderParams(
            lateral_offset=offsets[1 - index][0], along_offset=offsets[1 - index][1]))
        self.partner_seen = False
        self.pose: Optional[np.ndarray] = None
        self.relayed_odour = math.nan
        self.reference_pub = self.create_publisher(SpeedHeadingReference, 'reference',
                                                   RELIABLE_QOS)
        self.tx_pub = self.create_publisher(AcousticFrame, 'modem/tx', RELIABLE_QOS)
        self.share_pub = self.create_publisher(FormationShare, '/formation/share', SHARE_QOS)
        self.create_subscription(Odometry, 'navigation/odom', self._on_odom, RELIABLE_QOS)
        self.create_subscription(FormationShare, '/formation/share', self._on_share, SHARE_QOS)
        self.create_subscription(AcousticFrame, 'modem/rx', self._on_rx, RELIABLE_QOS)
        self.create_timer(float(get('control_period')), self._on_timer)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_odom(self, msg: Odometry) -> None:
        p = msg.pose.pose
        self.pose = np.array([p.position.x, p.position.y, yaw_of(p.orientation)])

    def _on_share(self, msg: FormationShare) -> None:
        if msg.robot_id != self.partner_id or not msg.has_position:
            return
        self.partner.s = self.path.project((msg.position.x, msg.position.y), self.partner.s)
        self.partner_seen = True

    def _on_rx(self, msg: AcousticFrame) -> None:
        if msg.kind != AcousticFrame.KIND_RANGE_REQUEST:
            return
        try:   # both leaders listen to every request (24.1)
            request = decode_request(bytes(msg.payload))
        except PayloadError:
            return
        if request.max_filtered_odour is not None:
            self.relayed_odour = request.max_filtered_odour

    def _on_timer(self) -> None:
        if self.pose is None:
            return
        t = self._now()
        partner = self.partner.coordination_state if self.partner_seen else None
        speed, heading = self.core.step(self.pose[:2], partner)
        reference = SpeedHeadingReference()
        reference.header.stamp = seconds_stamp(t)
        reference.header.frame_id = 'map'
        reference.speed, reference.heading, reference.depth = float(speed), float(heading), 0.0
        self.reference_pub.publish(reference)
        arm = AcousticFrame()   # arms the transponder reply with the compass heading (11.2.3)
        arm.header.stamp = seconds_stamp(t)
        arm.source_id = self.robot_id
        arm.kind = AcousticFrame.KIND_RANGE_REPLY
        arm.payload = list(self.core.reply_payload(float(self.pose[2])))
        self.tx_pub.publish(arm)
        share = FormationShare()
        share.header.stamp = seconds_stamp(t)
        share.header.frame_id = 'map'
        share.robot_id = self.robot_id
        share.max_filtered_odour = math.nan
        share.has_position = True
        share.position.x, share.position.y = float(self.pose[0]), float(self.pose[1])
        share.heading = float(self.pose[2])
        share.relayed_odour = float(self.relayed_odour)
        self.share_pub.publish(share)


def main(args=None) -> None:
    """Run the leader node."""
    run_node(LeaderNode, args)


if __name__ == '__main__':
    main()

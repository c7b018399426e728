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
    ``/formation/share`` (plume_msgs/FormationShare, reliable 20): own position and heading;
    ``/diagnostics``: status ``<robot>/leader``, inputs accepted and rejected by reason (the
    controller checks the values and that a share comes from the partner, the node the
    stamps). Every callback is guarded: an exception is logged and counted, never raised.
"""

from __future__ import annotations


from typing import Optional

from formation_control.core.checks import message_stamp_problem
from nav_msgs.msg import Odometry
from plume_common.angles import yaw_from_quaternion
from plume_common.diagnostics import Diagnostics, guarded, reject_task
from plume_common.node_main import run_node
from plume_common.qos import reliable, RELIABLE_QOS
from plume_common.stamps import seconds, to_time_msg
from plume_msgs.msg import AcousticFrame, FormationShare, SpeedHeadingReference
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node

from range_follower.controllers import LeaderController
from range_follower.leader import LEADER_PARAMETERS

SHARE_QOS = reliable(20)   # /formation/share, as the tracers'
#: s, a stamped navigation fix, share or frame older than this is stale
STAMP_EXPIRY = 10.0


class LeaderNode(Node):
    """One lawnmower leader."""

    def __init__(self, **kwargs) -> None:
        super().__init__('leader', **kwargs)
        for name, (default, unit, text) in LEADER_PARAMETERS.items():
            self.declare_parameter(name, default,
                                   ParameterDescriptor(description=f'{text} [{unit}]'))
        values = {name: self.get_parameter(name).value for name in LEADER_PARAMETERS}
        self.controller = LeaderController(values,
                                           self.get_namespace().strip('/').split('/')[-1])
        self.robot_id = self.controller.robot_id
        self.core, self.path = self.controller.core, self.controller.core.path
        self.reference_pub = self.create_publisher(SpeedHeadingReference, 'reference',
                                                   RELIABLE_QOS)
        self.tx_pub = self.create_publisher(AcousticFrame, 'modem/tx', RELIABLE_QOS)
        self.share_pub = self.create_publisher(FormationShare, '/formation/share', SHARE_QOS)
        self.rejects = rejects = self.controller.rejects
        for msg_type, topic, callback, qos in (
                (Odometry, 'navigation/odom', self._on_odom, RELIABLE_QOS),
                (FormationShare, '/formation/share', self._on_share, SHARE_QOS),
                (AcousticFrame, 'modem/rx', self._on_rx, RELIABLE_QOS)):
            self.create_subscription(msg_type, topic, guarded(
                self, rejects, callback, callback.__name__.lstrip('_')), qos)
        self.create_timer(self.controller.period, guarded(self, rejects, self._on_timer, 'timer'))
        self.diagnostics = Diagnostics(self, f'{self.robot_id}/leader', self.robot_id)
        self.diagnostics.add(reject_task(rejects))

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _fresh(self, msg) -> Optional[float]:
        """Return the reception time if the stamp is usable (0 = unstamped), else count."""
        now = self._now()
        problem = message_stamp_problem(seconds(msg.header.stamp), now, STAMP_EXPIRY)
        if problem:
            self.rejects.reject(problem)
            return None
        return now

    def _on_odom(self, msg: Odometry) -> None:
        t = self._fresh(msg)
        if t is None:
            return
        p = msg.pose.pose
        self.controller.on_navigation((p.position.x, p.position.y, p.position.z),
                                      yaw_from_quaternion(p.orientation),
                                      msg.twist.twist.linear.x, t)

    def _on_share(self, msg: FormationShare) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.controller.on_share({'robot_id': msg.robot_id, 'has_position': msg.has_position,
                                      'position': (msg.position.x, msg.position.y,
                                                   msg.position.z)}, t)

    def _on_rx(self, msg: AcousticFrame) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.controller.on_modem_rx(msg.kind, msg.source_id, bytes(msg.payload), t)

    def _on_timer(self) -> None:
        t = self._now()
        command = self.controller.step(t)
        if not command:
            return
        reference = SpeedHeadingReference()
        reference.header.stamp = to_time_msg(t)
        reference.header.frame_id = 'map'
        reference.speed, reference.heading, reference.depth = command['reference']
        self.reference_pub.publish(reference)
        arm = AcousticFrame()   # arms the transponder reply with the compass heading (11.2.3)
        arm.header.stamp = to_time_msg(t)
        arm.source_id = self.robot_id
        arm.destination_id, arm.kind, payload = command['modem_tx']
        arm.payload = list(payload)
        self.tx_pub.publish(arm)
        share_values = command['share']
        share = FormationShare()
        share.header.stamp = to_time_msg(t)
        share.header.frame_id = 'map'
        share.robot_id = share_values['robot_id']
        share.max_filtered_odour = share_values['max_filtered_odour']
        share.has_position = True
        share.position.x, share.position.y, share.position.z = share_values['position']
        share.heading = share_values['heading']
        share.relayed_odour = share_values['relayed_odour']
        self.share_pub.publish(share)


def main(args=None) -> None:
    """Run the leader node."""
    run_node(LeaderNode, args)


if __name__ == '__main__':
    main()

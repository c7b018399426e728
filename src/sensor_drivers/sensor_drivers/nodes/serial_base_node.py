"""Robot base driver over serial (hardware only; in simulation the world is the base).

``platform: khepera``: subscribes ``cmd_vel`` (geometry_msgs/TwistStamped), writes BASE_SPEED
frames (wheel speeds, (17.12-17.13) commands turned into left/right), reads BASE_ENCODERS frames
and publishes ``wheel_encoders`` (plume_msgs/WheelEncoders, the odometry input of (17.1)).
``platform: medusa``: subscribes ``reference`` (plume_msgs/SpeedHeadingReference), writes
``$REF`` lines to the vehicle's inner loops, reads ``$NAV`` lines and publishes
``navigation/odom`` (nav_msgs/Odometry, map frame). A command older than ``command_timeout``
s (node clock) is replaced by a stop. Protocols: ``sensor_drivers.core.base`` and PROTOCOLS.md.

Input checks: a command with a non-finite or implausible field
(``sensor_drivers.core.base.twist_problem`` / ``reference_problem``), or a non-zero stamp
further than 1 s in the future or older than ``command_timeout``, is dropped and counted by
reason (``rejected_<reason>`` on ``/diagnostics``); the last good command stays in force until
it times out. No callback lets an exception escape.
"""

from __future__ import annotations

from typing import Any, List, Optional
import math

from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from plume_common import frames
from plume_common.angles import quaternion_from_yaw
from plume_common.guards import message_stamp_problem
from plume_common.odometry import DeadReckoning
from plume_common.qos import LATCHED_QOS, reliable
from plume_msgs.msg import SpeedHeadingReference, WheelEncoders
from plume_sim.conversions import transform_msg
from tf2_msgs.msg import TFMessage

from sensor_drivers.core.base import (DifferentialDriveBase, MedusaBase, reference_problem,
                                      twist_problem)
from sensor_drivers.nodes.common import (run_node, RELIABLE_QOS, SENSOR_QOS, sec_to_stamp,
                                         SerialDriverNode, stamp_to_sec)


class SerialBaseNode(SerialDriverNode):
    """Serial base driver.

    Parameters: ``platform`` (khepera/medusa), ``axle_length`` (m), ``ticks_per_metre``,
    ``max_wheel_speed`` (m/s), ``command_period`` (s), ``command_timeout`` (s).
    """

    sensor_key = 'base'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('base_driver', **kwargs)

    def configure(self) -> None:
        """Read the base parameters (declared from SERIAL_DEVICE_PARAMETERS)."""
        self.platform = self.get_parameter('platform').value
        if self.platform not in ('khepera', 'medusa'):
            raise ValueError(f"base_driver: parameter platform must be 'khepera' or 'medusa', "
                             f'got {self.platform!r}')
        self.command = None
        self.command_time = -math.inf
        self.seq = 0
        if self.platform == 'khepera':
            self.base = DifferentialDriveBase(
                *(float(self.get_parameter(n).value) for n in (
                    'axle_length', 'ticks_per_metre', 'max_wheel_speed')))
            self.encoder_pub = self.create_publisher(WheelEncoders, 'wheel_encoders',
                                                     SENSOR_QOS)
            self.create_subscription(TwistStamped, 'cmd_vel', self.guarded(self._on_twist),
                                     RELIABLE_QOS)
            # REP 105 on hardware: the base's own odometry frame, by dead reckoning
            self.odometry = DeadReckoning(float(self.get_parameter('axle_length').value))
        else:
            self.base = MedusaBase()
            self.odom_pub = self.create_publisher(Odometry, 'navigation/odom', RELIABLE_QOS)
            self.create_subscription(SpeedHeadingReference, 'reference',
                                     self.guarded(self._on_reference), RELIABLE_QOS)
        # /tf: <robot>/odom -> <robot>/base_link; /tf_static: the sensor frames on the body,
        # and for MEDUSA (navigation in map) map -> <robot>/odom as the identity. A Khepera's
        # odom sits wherever it started: placing it in map is an external tracker's job.
        self.tf_pub = self.create_publisher(TFMessage, '/tf', reliable(100))
        self.tf_static_pub = self.create_publisher(TFMessage, '/tf_static', LATCHED_QOS)
        self.tf_static_pub.publish(TFMessage(transforms=[
            transform_msg(parent, child, xyz, q, sec_to_stamp(self.now()))
            for parent, child, xyz, q in frames.static_transforms(
                self.robot_id, odom_in_map=self.platform != 'khepera')]))
        self._parser = self.base
        self.command_timeout = float(self.get_parameter('command_timeout').value)
        self.create_timer(float(self.get_parameter('command_period').value),
                          self.guarded(self._command))

    def _stamp_problem(self, msg: Any, now: float) -> Optional[str]:
        # a zero stamp is unstamped: judged by its arrival time
        return message_stamp_problem(stamp_to_sec(msg.header.stamp), now, future_tolerance=1.0,
                                     expiry=self.command_timeout)

    def _publish_tf(self, stamp, xyz, yaw: float) -> None:
        self.tf_pub.publish(TFMessage(transforms=[transform_msg(
            frames.odom(self.robot_id), frames.base_link(self.robot_id), xyz,
            quaternion_from_yaw(float(yaw)), stamp)]))

    def _on_twist(self, msg: TwistStamped) -> None:
        now = self.now()
        twist = msg.twist
        command = (twist.linear.x, twist.angular.z)
        if self.rejects.check(twist_problem(*command) or self._stamp_problem(msg, now)):
            self.command, self.command_time = (float(command[0]), float(command[1])), now

    def _on_reference(self, msg: SpeedHeadingReference) -> None:
        now = self.now()
        command = (msg.speed, msg.heading, msg.depth)
        if self.rejects.check(reference_problem(*command) or self._stamp_problem(msg, now)):
            self.command, self.command_time = tuple(float(c) for c in command), now

    def _command(self) -> None:
        age = self.now() - self.command_time
        fresh = -1.0 <= age <= self.command_timeout   # a clock reset is not freshness
        self.seq = (self.seq + 1) % 256
        if self.platform == 'khepera':
            v, omega = self.command if (fresh and self.command) else (0.0, 0.0)
            self.send(self.base.speed_frame(self.seq, v, omega))
        elif self.command is not None:
            speed, heading, depth = self.command
            self.send(self.base.reference_line(speed if fresh else 0.0, heading, depth))

    def on_bytes(self, data: bytes, t: float) -> None:
        """Publish encoder increments or navigation states, stamped at receipt ``t``."""
        stamp = sec_to_stamp(t)
        for item in self.base.feed(data):
            if self.platform == 'khepera':
                msg = WheelEncoders()
                msg.header.stamp, msg.header.frame_id = stamp, f'{self.robot_id}/base_link'
                msg.left_increment, msg.right_increment = item.left, item.right
                msg.interval = item.interval
                msg.left_ticks, msg.right_ticks = item.left_ticks, item.right_ticks
                self.encoder_pub.publish(msg)
                x, y, yaw = self.odometry.update(item.left, item.right)
                self._publish_tf(stamp, (x, y, 0.0), yaw)
            else:
                odom = Odometry()
                odom.header.stamp, odom.header.frame_id = stamp, 'map'
                odom.child_frame_id = f'{self.robot_id}/base_link'
                odom.pose.pose.position.x, odom.pose.pose.position.y = item.x, item.y
                odom.pose.pose.position.z = -item.depth
                q = odom.pose.pose.orientation
                q.x, q.y, q.z, q.w = quaternion_from_yaw(item.yaw)
                odom.twist.twist.linear.x, odom.twist.twist.linear.y = item.u, item.v
                odom.twist.twist.angular.z = item.r
                self.odom_pub.publish(odom)
                self._publish_tf(stamp, (item.x, item.y, -item.depth), item.yaw)
            self.record_received(t)


def main(args: Optional[List[str]] = None) -> None:
    """Run the driver."""
    run_node(SerialBaseNode, args)


if __name__ == '__main__':
    main()

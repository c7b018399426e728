"""ROS 2 node of the acoustic range-based follower (thesis Part III, 24.3, 26).

Thin wrapper around :class:`range_follower.core.follower.FollowerCore`; per robot, relative
names (the launcher pushes the namespace):

Subscribes
    ``modem/range`` (plume_msgs/AcousticRange, reliable 10): completed ranging exchanges with
    the decoded piggybacked heading / s_cw / s_v;
    ``modem/rx`` (plume_msgs/AcousticFrame, reliable 10): a KIND_RANGE_REPLY heard without a
    matching ``modem/range`` (e.g. a driver that only forwards raw frames) still feeds the
    heading filter;
    ``navigation/odom`` (nav_msgs/Odometry, reliable 10): own heading (compass/AHRS) and surge
    speed;
    ``salinity`` (plume_msgs/SalinityReading, sensor data) or ``odour``
    (plume_msgs/OdourReading, sensor data): the odour relayed in every request (24.1).
Publishes
    ``reference`` (plume_msgs/SpeedHeadingReference, reliable 10) for the MEDUSA inner loops;
    ``modem/tx`` (plume_msgs/AcousticFrame, reliable 10): one KIND_RANGE_REQUEST per TDMA slot;
    ``follower/status`` (plume_msgs/FollowerStatus, reliable 10) every control cycle.

Every :class:`~range_follower.core.follower.FollowerParams` field is a parameter of the same
name (see ``PARAMETER_DOCS``), plus ``robot_id``, ``control_period`` (s), ``odour_source``
(``salinity`` | ``odour`` | ``none``) and ``salinity_bound`` (S_max of 24.1, ppt).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Dict, Optional

from nav_msgs.msg import Odometry
from plume_msgs.msg import (AcousticFrame, AcousticRange, FollowerStatus, OdourReading,
                            SalinityReading, SpeedHeadingReference)
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)

from range_follower.core.follower import FollowerCore, FollowerParams, PARAMETER_DOCS
from sensor_drivers.nodes.common import run_node

RELIABLE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)

NODE_PARAMETER_DOCS: Dict[str, tuple] = {
    'robot_id': ('-', "this vehicle's id (source_id of the requests); '' = namespace"),
    'control_period': ('s', 'period of the control loop, TDMA polling and status'),
    'odour_source': ('-', "'salinity' (freshness S_max - S, 24.1), 'odour' or 'none'"),
    'salinity_bound': ('ppt', 'S_max of (24.1)'),
}
NODE_DEFAULTS: Dict[str, Any] = {'robot_id': '', 'control_period': 0.1,
                                 'odour_source': 'salinity', 'salinity_bound': 50.0}


def stamp_seconds(stamp) -> float:
    """Return a builtin_interfaces/Time as seconds."""
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def seconds_stamp(t: float):
    """Return seconds as a builtin_interfaces/Time."""
    from builtin_interfaces.msg import Time
    sec = math.floor(t)
    return Time(sec=int(sec), nanosec=int(round((t - sec) * 1e9)) % 1000000000)


def yaw_of(q) -> float:
    """Return the yaw (rad) of a geometry_msgs/Quaternion."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def declare_dataclass_parameters(node: Node, cls: type, docs: Dict[str, tuple]
                                 ) -> Dict[str, Any]:
    """Declare one typed parameter per dataclass field; return the values read back."""
    values = {}
    for f in dataclasses.fields(cls):
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        if isinstance(default, tuple):
            default = list(default)
        unit, text = docs.get(f.name, ('-', ''))
        node.declare_parameter(f.name, default,
                               ParameterDescriptor(description=f'{text} [{unit}]'))
        value = node.get_parameter(f.name).value
        values[f.name] = tuple(value) if isinstance(default, list) else value
    return values


class FollowerNode(Node):
    """The follower vehicle's controller."""

    def __init__(self, **kwargs) -> None:
        super().__init__('follower', **kwargs)
        values = declare_dataclass_parameters(self, FollowerParams, PARAMETER_DOCS)
        for name, default in NODE_DEFAULTS.items():
            unit, text = NODE_PARAMETER_DOCS[name]
            self.declare_parameter(name, default,
                                   ParameterDescriptor(description=f'{text} [{unit}]'))
        self.robot_id = self.get_parameter('robot_id').value or \
            self.get_namespace().strip('/').split('/')[-1] or 'follower'
        self.control_period = float(self.get_parameter('control_period').value)
        if not self.control_period > 0.0:
            raise ValueError('control_period: must be > 0 s')
        self.odour_source = self.get_parameter('odour_source').value
        if self.odour_source not in ('salinity', 'odour', 'none'):
            raise ValueError("odour_source: must be 'salinity', 'odour' or 'none', got "
                             f'{self.odour_source!r}')
        self.salinity_bound = float(self.get_parameter('salinity_bound').value)
        self.core = FollowerCore(FollowerParams.from_dict(values))   # ValueError names field
        self.own_heading: Optional[float] = None
        self.own_speed: Optional[float] = None
        self._last_range_t: Dict[str, float] = {}
        self.reference_pub = self.create_publisher(SpeedHeadingReference, 'reference',
                                                   RELIABLE_QOS)
        self.tx_pub = self.create_publisher(AcousticFrame, 'modem/tx', RELIABLE_QOS)
        self.status_pub = self.create_publisher(FollowerStatus, 'follower/status', RELIABLE_QOS)
        self.create_subscription(AcousticRange, 'modem/range', self._on_range, RELIABLE_QOS)
        self.create_subscription(AcousticFrame, 'modem/rx', self._on_rx, RELIABLE_QOS)
        self.create_subscription(Odometry, 'navigation/odom', self._on_odom, RELIABLE_QOS)
        if self.odour_source == 'salinity':
            self.create_subscription(SalinityReading, 'salinity', self._on_salinity,
                                     qos_profile_sensor_data)
        elif self.odour_source == 'odour':
            self.create_subscription(OdourReading, 'odour', self._on_odour,
                                     qos_profile_sensor_data)
        self.create_timer(self.control_period, self._on_timer)
        self.get_logger().info(
            f'follower {self.robot_id}: leaders {self.core.params.leader_ids}, formation '
            f'{self.core.params.formation}, heading from {self.core.params.heading_source}')

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # ---------------------------------------------------------------- inputs
    def _on_range(self, msg: AcousticRange) -> None:
        if msg.responder_id not in self.core.params.leader_ids:
            self.get_logger().warn(f'range from unknown responder {msg.responder_id!r}',
                                   throttle_duration_sec=10.0)
            return
        t = stamp_seconds(msg.header.stamp) or self._now()
        self._last_range_t[msg.responder_id] = t
        self.core.on_range(
            msg.responder_id, float(msg.range), t,
            heading=float(msg.responder_heading) if msg.has_heading else None,
            crosswind_scale=float(msg.crosswind_scale) if msg.has_crosswind_scale else None,
            vertical_scale=float(msg.vertical_scale) if msg.has_vertical_scale else None)

    def _on_rx(self, msg: AcousticFrame) -> None:
        if (msg.kind != AcousticFrame.KIND_RANGE_REPLY
                or msg.source_id not in self.core.params.leader_ids):
            return
        t = stamp_seconds(msg.header.stamp) or self._now()
        if abs(t - self._last_range_t.get(msg.source_id, -math.inf)) < 1.0:
            return   # already absorbed through modem/range
        self.core.on_reply_payload(msg.source_id, bytes(msg.payload), t)

    def _on_odom(self, msg: Odometry) -> None:
        self.own_heading = yaw_of(msg.pose.pose.orientation)
        self.own_speed = float(msg.twist.twist.linear.x)    # child frame: surge

    def _on_salinity(self, msg: SalinityReading) -> None:
        if math.isfinite(msg.salinity):
            # (24.1) freshness c = S_max - S
            self.core.on_odour(self.salinity_bound - float(msg.salinity),
                               stamp_seconds(msg.header.stamp) or self._now())

    def _on_odour(self, msg: OdourReading) -> None:
        if math.isfinite(msg.value):
            self.core.on_odour(float(msg.value), stamp_seconds(msg.header.stamp) or self._now())

    # ---------------------------------------------------------------- loop
    def _on_timer(self) -> None:
        t = self._now()
        request = self.core.poll_request(t)
        if request is not None:
            frame = AcousticFrame()
            frame.header.stamp = seconds_stamp(t)
            frame.header.frame_id = f'{self.robot_id}/base_link'
            frame.source_id, frame.destination_id = self.robot_id, request[0]
            frame.kind = AcousticFrame.KIND_RANGE_REQUEST
            frame.payload = list(request[1])
            self.tx_pub.publish(frame)
        try:
            command = self.core.step(t, own_heading=self.own_heading, own_speed=self.own_speed)
        except ValueError as exc:   # range_rates heading needs navigation/odom first
            self.get_logger().warn(str(exc), throttle_duration_sec=5.0)
            return
        reference = SpeedHeadingReference()
        reference.header.stamp = seconds_stamp(t)
        reference.header.frame_id = 'map'
        reference.speed, reference.heading = float(command.speed), float(command.heading)
        reference.depth = float(command.depth)
        self.reference_pub.publish(reference)
        self.status_pub.publish(self._status_message(t))
        if self.core.status()['crosswind_scale_bound_violated']:
            self.get_logger().warn(
                f's_cw = {self.core.crosswind_scale:.2f} violates (24.16) for d = '
                f'{self.core.params.desired_range} m, D = {self.core.params.depth} m: the '
                'desired range is unreachable (enable scale_adjustment, 26.1)',
                throttle_duration_sec=10.0)

    def _status_message(self, t: float) -> FollowerStatus:
        status = self.core.status()
        msg = FollowerStatus()
        msg.header.stamp = seconds_stamp(t)
        msg.robot_id = self.robot_id
        for name in ('common_mode_error', 'differential_mode_error', 'range_a', 'range_b',
                     'range_rate_a', 'range_rate_b', 'desired_range', 'formation_heading',
                     'commanded_speed', 'commanded_heading', 'commanded_depth',
                     'max_filtered_odour'):
            setattr(msg, name, float(status[name]))
        for name in ('outliers_rejected', 'ranges_received', 'replies_missing'):
            setattr(msg, name, int(status[name]))
        return msg


def main(args=None) -> None:
    """Run the follower node."""
    run_node(FollowerNode, args)


if __name__ == '__main__':
    main()

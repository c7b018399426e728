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

Diagnostics: ``/diagnostics`` status ``<robot>/follower``, the inputs accepted and rejected
by reason (:class:`~range_follower.controllers.FollowerController` checks the values, the
node the stamps: not in the future beyond 1 s, not older than :data:`STAMP_EXPIRY`). Every
callback is guarded: an exception is logged and counted, never raised into the executor.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Dict, Optional

from nav_msgs.msg import Odometry
from plume_msgs.msg import (AcousticFrame, AcousticRange, FollowerStatus, OdourReading,
                            SalinityReading, SpeedHeadingReference)
from formation_control.core.checks import message_stamp_problem
from plume_common.angles import yaw_from_quaternion
from plume_common.diagnostics import Diagnostics, guarded, reject_task
from plume_common.node_main import run_node
from plume_common.qos import RELIABLE_QOS
from plume_common.stamps import seconds, to_time_msg
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data

from range_follower.controllers import FollowerController
from range_follower.core.follower import (FollowerParams, NODE_DEFAULTS, NODE_PARAMETER_DOCS,
                                          PARAMETER_DOCS)

#: s, a stamped input older than this is stale (acoustic exchanges take seconds, not tens)
STAMP_EXPIRY = 10.0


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
        values.update({name: self.get_parameter(name).value for name in NODE_DEFAULTS})
        self.controller = FollowerController(
            values, self.get_namespace().strip('/').split('/')[-1])   # ValueError names field
        self.core = self.controller.core
        self.robot_id = self.controller.robot_id
        self.control_period = self.controller.period
        self.odour_source = self.controller.odour_source
        self.salinity_bound = self.controller.salinity_bound
        self.reference_pub = self.create_publisher(SpeedHeadingReference, 'reference',
                                                   RELIABLE_QOS)
        self.tx_pub = self.create_publisher(AcousticFrame, 'modem/tx', RELIABLE_QOS)
        self.status_pub = self.create_publisher(FollowerStatus, 'follower/status', RELIABLE_QOS)
        self.rejects = rejects = self.controller.rejects
        subscribe = self._subscribe
        subscribe(AcousticRange, 'modem/range', self._on_range, RELIABLE_QOS)
        subscribe(AcousticFrame, 'modem/rx', self._on_rx, RELIABLE_QOS)
        subscribe(Odometry, 'navigation/odom', self._on_odom, RELIABLE_QOS)
        if self.odour_source == 'salinity':
            subscribe(SalinityReading, 'salinity', self._on_salinity, qos_profile_sensor_data)
        elif self.odour_source == 'odour':
            subscribe(OdourReading, 'odour', self._on_odour, qos_profile_sensor_data)
        self.create_timer(self.control_period, guarded(self, rejects, self._on_timer, 'timer'))
        self.diagnostics = Diagnostics(self, f'{self.robot_id}/follower', self.robot_id)
        self.diagnostics.add(reject_task(rejects))
        self.get_logger().info(
            f'follower {self.robot_id}: leaders {self.core.params.leader_ids}, formation '
            f'{self.core.params.formation}, heading from {self.core.params.heading_source}')

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _subscribe(self, msg_type, topic: str, callback, qos) -> None:
        """Subscribe with ``callback`` guarded (exceptions logged and counted, never raised)."""
        self.create_subscription(msg_type, topic, guarded(self, self.rejects, callback,
                                                          callback.__name__.lstrip('_')), qos)

    def _time(self, msg) -> Optional[float]:
        """Return the message's time: its stamp, the reception time if unstamped (0).

        None (counted) when the stamp is in the future beyond 1 s, older than
        :data:`STAMP_EXPIRY` or not finite.
        """
        stamp, now = seconds(msg.header.stamp), self._now()
        problem = message_stamp_problem(stamp, now, STAMP_EXPIRY)
        if problem:
            self.rejects.reject(problem)
            return None
        return stamp or now

    # ---------------------------------------------------------------- inputs
    def _on_range(self, msg: AcousticRange) -> None:
        t = self._time(msg)
        if t is None:
            return
        known = self.controller.on_range(
            msg.responder_id, float(msg.range), t,
            heading=float(msg.responder_heading) if msg.has_heading else None,
            crosswind_scale=float(msg.crosswind_scale) if msg.has_crosswind_scale else None,
            vertical_scale=float(msg.vertical_scale) if msg.has_vertical_scale else None)
        if not known:
            self.get_logger().warn(f'range from unknown responder {msg.responder_id!r}',
                                   throttle_duration_sec=10.0)

    def _on_rx(self, msg: AcousticFrame) -> None:
        t = self._time(msg)
        if t is not None:
            self.controller.on_modem_rx(msg.kind, msg.source_id, bytes(msg.payload), t)

    def _on_odom(self, msg: Odometry) -> None:
        if self._time(msg) is None:
            return
        p = msg.pose.pose.position
        self.controller.on_navigation((p.x, p.y, p.z),
                                      yaw_from_quaternion(msg.pose.pose.orientation),
                                      float(msg.twist.twist.linear.x), self._now())

    def _on_salinity(self, msg: SalinityReading) -> None:
        t = self._time(msg)
        if t is not None:
            self.controller.on_salinity(float(msg.salinity), t)

    def _on_odour(self, msg: OdourReading) -> None:
        t = self._time(msg)
        if t is not None:
            self.controller.on_odour(float(msg.value), t)

    # ---------------------------------------------------------------- loop
    def _on_timer(self) -> None:
        t = self._now()
        command = self.controller.step(t)
        if 'modem_tx' in command:
            frame = AcousticFrame()
            frame.header.stamp = to_time_msg(t)
            frame.header.frame_id = f'{self.robot_id}/base_link'
            frame.source_id = self.robot_id
            frame.destination_id, frame.kind, payload = command['modem_tx']
            frame.payload = list(payload)
            self.tx_pub.publish(frame)
        if 'error' in command:   # range_rates heading needs navigation/odom first
            self.get_logger().warn(command['error'], throttle_duration_sec=5.0)
            return
        reference = SpeedHeadingReference()
        reference.header.stamp = to_time_msg(t)
        reference.header.frame_id = 'map'
        reference.speed, reference.heading, reference.depth = command['reference']
        self.reference_pub.publish(reference)
        self.status_pub.publish(self._status_message(t))
        if command['status']['crosswind_scale_bound_violated']:
            self.get_logger().warn(
                f's_cw = {self.core.crosswind_scale:.2f} violates (24.16) for d = '
                f'{self.core.params.desired_range} m, D = {self.core.params.depth} m: the '
                'desired range is unreachable (enable scale_adjustment, 26.1)',
                throttle_duration_sec=10.0)

    def _status_message(self, t: float) -> FollowerStatus:
        status = self.core.status()
        msg = FollowerStatus()
        msg.header.stamp = to_time_msg(t)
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

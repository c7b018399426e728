"""ROS 2 node of the formation plume tracer: topics and parameters in, TracerCore, commands out.

Thin wrapper around :class:`formation_control.core.TracerCore` (all science is there). Per
robot (under its namespace, relative names):

Subscribes
    ``wind`` (WindReading), ``odour`` (OdourReading) or ``salinity`` (SalinityReading, marine),
    ``range_bearing`` (RangeBearingArray), ``wheel_encoders`` (WheelEncoders), ``compass``
    (CompassHeading), ``gps/fix`` (NavSatFix) and ``navigation/odom`` (Odometry; marine
    position / flyer altitude), ``modem/rx`` (AcousticFrame; follower odour relayed in ranging
    requests, 24.1), ``/formation/share`` (FormationShare).
Publishes
    ``cmd_vel`` (TwistStamped; Kheperas and the flyer) or ``reference``
    (SpeedHeadingReference; marine leaders), ``tracer/status`` (TracerStatus),
    ``/formation/share``. The command is stamped with the control time every tick: the
    world's lockstep paces on it.
Service
    ``tracer/set_mode`` (plume_msgs/srv/SetMode): switch finding / tracing / windless /
    stopped / parked online.
Diagnostics
    ``/diagnostics`` status ``<robot>/tracer``: the inputs accepted and rejected by reason
    (:class:`~formation_control.controller.TracerController` checks every message: finite,
    in range, consistent lengths, stamps neither in the future nor expired, shares only
    from the formation's robots). Every callback is guarded: an exception is logged and
    counted (``exception_<callback>``), never raised into the executor.
"""

from __future__ import annotations

import dataclasses
from typing import List, Optional

from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from plume_msgs.msg import (AcousticFrame, CompassHeading, FormationShare, OdourReading,
                            RangeBearingArray, SalinityReading, SpeedHeadingReference,
                            TracerStatus, WheelEncoders, WindReading)
from plume_common.angles import yaw_from_quaternion
from plume_common.diagnostics import Diagnostics, guarded, reject_task
from plume_common.node_main import run_node
from plume_common.qos import reliable, RELIABLE_QOS
from plume_common.stamps import seconds
from plume_msgs.srv import SetMode
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import NavSatFix

from formation_control.config import NODE_PARAMETERS, params_from_mapping
from formation_control.controller import TracerController
from formation_control.core import TracerParams
from formation_control.core.checks import SENSOR_EXPIRY
from formation_control.messages import share_from_msg, share_to_msg, status_to_msg

#: Parameters that size filters or select the structure: changing them needs a restart.
STRUCTURAL = {'axle_length', 'max_filter_samples', 'max_filter_window', 'marine_leader',
              'initial_mode', 'robot_id', 'formation_file', 'finding_formation_file',
              'control_period', 'odour_input', 'gps_origin_latitude', 'gps_origin_longitude',
              # read once by the core at start-up
              'current_direction', 'current_speed', 'upwind_scale', 'windless_heading',
              # the mission supervisor and its search formation are built at start-up
              'supervisor', 'finding_arrangement'}


class TracerNode(Node):
    """One robot's formation plume tracer (thesis Part IV, 24.2)."""

    def __init__(self, **kwargs) -> None:
        super().__init__('tracer', **kwargs)
        defaults = {f.name: f.default for f in dataclasses.fields(TracerParams)}
        for name, value in defaults.items():
            self.declare_parameter(name, value, ParameterDescriptor(
                description=f'TracerParams.{name} (see formation_control README)'))
        for name, (value, description) in NODE_PARAMETERS.items():
            self.declare_parameter(name, value, ParameterDescriptor(description=description))
        values = {name: self.get_parameter(name).value
                  for name in list(defaults) + list(NODE_PARAMETERS)}
        namespace_id = self.get_namespace().strip('/').split('/')[-1]
        self.controller = TracerController(values, namespace_id,
                                           where=self.get_fully_qualified_name())
        self.core = self.controller.core
        self.robot_id = robot_id = self.controller.robot_id
        self.odour_input = self.controller.odour_input
        params, formation = self.core.params, self.core.formation
        extras = self.controller.extras

        share_qos = reliable(20)   # /formation/share
        sensor = qos_profile_sensor_data
        self.rejects = self.controller.rejects
        subscribe = self._subscribe
        subscribe(WindReading, 'wind', self._on_wind, sensor)
        if self.odour_input == 'odour':
            subscribe(OdourReading, 'odour', self._on_odour, sensor)
        else:
            subscribe(SalinityReading, 'salinity', self._on_salinity, sensor)
        subscribe(RangeBearingArray, 'range_bearing', self._on_ranges, sensor)
        subscribe(WheelEncoders, 'wheel_encoders', self._on_wheels, sensor)
        subscribe(CompassHeading, 'compass', self._on_compass, sensor)
        subscribe(NavSatFix, 'gps/fix', self._on_fix, sensor)
        subscribe(Odometry, 'navigation/odom', self._on_odom, RELIABLE_QOS)
        subscribe(AcousticFrame, 'modem/rx', self._on_modem, RELIABLE_QOS)
        subscribe(FormationShare, '/formation/share', self._on_share, share_qos)
        self.marine = params.marine_leader
        if self.marine:
            self.reference_pub = self.create_publisher(SpeedHeadingReference, 'reference',
                                                       RELIABLE_QOS)
            # Arms the modem's transponder reply with this leader's heading (11.2.3) and s_cw
            # (26.1), as the leaders of Part V do; the follower needs the heading to follow.
            self.modem_pub = self.create_publisher(AcousticFrame, 'modem/tx', RELIABLE_QOS)
        else:
            self.cmd_pub = self.create_publisher(TwistStamped, 'cmd_vel', RELIABLE_QOS)
        self.status_pub = self.create_publisher(TracerStatus, 'tracer/status', RELIABLE_QOS)
        self.share_pub = self.create_publisher(FormationShare, '/formation/share', share_qos)
        self.create_service(SetMode, 'tracer/set_mode', self._on_set_mode)
        self.add_on_set_parameters_callback(self._on_parameters)
        self.timer = self.create_timer(float(extras['control_period']),
                                       guarded(self, self.rejects, self._on_timer, 'timer'))
        self.diagnostics = Diagnostics(self, f'{robot_id}/tracer', robot_id)
        self.diagnostics.add(reject_task(self.rejects))
        self.get_logger().info(
            f'tracer {robot_id}: formation {formation.name} ({len(formation.robot_ids)} '
            f'robots), mode {params.initial_mode}, marine={params.marine_leader}')

    # ---------------------------------------------------------------- helpers
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _subscribe(self, msg_type, topic: str, callback, qos) -> None:
        """Subscribe with ``callback`` guarded (exceptions logged and counted, never raised)."""
        name = callback.__name__.lstrip('_')
        self.create_subscription(msg_type, topic, guarded(self, self.rejects, callback, name),
                                 qos)

    def _fresh(self, msg, expiry: Optional[float] = SENSOR_EXPIRY) -> Optional[float]:
        """Return the reception time if the message's stamp is usable (else count, None)."""
        now = self._now()
        return now if self.controller.stamp_ok(seconds(msg.header.stamp), now, expiry) else None

    # ---------------------------------------------------------------- callbacks
    def _on_wind(self, msg: WindReading) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.controller.on_wind(msg, t)

    def _on_odour(self, msg: OdourReading) -> None:
        t = self._fresh(msg)
        if t is not None:
            ready = msg.baseline_ready or msg.technology == OdourReading.TECHNOLOGY_SIMULATED
            self.controller.on_odour(msg.value, ready, t)

    def _on_salinity(self, msg: SalinityReading) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.controller.on_salinity(msg.salinity, t)

    def _on_ranges(self, msg: RangeBearingArray) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.controller.on_ranges(msg.measurements, t)

    def _on_wheels(self, msg: WheelEncoders) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.controller.on_wheels(msg.left_increment, msg.right_increment, t)

    def _on_compass(self, msg: CompassHeading) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.controller.on_compass(msg.heading, t)

    def _on_fix(self, msg: NavSatFix) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.controller.on_fix(msg.latitude, msg.longitude, t)

    def _on_odom(self, msg: Odometry) -> None:
        t = self._fresh(msg)
        if t is not None:
            p = msg.pose.pose.position
            self.controller.on_navigation((p.x, p.y, p.z),
                                          yaw_from_quaternion(msg.pose.pose.orientation),
                                          msg.twist.twist.linear.x, t)

    def _on_modem(self, msg: AcousticFrame) -> None:
        t = self._fresh(msg)
        if t is None:
            return
        problem = self.controller.on_modem_rx(msg.kind, msg.source_id, bytes(msg.payload), t)
        if problem:
            self.get_logger().warning(f'modem/rx: bad ranging request ({problem})',
                                      throttle_duration_sec=5.0)

    def _on_share(self, msg: FormationShare) -> None:
        t = self._fresh(msg, self.core.params.share_expiry)
        if t is not None:
            self.controller.on_share(share_from_msg(msg), t)

    def _on_set_mode(self, request: SetMode.Request, response: SetMode.Response
                     ) -> SetMode.Response:
        response.success, response.message = self.controller.set_mode(int(request.mode))
        self.get_logger().info(f'set_mode {request.mode}: {response.message}')
        return response

    def _on_parameters(self, parameters: List) -> SetParametersResult:
        changed = {}
        for p in parameters:
            if p.name == 'use_sim_time':
                continue
            if p.name in STRUCTURAL:
                return SetParametersResult(successful=False,
                                           reason=f'{p.name}: needs a node restart')
            changed[p.name] = p.value
        if not changed:
            return SetParametersResult(successful=True)
        values = dataclasses.asdict(self.core.params)
        values.update(changed)
        try:
            new_params, _ = params_from_mapping(values, where='parameters')
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.core.params = new_params
        return SetParametersResult(successful=True)

    def _on_timer(self) -> None:
        command = self.controller.step(self._now())
        stamp = self.get_clock().now().to_msg()
        if 'reference' in command:
            ref = SpeedHeadingReference()
            ref.header.stamp = stamp
            ref.header.frame_id = 'map'
            ref.speed, ref.heading, ref.depth = command['reference']
            self.reference_pub.publish(ref)
        if 'modem_tx' in command:
            arm = AcousticFrame()
            arm.header.stamp = stamp
            arm.source_id = self.core.robot_id
            arm.destination_id, arm.kind, payload = command['modem_tx']
            arm.payload = list(payload)
            self.modem_pub.publish(arm)
        if 'twist' in command:
            twist = TwistStamped()
            twist.header.stamp = stamp
            twist.header.frame_id = f'{self.robot_id}/base_link'
            twist.twist.linear.x, twist.twist.angular.z, twist.twist.linear.z = command['twist']
            self.cmd_pub.publish(twist)
        self.share_pub.publish(share_to_msg(command['share'], stamp))
        self.status_pub.publish(status_to_msg(command['status'], stamp,
                                              f'{self.robot_id}/base_link'))


def main(args: Optional[List[str]] = None) -> None:
    """Run the tracer node (standard Jazzy main)."""
    run_node(TracerNode, args)


if __name__ == '__main__':
    main()

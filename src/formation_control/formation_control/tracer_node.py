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
    ``cmd_vel`` (Twist; Kheperas and the flyer) or ``reference`` (SpeedHeadingReference;
    marine leaders), ``tracer/status`` (TracerStatus), ``/formation/share``.
Service
    ``tracer/set_mode`` (plume_msgs/srv/SetMode): switch finding / tracing / windless /
    stopped / parked online.
"""

from __future__ import annotations

import dataclasses
import math
from typing import List, Optional

from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from plume_msgs.msg import (AcousticFrame, CompassHeading, FormationShare, OdourReading,
                            RangeBearingArray, SalinityReading, SpeedHeadingReference,
                            TracerStatus, WheelEncoders, WindReading)
from plume_msgs.srv import SetMode
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.qos import QoSProfile, qos_profile_sensor_data, ReliabilityPolicy
from sensor_msgs.msg import NavSatFix

from formation_control.config import load_formation, NODE_PARAMETERS, params_from_mapping
from formation_control.core import NeighbourMeasurement, TracerCore, TracerParams
from sensor_drivers.nodes.common import run_node

EARTH_RADIUS = 6378137.0  # m, WGS-84 equatorial radius (local tangent plane)

#: Parameters that size filters or select the structure: changing them needs a restart.
STRUCTURAL = {'axle_length', 'max_filter_samples', 'max_filter_window', 'marine_leader',
              'initial_mode', 'robot_id', 'formation_file', 'finding_formation_file',
              'control_period', 'odour_input', 'gps_origin_latitude', 'gps_origin_longitude'}


def _stamp_seconds(stamp) -> float:
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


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
        params, extras = params_from_mapping(values, where=self.get_fully_qualified_name())
        robot_id = extras['robot_id'] or self.get_namespace().strip('/').split('/')[-1]
        if not robot_id:
            raise ValueError('robot_id: empty and the node has no namespace to take it from')
        formation = load_formation(extras['formation_file'])
        finding = (load_formation(extras['finding_formation_file'])
                   if extras['finding_formation_file'] else None)
        if finding is not None and robot_id not in finding.robot_ids:
            finding = None
        self.robot_id = robot_id
        self.core = TracerCore(params, robot_id, formation, finding)
        self.odour_input = extras['odour_input']
        if self.odour_input not in ('odour', 'salinity'):
            raise ValueError(f"odour_input: must be 'odour' or 'salinity', got "
                             f'{self.odour_input!r}')
        self.origin = (self.get_parameter('gps_origin_latitude').value,
                       self.get_parameter('gps_origin_longitude').value)

        reliable10 = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        share_qos = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE)
        sensor = qos_profile_sensor_data
        self.create_subscription(WindReading, 'wind', self._on_wind, sensor)
        if self.odour_input == 'odour':
            self.create_subscription(OdourReading, 'odour', self._on_odour, sensor)
        else:
            self.create_subscription(SalinityReading, 'salinity', self._on_salinity, sensor)
        self.create_subscription(RangeBearingArray, 'range_bearing', self._on_ranges, sensor)
        self.create_subscription(WheelEncoders, 'wheel_encoders', self._on_wheels, sensor)
        self.create_subscription(CompassHeading, 'compass', self._on_compass, sensor)
        self.create_subscription(NavSatFix, 'gps/fix', self._on_fix, sensor)
        self.create_subscription(Odometry, 'navigation/odom', self._on_odom, reliable10)
        self.create_subscription(AcousticFrame, 'modem/rx', self._on_modem, reliable10)
        self.create_subscription(FormationShare, '/formation/share', self._on_share, share_qos)
        self.marine = params.marine_leader
        self._heading = math.nan
        if self.marine:
            self.reference_pub = self.create_publisher(SpeedHeadingReference, 'reference',
                                                       reliable10)
            # Arms the modem's transponder reply with this leader's heading (11.2.3) and s_cw
            # (26.1), as the leaders of Part V do; the follower needs the heading to follow.
            self.modem_pub = self.create_publisher(AcousticFrame, 'modem/tx', reliable10)
            leaders = [r for r in formation.robot_ids if r != formation.follower_id]
            self.reply_address = leaders.index(robot_id) if robot_id in leaders else 0
        else:
            self.cmd_pub = self.create_publisher(Twist, 'cmd_vel', reliable10)
        self.status_pub = self.create_publisher(TracerStatus, 'tracer/status', reliable10)
        self.share_pub = self.create_publisher(FormationShare, '/formation/share', share_qos)
        self.create_service(SetMode, 'tracer/set_mode', self._on_set_mode)
        self.add_on_set_parameters_callback(self._on_parameters)
        self.timer = self.create_timer(float(extras['control_period']), self._on_timer)
        self.get_logger().info(
            f'tracer {robot_id}: formation {formation.name} ({len(formation.robot_ids)} '
            f'robots), mode {params.initial_mode}, marine={params.marine_leader}')

    # ---------------------------------------------------------------- helpers
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # ---------------------------------------------------------------- callbacks
    def _on_wind(self, msg: WindReading) -> None:
        self.core.add_wind(msg.direction, msg.speed, self._now(), msg.direction_variance)

    def _on_odour(self, msg: OdourReading) -> None:
        if msg.baseline_ready or msg.technology == OdourReading.TECHNOLOGY_SIMULATED:
            self.core.add_odour(msg.value, self._now())

    def _on_salinity(self, msg: SalinityReading) -> None:
        self.core.add_salinity(msg.salinity, self._now())

    def _on_ranges(self, msg: RangeBearingArray) -> None:
        t = self._now()
        for m in msg.measurements:
            self.core.add_range(NeighbourMeasurement(m.neighbour_id, m.range, m.bearing,
                                                     m.elevation, t))

    def _on_wheels(self, msg: WheelEncoders) -> None:
        self.core.add_odometry(msg.left_increment, msg.right_increment, self._now())

    def _on_compass(self, msg: CompassHeading) -> None:
        self._heading = msg.heading
        self.core.add_pose(heading=msg.heading)

    def _on_fix(self, msg: NavSatFix) -> None:
        if not (math.isfinite(msg.latitude) and math.isfinite(msg.longitude)):
            return
        lat0, lon0 = self.origin
        y = math.radians(msg.latitude - lat0) * EARTH_RADIUS
        x = math.radians(msg.longitude - lon0) * EARTH_RADIUS * math.cos(math.radians(lat0))
        self.core.add_pose(position=(x, y))

    def _on_odom(self, msg: Odometry) -> None:
        p = msg.pose.pose.position
        q = msg.pose.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        if self.marine:
            self._heading = yaw
            self.core.add_pose(position=(p.x, p.y), heading=yaw)
        self.core.add_pose(altitude=p.z)

    def _on_modem(self, msg: AcousticFrame) -> None:
        if msg.kind != AcousticFrame.KIND_RANGE_REQUEST or not self.core.formation.follower_id:
            return
        try:
            from sensor_drivers.core.acoustic_payload import decode_request, PayloadError
        except ImportError:  # follower package absent: nothing to relay
            return
        try:
            request = decode_request(bytes(msg.payload))
        except PayloadError as exc:
            self.get_logger().warning(f'modem/rx: bad ranging request ({exc})',
                                      throttle_duration_sec=5.0)
            return
        if request.max_filtered_odour is not None:
            self.core.add_follower_odour(request.max_filtered_odour, self._now())

    def _on_share(self, msg: FormationShare) -> None:
        if msg.robot_id == self.robot_id:
            return
        self.core.add_share({
            'robot_id': msg.robot_id,
            'max_filtered_odour': msg.max_filtered_odour,
            'neighbour_ids': list(msg.neighbour_ids),
            'neighbour_ranges': list(msg.neighbour_ranges),
            'has_position': msg.has_position,
            'position': (msg.position.x, msg.position.y, msg.position.z),
            'heading': msg.heading,
            'crosswind_scale': msg.crosswind_scale,
            'relayed_odour': msg.relayed_odour,
        }, self._now())

    def _on_set_mode(self, request: SetMode.Request, response: SetMode.Response
                     ) -> SetMode.Response:
        response.success, response.message = self.core.set_mode(int(request.mode))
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
        t = self._now()
        out = self.core.step(t)
        stamp = self.get_clock().now().to_msg()
        if self.marine:
            ref = SpeedHeadingReference()
            ref.header.stamp = stamp
            ref.header.frame_id = 'map'
            ref.speed = float(out.speed) if math.isfinite(out.speed) else 0.0
            ref.heading = float(out.heading) if math.isfinite(out.heading) else 0.0
            ref.depth = 0.0
            self.reference_pub.publish(ref)
            if math.isfinite(self._heading):
                from sensor_drivers.core.acoustic_payload import encode_reply
                arm = AcousticFrame()
                arm.header.stamp = stamp
                arm.source_id = self.core.robot_id
                arm.kind = AcousticFrame.KIND_RANGE_REPLY
                scale = min(max(float(self.core.crosswind_scale), 0.0), 4.0)
                arm.payload = list(encode_reply(self.reply_address, self._heading, scale))
                self.modem_pub.publish(arm)
        else:
            twist = Twist()
            twist.linear.x = float(out.linear_velocity)
            twist.linear.z = float(out.vertical_velocity)
            twist.angular.z = float(out.angular_velocity)
            self.cmd_pub.publish(twist)
        self.share_pub.publish(self._share_msg(out.share, stamp))
        self.status_pub.publish(self._status_msg(out.status, stamp))

    def _share_msg(self, share: dict, stamp) -> FormationShare:
        msg = FormationShare()
        msg.header.stamp = stamp
        msg.header.frame_id = 'map' if share['has_position'] else ''
        msg.robot_id = share['robot_id']
        msg.max_filtered_odour = float(share['max_filtered_odour'])
        msg.neighbour_ids = list(share['neighbour_ids'])
        msg.neighbour_ranges = [float(r) for r in share['neighbour_ranges']]
        msg.has_position = bool(share['has_position'])
        msg.position.x, msg.position.y, msg.position.z = (float(v) for v in share['position'])
        msg.heading = float(share['heading'])
        msg.crosswind_scale = float(share['crosswind_scale'])
        msg.relayed_odour = float(share['relayed_odour'])
        return msg

    def _status_msg(self, status: dict, stamp) -> TracerStatus:
        msg = TracerStatus()
        msg.header.stamp = stamp
        msg.header.frame_id = f'{self.robot_id}/base_link'
        for key, value in status.items():
            if key == 'active_neighbours':
                msg.active_neighbours = list(value)
            elif key in ('robot_id',):
                msg.robot_id = str(value)
            elif key == 'mode':
                msg.mode = int(value)
            elif key == 'source_declared':
                msg.source_declared = bool(value)
            else:
                setattr(msg, key, float(value))
        return msg


def main(args: Optional[List[str]] = None) -> None:
    """Run the tracer node (standard Jazzy main)."""
    run_node(TracerNode, args)


if __name__ == '__main__':
    main()

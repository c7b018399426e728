"""Message builders of the world node: World state -> ROS messages (no node, no I/O).

Each builder reads a :class:`plume_sim.core.world.World` (or plain values) and returns the
message the world node publishes; topic names and QoS are the node's
(:mod:`plume_sim.world_node`, docs/CONTRACTS.md). The sim sensor drivers' tests build their
truth inputs with the same functions. Every stamp is world (sim) time; use
:func:`to_time_msg` / :func:`from_time_msg` to convert.
"""

from __future__ import annotations

import array
import math
from typing import Dict, List, Sequence, Tuple

import numpy as np
from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import Point, TransformStamped, Vector3Stamped
from nav_msgs.msg import Odometry
# shared helpers under the names this module has always used
from plume_common import frames
from plume_common.angles import quaternion_from_yaw as yaw_quaternion
from plume_common.stamps import seconds as from_time_msg, to_time_msg
from plume_msgs.msg import (AcousticFrame, FilamentArray, LineOfSight, OdourConcentration,
                            SalinityReading, WheelEncoders, WorldInfo)
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from plume_sim.core.world import World


def odometry_msg(world: World, name: str, stamp: TimeMsg) -> Odometry:
    """Build the ground-truth Odometry of robot ``name`` (pose in map, twist in base_link)."""
    pose = world.pose(name)
    body = world.body_velocity(name)
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = 'map'
    msg.child_frame_id = f'{name}/base_link'
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = \
        float(pose[0]), float(pose[1]), float(pose[2])
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = yaw_quaternion(float(pose[3]))
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = \
        float(body[0]), float(body[1]), float(body[2])
    msg.twist.twist.angular.z = float(body[3])
    return msg


def transform_msg(parent: str, child: str, xyz, quaternion, stamp: TimeMsg) -> TransformStamped:
    """Build one TransformStamped ``parent -> child`` (translation m, quaternion xyzw)."""
    out = TransformStamped()
    out.header.stamp, out.header.frame_id, out.child_frame_id = stamp, parent, child
    t = out.transform.translation
    t.x, t.y, t.z = (float(v) for v in xyz)
    r = out.transform.rotation
    r.x, r.y, r.z, r.w = (float(v) for v in quaternion)
    return out


def tf_static_msg(world: World, stamp: TimeMsg) -> TFMessage:
    """Build ``/tf_static``: per robot ``map -> <robot>/odom`` and the sensor frames.

    ``map -> <robot>/odom`` is the identity (in simulation the odometry frame is the map); the
    sensor frames hang on ``<robot>/base_link`` (:mod:`plume_common.frames`, the odour sensor
    raised by its platform's height).
    """
    return TFMessage(transforms=[
        transform_msg(parent, child, xyz, q, stamp)
        for name in world.robot_names
        for parent, child, xyz, q in frames.static_transforms(
            name, world.odour_sensor_heights.get(name, 0.0))])


def tf_msg(world: World, stamp: TimeMsg) -> TFMessage:
    """Build ``/tf``: every robot's true pose as ``<robot>/odom -> <robot>/base_link``."""
    out = TFMessage()
    for name in world.robot_names:
        pose = world.pose(name)
        out.transforms.append(transform_msg(frames.odom(name), frames.base_link(name),
                                            pose[:3], yaw_quaternion(float(pose[3])), stamp))
    return out


def float64_array(values: np.ndarray) -> array.array:
    """Return ``values`` as ``array.array('d')``, what rclpy stores float64[] fields as."""
    out = array.array('d')
    out.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return out


def salinity_msg(robot: str, salinity: float, z: float, stamp: TimeMsg) -> SalinityReading:
    """Build the noise-free salinity truth at a vehicle (ppt; depth = -z, positive down)."""
    msg = SalinityReading()
    msg.header.stamp = stamp
    msg.header.frame_id = f'{robot}/salinity_probe'
    msg.robot_id = robot
    msg.salinity = salinity
    msg.salinity_variance = 0.0
    msg.depth = max(-z, 0.0)
    msg.temperature = 24.0          # degC, the Fluent set-up of 25.1
    msg.conductivity = math.nan
    return msg


def odour_truth_msgs(world: World, names: List[str], stamp: TimeMsg
                     ) -> List[OdourConcentration]:
    """Build the noise-free odour at each named robot's odour sensor (one message each).

    The concentration is ``World.odour_concentration`` ((7.17) with a filament plume) at
    ``World.odour_sensor_point`` (the robot's pose raised by its ``odour_sensor_height``).
    """
    values = world.odour_concentration(names)
    out = []
    for name, value in zip(names, values):
        msg = OdourConcentration()
        msg.header.stamp = stamp
        msg.header.frame_id = 'map'
        msg.robot_id = name
        point = world.odour_sensor_point(name)
        msg.sensor_position = Point(x=float(point[0]), y=float(point[1]), z=float(point[2]))
        msg.concentration = float(value)
        out.append(msg)
    return out


def line_of_sight_msg(world: World, observer: str, stamp: TimeMsg) -> LineOfSight:
    """Build ``World.line_of_sight`` from ``observer`` to every other robot."""
    msg = LineOfSight()
    msg.header.stamp = stamp
    msg.header.frame_id = 'map'
    msg.observer_id = observer
    msg.robot_ids = [n for n in world.robot_names if n != observer]
    msg.visible = [bool(world.line_of_sight(observer, n)) for n in msg.robot_ids]
    return msg


def filament_msg(world: World, stamp: TimeMsg) -> FilamentArray:
    """Build the FilamentArray snapshot of the plume."""
    pos, width = world.filaments()
    info = world.info
    msg = FilamentArray()
    msg.header.stamp = stamp
    msg.header.frame_id = 'map'
    msg.molecules_per_filament = float(info['molecules_per_filament'])
    msg.concentration_scale = float(info['concentration_scale'])
    msg.x = float64_array(pos[:, 0])
    msg.y = float64_array(pos[:, 1])
    msg.z = float64_array(pos[:, 2])
    msg.width = float64_array(width)
    return msg


def world_info_msg(world: World, scenario: str, stamp: TimeMsg) -> WorldInfo:
    """Build the latched WorldInfo."""
    info = world.info
    msg = WorldInfo()
    msg.header.stamp = stamp
    msg.header.frame_id = 'map'
    msg.scenario = scenario
    msg.seed = int(world.seed) & 0xFFFFFFFF
    msg.arena_min = Point(x=info['arena_min'][0], y=info['arena_min'][1], z=info['arena_min'][2])
    msg.arena_max = Point(x=info['arena_max'][0], y=info['arena_max'][1], z=info['arena_max'][2])
    sp = info['source_position']
    msg.source_position = Point(x=sp[0], y=sp[1], z=sp[2])
    msg.source_radius = float(info['source_radius'])
    mf = info['mean_flow']
    msg.mean_flow.x, msg.mean_flow.y, msg.mean_flow.z = (float(v) for v in mf)
    msg.robot_ids = list(world.robot_names)
    msg.time_step = float(world.dt)
    return msg


def marker_msg(world: World, stamp: TimeMsg, max_points: int = 1500,
               edges: Sequence[Sequence[str]] = ()) -> MarkerArray:
    """Build plume (filament points), source, arena box, robot and formation-edge markers.

    ``edges``: robot-name pairs of the formation graph, drawn between the robots' true
    positions (namespace ``formation``); every marker is in ``map``.
    """
    markers = MarkerArray()
    pos, _ = world.filaments()
    if pos.shape[0] > max_points:
        pos = pos[np.linspace(0, pos.shape[0] - 1, max_points).astype(int)]
    plume = Marker()
    plume.header.stamp, plume.header.frame_id = stamp, 'map'
    plume.ns, plume.id, plume.type, plume.action = 'filaments', 0, Marker.POINTS, Marker.ADD
    plume.scale.x = plume.scale.y = 0.03
    plume.color.r, plume.color.g, plume.color.b, plume.color.a = 0.6, 0.2, 0.8, 0.8
    plume.pose.orientation.w = 1.0
    plume.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in pos]
    markers.markers.append(plume)
    source = Marker()
    source.header.stamp, source.header.frame_id = stamp, 'map'
    source.ns, source.id, source.type, source.action = 'source', 0, Marker.SPHERE, Marker.ADD
    sp = world.source_position
    source.pose.position = Point(x=float(sp[0]), y=float(sp[1]), z=float(sp[2]))
    source.pose.orientation.w = 1.0
    source.scale.x = source.scale.y = source.scale.z = max(2 * world.source_radius, 0.05)
    source.color.r, source.color.a = 1.0, 1.0
    markers.markers.append(source)
    arena = Marker()
    arena.header.stamp, arena.header.frame_id = stamp, 'map'
    arena.ns, arena.id, arena.type, arena.action = 'arena', 0, Marker.LINE_LIST, Marker.ADD
    arena.pose.orientation.w = 1.0
    arena.scale.x = 0.02 if float(np.max(world.arena[1] - world.arena[0])) < 50 else 0.3
    arena.color.r = arena.color.g = arena.color.b = 0.8
    arena.color.a = 1.0
    lo, hi = world.arena
    corners = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    for i, a in enumerate(corners):
        for b in corners[i + 1:]:
            if sum(u != v for u, v in zip(a, b)) == 1:          # the 12 box edges
                arena.points += [Point(x=float(a[0]), y=float(a[1]), z=float(a[2])),
                                 Point(x=float(b[0]), y=float(b[1]), z=float(b[2]))]
    markers.markers.append(arena)
    for i, name in enumerate(world.robot_names):
        vehicle = world.vehicles[name]
        m = Marker()
        m.header.stamp, m.header.frame_id = stamp, 'map'
        m.ns, m.id, m.type, m.action = 'robots', i, Marker.CYLINDER, Marker.ADD
        p = vehicle.pose()
        m.pose.position = Point(x=float(p[0]), y=float(p[1]),
                                z=float(p[2] + vehicle.height / 2))
        q = m.pose.orientation
        q.x, q.y, q.z, q.w = yaw_quaternion(float(p[3]))
        m.scale.x = m.scale.y = 2 * vehicle.radius
        m.scale.z = vehicle.height
        m.color.g, m.color.b, m.color.a = 0.7, 1.0, 1.0
        markers.markers.append(m)
    known = [e for e in edges if all(end in world.vehicles for end in e)]
    if known:
        graph = Marker()
        graph.header.stamp, graph.header.frame_id = stamp, 'map'
        graph.ns, graph.id, graph.type, graph.action = 'formation', 0, Marker.LINE_LIST, \
            Marker.ADD
        graph.pose.orientation.w = 1.0
        graph.scale.x = 0.01 if float(np.max(world.arena[1] - world.arena[0])) < 50 else 0.2
        graph.color.r, graph.color.g, graph.color.a = 1.0, 0.8, 1.0
        for a, b in known:
            for end in (a, b):
                p = world.vehicles[end].pose()
                graph.points.append(Point(x=float(p[0]), y=float(p[1]), z=float(p[2])))
        markers.markers.append(graph)
    return markers


def flow_msg(flow: Sequence[float], stamp: TimeMsg) -> Vector3Stamped:
    """Build the local flow truth (m/s, map frame, the direction it blows to)."""
    msg = Vector3Stamped()
    msg.header.stamp, msg.header.frame_id = stamp, 'map'
    msg.vector.x, msg.vector.y, msg.vector.z = (float(v) for v in flow)
    return msg


def wheel_encoders_msg(robot: str, increments: Tuple[float, float], interval: float,
                       stamp: TimeMsg) -> WheelEncoders:
    """Build the wheel increments (m, left and right) over the last ``interval`` s."""
    msg = WheelEncoders()
    msg.header.stamp = stamp
    msg.header.frame_id = f'{robot}/base_link'
    msg.left_increment, msg.right_increment = float(increments[0]), float(increments[1])
    msg.interval = float(interval)
    return msg


def acoustic_frame_msg(frame: Dict) -> AcousticFrame:
    """Build the ``world/acoustic_rx`` message of a frame ``World.acoustic`` delivered."""
    msg = AcousticFrame()
    msg.header.stamp = to_time_msg(frame['receive_stamp'])
    msg.header.frame_id = f"{frame['receiver_id']}/modem"     # the receiving modem
    msg.source_id = frame['source_id']
    msg.destination_id = frame['destination_id']
    msg.kind = int(frame['kind'])
    msg.payload = list(frame['payload'])
    msg.send_stamp = to_time_msg(frame['send_stamp'])
    msg.receive_stamp = to_time_msg(frame['receive_stamp'])
    return msg


def acoustic_frame_dict(msg: AcousticFrame) -> Dict:
    """Return the ``World.acoustic.send`` frame of a ``world/acoustic_tx`` message."""
    return {'source_id': msg.source_id, 'destination_id': msg.destination_id,
            'kind': int(msg.kind), 'payload': bytes(msg.payload)}


__all__ = ['acoustic_frame_dict', 'acoustic_frame_msg', 'filament_msg', 'float64_array',
           'flow_msg', 'from_time_msg', 'line_of_sight_msg', 'marker_msg', 'odometry_msg',
           'odour_truth_msgs', 'salinity_msg', 'tf_msg', 'tf_static_msg', 'to_time_msg',
           'transform_msg',
           'wheel_encoders_msg', 'world_info_msg', 'yaw_quaternion']

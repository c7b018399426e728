"""World node: the thin ROS 2 shell around :class:`plume_sim.core.world.World`.

It owns ``/clock`` and advances the world in fixed steps (32 ms default) at a configurable
real-time factor, driven by a steady (wall) timer so that it never depends on the clock it
publishes. Real-time factor 0 runs as fast as the slowest controller allows (lockstep,
:class:`plume_sim.core.lockstep.LockstepGate`: with the controllers' periods known the world
steps only once every controller has published its last tick's output, so commands act from
the next step as in the headless runner).

Per robot it subscribes to ``<robot>/cmd_vel`` (geometry_msgs/Twist; Kheperas, flyer,
unicycle) and ``<robot>/reference`` (plume_msgs/SpeedHeadingReference; MEDUSA, unicycle), and
publishes ``<robot>/ground_truth/odom`` (nav_msgs/Odometry), ``<robot>/wheel_encoders``
(Kheperas and the flyer), ``<robot>/navigation/odom`` (MEDUSA and unicycle),
``<robot>/ground_truth/flow`` (geometry_msgs/Vector3Stamped, local wind/current in the map
frame, direction it blows to), ``<robot>/ground_truth/line_of_sight``
(plume_msgs/LineOfSight: ``World.line_of_sight`` to every other robot, the one occlusion
model), all at ``odometry_period`` from the same world state, ``<robot>/ground_truth/odour``
(plume_msgs/OdourConcentration: ``World.odour_concentration``, (7.17) at the robot's odour
sensor) after every world step, and, in marine scenarios, ``<robot>/ground_truth/salinity``
(plume_msgs/SalinityReading, noise-free). World-wide it publishes ``world/filaments``,
``world/markers`` (low rate) and the latched ``world/info``, and carries ``world/acoustic_tx``
frames through the acoustic medium to ``world/acoustic_rx``. Every stamp is world (sim) time.
Topic names and QoS follow docs/CONTRACTS.md. The mission's world events (``events:``, see
:mod:`plume_sim.core.events`: silence, radio and acoustic loss, outages, scripted flow) are
applied at the first step that starts at or after their time; ``world/info`` keeps the
mission's initial description.
"""

from __future__ import annotations

import array
import math
import pathlib
import time
from typing import Dict, List, Optional

import numpy as np
import rclpy
from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import Point, Twist, Vector3Stamped
from nav_msgs.msg import Odometry
# shared helpers under the names this module has always used
from plume_common.angles import quaternion_from_yaw as yaw_quaternion
from plume_common.qos import LATCHED_QOS as LATCHED, reliable
from plume_common.stamps import seconds as from_time_msg, to_time_msg
from plume_msgs.msg import (AcousticFrame, FilamentArray, FollowerStatus, LineOfSight,
                            OdourConcentration, SalinityReading, SpeedHeadingReference,
                            TracerStatus, WheelEncoders, WorldInfo)
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock as ClockMsg
from visualization_msgs.msg import Marker, MarkerArray

from plume_sim.core.events import apply_world_event, EventSchedule, world_events
from plume_sim.core.lockstep import LockstepGate
from plume_sim.core.world import World
from plume_sim.node_parameters import WORLD_NODE_PARAMETERS

TWIST_PLATFORMS = ('khepera3', 'khepera4', 'flyer', 'unicycle')
MAX_SYNC_LEAD = 5.0          # s, cap of the adaptive lockstep lead
REFERENCE_PLATFORMS = ('medusa', 'unicycle')
WHEELED_PLATFORMS = ('khepera3', 'khepera4', 'flyer')
MARINE_PLATFORMS = ('medusa', 'unicycle')
#: platforms with a navigation solution on ``navigation/odom`` (GPS/compass on the ASVs and
#: the AUV's navigation; the flyer's position on its traversing system, which gives its height)
NAVIGATION_PLATFORMS = MARINE_PLATFORMS + ('flyer',)


def parse_robot_spec(spec: str) -> dict:
    """Parse ``'name platform x y z yaw'`` (the ``robots`` parameter) into a robot entry.

    Raises
    ------
    ValueError
        naming the parameter entry when it is malformed.
    """
    parts = spec.split()
    if len(parts) != 6:
        raise ValueError(f"robots: entry {spec!r} must be 'name platform x y z yaw'")
    try:
        x, y, z, yaw = (float(v) for v in parts[2:])
    except ValueError:
        raise ValueError(f'robots: entry {spec!r} has a non-numeric pose') from None
    return {'name': parts[0], 'platform': parts[1],
            'start': {'x': x, 'y': y, 'z': z, 'yaw': yaw}}


def load_mission(path: str) -> dict:
    """Read a mission YAML (``mission:`` root or bare) and return the mission dict."""
    import yaml
    p = pathlib.Path(path)
    if not p.exists():
        raise ValueError(f'mission_file: {path} does not exist')
    with open(p) as f:
        data = yaml.safe_load(f) or {}
    mission = data.get('mission', data) if isinstance(data, dict) else None
    if not isinstance(mission, dict):
        raise ValueError(f'mission_file {path}: expected a mapping with a mission key')
    if not isinstance(mission.get('robots', []), list):
        raise ValueError(f'mission_file {path}: mission.robots must be a list')
    return mission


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


def marker_msg(world: World, stamp: TimeMsg, max_points: int = 1500) -> MarkerArray:
    """Build plume (filament points), source, arena box and robot markers for RViz/Foxglove."""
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
    return markers


class Schedule:
    """Fire at a sim-time period on the first step at or after each due time."""

    def __init__(self, period: float, start: float = 0.0) -> None:
        self.period = float(period)
        self.next = float(start)

    def due(self, t: float) -> bool:
        """Return True (and schedule the next time) if the period elapsed at ``t``."""
        if self.period <= 0 or t + 1e-9 < self.next:
            return False
        while self.next <= t + 1e-9:
            self.next += self.period
        return True


class WorldNode(Node):
    """ROS 2 node that owns the sim clock and the world (see the module docstring)."""

    def __init__(self, **kwargs) -> None:
        super().__init__('world', **kwargs)
        for name, default in WORLD_NODE_PARAMETERS.items():    # plume_sim.node_parameters
            self.declare_parameter(name, default)
        g = self.get_parameter
        mission_file = g('mission_file').value
        robots: List[dict] = []
        world_block: dict = {'scenario': g('scenario').value}
        seed = int(g('seed').value)
        name = world_block['scenario']
        if mission_file:
            mission = load_mission(mission_file)
            world_block = dict(mission.get('world', {}) or {})
            world_block.setdefault('scenario', g('scenario').value)
            robots = list(mission.get('robots', []))
            name = str(mission.get('name', world_block['scenario']))
            if seed < 0:
                seed = int(mission.get('seed', 1))
        robots += [parse_robot_spec(s) for s in g('robots').value if s.strip()]
        if seed < 0:
            seed = 1
        time_step = float(g('time_step').value)
        if time_step < 0:
            raise ValueError(f'time_step: must be >= 0 s (0 = from the mission), got {time_step}')
        if time_step > 0:
            world_block['time_step'] = time_step
        self.real_time_factor = float(g('real_time_factor').value)
        if self.real_time_factor < 0:
            raise ValueError(f'real_time_factor: must be >= 0, got {self.real_time_factor}')
        for param in ('odometry_period', 'wheel_encoder_period', 'filament_period',
                      'marker_period', 'command_timeout', 'max_wall_per_callback',
                      'sync_lead', 'sync_timeout'):
            if float(g(param).value) < 0:
                raise ValueError(f'{param}: must be >= 0 s, got {g(param).value}')
        self.world = World.from_config(world_block, robots, seed)
        # the mission's timed world events (plume_sim.core.events), applied before each step
        self.events = EventSchedule(world_events(
            mission.get('events') if mission_file else None, self.world))
        self._apply_events()
        self.scenario_name = name
        self.command_timeout = float(g('command_timeout').value)
        self.max_wall = max(float(g('max_wall_per_callback').value), 1e-3)
        # lockstep at real-time factor 0: run at most sync_lead ahead of the slowest commander
        self.sync_lead = float(g('sync_lead').value)
        self.sync_timeout = float(g('sync_timeout').value)
        self._witness_topics: Dict[str, List[str]] = {}
        self._controller_cache: Dict[str, tuple] = {}
        periods = {}
        for entry in g('control_periods').value:
            if not entry.strip():
                continue
            robot, _, value = entry.partition(':')
            try:
                periods[robot.strip()] = float(value)
            except ValueError:
                raise ValueError(f"control_periods: entry {entry!r} must be 'robot:seconds'")
        self.lockstep = LockstepGate(periods, self.sync_lead, max(self.sync_timeout, 1e-3),
                                     dt=self.world.dt, max_lead=MAX_SYNC_LEAD)
        self._last_clock_wall = -math.inf
        dt = self.world.dt
        self._odom_schedule = Schedule(g('odometry_period').value)
        self._wheel_schedule = Schedule(g('wheel_encoder_period').value)
        self._filament_schedule = Schedule(g('filament_period').value)
        self._marker_schedule = Schedule(g('marker_period').value)
        self._last_marker_wall = -math.inf
        self._last_wheel_t: Dict[str, float] = {}
        self._last_command_t: Dict[str, float] = {}
        # publishers
        self.clock_pub = self.create_publisher(ClockMsg, '/clock', reliable(10))
        self.info_pub = self.create_publisher(WorldInfo, 'world/info', LATCHED)
        self.filament_pub = self.create_publisher(FilamentArray, 'world/filaments', reliable(1))
        self.marker_pub = self.create_publisher(MarkerArray, 'world/markers', reliable(1))
        self.acoustic_pub = self.create_publisher(AcousticFrame, 'world/acoustic_rx',
                                                  reliable(50))
        self.create_subscription(AcousticFrame, 'world/acoustic_tx', self._on_acoustic_tx,
                                 reliable(50))
        self.odom_pubs = {}
        self.nav_pubs = {}
        self.wheel_pubs = {}
        self.flow_pubs = {}
        self.salinity_pubs = {}
        self.odour_truth_pubs = {}
        self.sight_pubs = {}
        for robot in self.world.robot_names:
            platform = self.world.vehicles[robot].platform
            self.odom_pubs[robot] = self.create_publisher(
                Odometry, f'{robot}/ground_truth/odom', reliable(10))
            self.flow_pubs[robot] = self.create_publisher(
                Vector3Stamped, f'{robot}/ground_truth/flow', qos_profile_sensor_data)
            self.odour_truth_pubs[robot] = self.create_publisher(
                OdourConcentration, f'{robot}/ground_truth/odour', reliable(10))
            self.sight_pubs[robot] = self.create_publisher(
                LineOfSight, f'{robot}/ground_truth/line_of_sight', reliable(10))
            if self.world.salinity_field is not None:
                self.salinity_pubs[robot] = self.create_publisher(
                    SalinityReading, f'{robot}/ground_truth/salinity', reliable(10))
            if platform in WHEELED_PLATFORMS:
                self.wheel_pubs[robot] = self.create_publisher(
                    WheelEncoders, f'{robot}/wheel_encoders', qos_profile_sensor_data)
                self._last_wheel_t[robot] = 0.0
            if platform in NAVIGATION_PLATFORMS:
                self.nav_pubs[robot] = self.create_publisher(
                    Odometry, f'{robot}/navigation/odom', reliable(10))
            # sim-time witnesses of the robot's controller (stamped messages, for lockstep)
            self.lockstep.add(robot)
            self._witness_topics[robot] = [f'{robot}/tracer/status', f'{robot}/follower/status']
            self.create_subscription(TracerStatus, f'{robot}/tracer/status',
                                     lambda msg, r=robot: self._on_witness(r, msg.header.stamp),
                                     reliable(10))
            self.create_subscription(FollowerStatus, f'{robot}/follower/status',
                                     lambda msg, r=robot: self._on_witness(r, msg.header.stamp),
                                     reliable(10))
            if platform in TWIST_PLATFORMS:
                self.create_subscription(Twist, f'{robot}/cmd_vel',
                                         lambda msg, r=robot: self._on_twist(r, msg),
                                         reliable(10))
            if platform in REFERENCE_PLATFORMS:
                self._witness_topics[robot].append(f'{robot}/reference')
                self.create_subscription(SpeedHeadingReference, f'{robot}/reference',
                                         lambda msg, r=robot: self._on_reference(r, msg),
                                         reliable(10))
        self.info_pub.publish(world_info_msg(self.world, self.scenario_name,
                                             to_time_msg(self.world.t)))
        self._publish_odour_truth()
        self._publish_clock()
        self._publish_outputs(force=True)
        # stepping: a steady-clock timer, independent of use_sim_time and of /clock
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        period = dt / self.real_time_factor if self.real_time_factor > 0 else 0.001
        self._wall0 = time.monotonic()
        self._sim0 = self.world.t
        # Start gate (set by the launcher): hold at t = 0 until /clock has this many
        # subscriptions (every robot node and the recorder are up), or start_timeout passes.
        self.start_clock_subscribers = int(g('start_clock_subscribers').value)
        self.start_timeout = float(g('start_timeout').value)
        self._gate_wall0 = time.monotonic()
        self._started = self.start_clock_subscribers <= 0
        self._behind_logged = 0.0
        self.timer = self.create_timer(min(period, 0.01), self._on_timer, clock=self._steady)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(
            f'world {self.scenario_name!r} ({self.world.scenario}), seed {seed}, '
            f'dt {dt * 1e3:.1f} ms, real-time factor {self.real_time_factor:g}, robots '
            f'{self.world.robot_names}')

    # -- callbacks ---------------------------------------------------------------------
    def _on_set_parameters(self, params) -> SetParametersResult:
        """Allow ``real_time_factor`` (>= 0) to change at run time; the rest is read once."""
        for param in params:
            if param.name == 'use_sim_time':
                continue
            if param.name != 'real_time_factor':
                return SetParametersResult(successful=False,
                                           reason=f'{param.name} is read once at start-up')
            value = param.value
            if not isinstance(value, (int, float)) or value < 0:
                return SetParametersResult(successful=False,
                                           reason='real_time_factor must be a number >= 0')
        for param in params:
            if param.name == 'real_time_factor':
                self.real_time_factor = float(param.value)
                self._wall0, self._sim0 = time.monotonic(), self.world.t
                self.timer.cancel()
                period = self.world.dt / self.real_time_factor if self.real_time_factor > 0 \
                    else 0.001
                self.timer = self.create_timer(min(period, 0.01), self._on_timer,
                                               clock=self._steady)
                self.get_logger().info(f'real-time factor now {self.real_time_factor:g}')
        return SetParametersResult(successful=True)

    def _on_twist(self, robot: str, msg: Twist) -> None:
        try:
            self.world.command_twist(robot, msg.linear.x, msg.angular.z, msg.linear.z)
            self._last_command_t[robot] = self.world.t
        except ValueError as exc:
            self.get_logger().warn(f'{robot}/cmd_vel rejected: {exc}',
                                   throttle_duration_sec=5.0)

    def _on_reference(self, robot: str, msg: SpeedHeadingReference) -> None:
        try:
            self.world.command_reference(robot, msg.speed, msg.heading, msg.depth)
            self._last_command_t[robot] = self.world.t
            self._on_witness(robot, msg.header.stamp)
        except ValueError as exc:
            self.get_logger().warn(f'{robot}/reference rejected: {exc}',
                                   throttle_duration_sec=5.0)

    def _on_witness(self, robot: str, stamp: TimeMsg) -> None:
        """Record the sim time a robot's controller has reached (from a stamped message)."""
        self.lockstep.witness(robot, from_time_msg(stamp))

    def _on_acoustic_tx(self, msg: AcousticFrame) -> None:
        frame = {'source_id': msg.source_id, 'destination_id': msg.destination_id,
                 'kind': int(msg.kind), 'payload': bytes(msg.payload)}
        # The frame left the modem at its send_stamp (the driver's sim time), which may be a
        # few steps behind the world when it is processed; ranges are computed from that
        # stamp, so the medium must use it (bounded to the last second, never the future).
        t_send = self.world.t
        stamp = from_time_msg(msg.send_stamp)
        if stamp > 0.0:
            t_send = min(max(stamp, self.world.t - 1.0), self.world.t)
        try:
            self.world.acoustic.send(frame, t_send)
        except ValueError as exc:
            self.get_logger().warn(f'acoustic frame rejected: {exc}', throttle_duration_sec=5.0)

    def _on_timer(self) -> None:
        start = time.monotonic()
        if not self._started:
            subscribers = self.count_subscribers('/clock')
            waited = start - self._gate_wall0
            if subscribers < self.start_clock_subscribers and waited < self.start_timeout:
                if start - self._last_clock_wall > 0.1:
                    self._publish_clock()          # t = 0, so late nodes see the clock
                return
            if subscribers < self.start_clock_subscribers:
                self.get_logger().warn(f'start gate: {subscribers} of '
                                       f'{self.start_clock_subscribers} /clock subscribers after '
                                       f'{waited:.0f} s; starting anyway')
            self._started = True
            self._wall0, self._sim0 = start, self.world.t
        if self.real_time_factor > 0:
            target = self._sim0 + (start - self._wall0) * self.real_time_factor
            while self.world.t + self.world.dt <= target + 1e-9:
                self.step_once()
                if time.monotonic() - start > self.max_wall:
                    break
            lag = target - self.world.t
            if lag > 1.0 and start - self._behind_logged > 10.0:
                self._behind_logged = start
                self.get_logger().warn(f'world is {lag:.1f} s of sim time behind the '
                                       f'real-time factor {self.real_time_factor:g}')
        else:
            while time.monotonic() - start < self.max_wall:
                if not self._sync_ready():
                    # waiting for a controller: repeat the current time now and then, so a
                    # node that subscribed late to /clock still gets its timers running
                    if start - self._last_clock_wall > 0.1:
                        self._publish_clock()
                    return                 # let the executor deliver the robots' outputs
                self.step_once()

    def _has_controller(self, robot: str) -> bool:
        """Return True if a stamped controller output of ``robot`` has a publisher.

        Graph queries are cached (0.5 s when present, 50 ms when absent, wall time): the gate
        is polled at 1 kHz while waiting and must not burn the CPU the controllers need.
        """
        now = time.monotonic()
        cached = self._controller_cache.get(robot)
        # a present controller is re-checked every 0.5 s, an absent one every 50 ms
        if cached is None or now - cached[0] > (0.5 if cached[1] else 0.05):
            present = any(self.count_publishers(topic) > 0
                          for topic in self._witness_topics[robot])
            if present and not (cached and cached[1]):
                self.get_logger().info(f'lockstep: controller of {robot} found')
            cached = (now, present)
            self._controller_cache[robot] = cached
        return cached[1]

    def _sync_ready(self) -> bool:
        """Lockstep gate at real-time factor 0 (:class:`plume_sim.core.lockstep.LockstepGate`).

        A controller's progress in sim time is read from the stamps of its stamped outputs
        (``tracer/status``, ``follower/status``, ``reference``). With its control period
        known (``control_periods``, set by the launcher from the controller's parameters)
        the world steps from ``t`` only once that controller has published the output of its
        last tick at or before ``t``; otherwise it stays within a learnt lead. A controller
        silent for ``sync_timeout`` wall seconds is not waited for until it publishes again;
        robots without a controller are never waited for.
        """
        if self.sync_lead <= 0:
            return True
        t = self.world.t
        present = {r: self._has_controller(r) for r in self.lockstep.blocking(t)}
        releases = self.lockstep.releases
        ready = self.lockstep.ready(t, time.monotonic(), present)
        if self.lockstep.releases > releases:
            self.get_logger().warn(
                f'lockstep: world at {t:.2f} s, nothing newer from '
                f'{sorted(present)} within {self.sync_timeout:g} s; not waiting for them until '
                f'they publish again ({self.lockstep.releases} releases)',
                throttle_duration_sec=10.0)
        return ready

    # -- stepping and publishing -------------------------------------------------------
    def step_once(self) -> None:
        """Advance the world one step and publish everything that is due."""
        world = self.world
        self._apply_events()
        if self.command_timeout > 0:
            for robot, t_cmd in list(self._last_command_t.items()):
                if world.t - t_cmd > self.command_timeout:
                    self._stop_robot(robot)
                    del self._last_command_t[robot]
        world.step()
        self._publish_odour_truth()
        self._publish_clock()
        self._publish_outputs()

    def _apply_events(self) -> None:
        """Apply the world events due at the current sim time (before the next step)."""
        for event in self.events.due(self.world.t):
            text = apply_world_event(self.world, event)
            self.get_logger().info(f'event mission.events[{event.index}] at '
                                   f'{self.world.t:.3f} s: {text}')

    def _stop_robot(self, robot: str) -> None:
        vehicle = self.world.vehicles[robot]
        if vehicle.platform in TWIST_PLATFORMS:
            vehicle.command_twist(0.0, 0.0, 0.0)
        else:
            vehicle.command_reference(0.0, float(vehicle.yaw), -float(vehicle.z))

    def _publish_odour_truth(self) -> None:
        """Publish every robot's odour truth of the current step.

        Every step and just before the step's ``/clock``, so a sim odour driver whose timer
        fires at this time normally samples the concentration of this very step, as a
        headless runner that queries ``World.odour_concentration`` at its sample times: the
        truth it holds is at most one step (``time_step``) old.
        """
        stamp = to_time_msg(self.world.t)
        for msg in odour_truth_msgs(self.world, list(self.odour_truth_pubs), stamp):
            self.odour_truth_pubs[msg.robot_id].publish(msg)

    def _publish_clock(self) -> None:
        self._last_clock_wall = time.monotonic()
        self.clock_pub.publish(ClockMsg(clock=to_time_msg(self.world.t)))

    def _publish_outputs(self, force: bool = False) -> None:
        world = self.world
        t = world.t
        stamp = to_time_msg(t)
        if self._odom_schedule.due(t) or force:
            names = list(self.odom_pubs)
            points = np.array([world.pose(r)[:3] for r in names]).reshape(-1, 3)
            flows = world.flow(points)
            salinity = world.salinity(points) if self.salinity_pubs else None
            for i, robot in enumerate(names):
                msg = odometry_msg(world, robot, stamp)
                self.odom_pubs[robot].publish(msg)
                if robot in self.nav_pubs:
                    self.nav_pubs[robot].publish(msg)
                flow = Vector3Stamped()
                flow.header.stamp, flow.header.frame_id = stamp, 'map'
                flow.vector.x, flow.vector.y, flow.vector.z = (float(v) for v in flows[i])
                self.flow_pubs[robot].publish(flow)
                if salinity is not None:
                    self.salinity_pubs[robot].publish(
                        salinity_msg(robot, float(salinity[i]), float(points[i, 2]), stamp))
                # the same world state as the poses: the IR driver measures these poses
                self.sight_pubs[robot].publish(line_of_sight_msg(world, robot, stamp))
        if self._wheel_schedule.due(t) or force:
            for robot, pub in self.wheel_pubs.items():
                left, right = world.wheel_increments(robot)
                msg = WheelEncoders()
                msg.header.stamp = stamp
                msg.header.frame_id = f'{robot}/base_link'
                msg.left_increment, msg.right_increment = float(left), float(right)
                msg.interval = float(t - self._last_wheel_t[robot])
                self._last_wheel_t[robot] = t
                pub.publish(msg)
        if world.plume is not None and (self._filament_schedule.due(t) or force):
            self.filament_pub.publish(filament_msg(world, stamp))
        if self._marker_schedule.due(t) or force:
            now = time.monotonic()
            if now - self._last_marker_wall >= 0.5:          # <= 2 Hz in wall time too
                self._last_marker_wall = now
                self.marker_pub.publish(marker_msg(world, stamp))
        for frame in world.acoustic.deliver(t):
            msg = AcousticFrame()
            msg.header.stamp = to_time_msg(frame['receive_stamp'])
            msg.header.frame_id = frame['receiver_id']
            msg.source_id = frame['source_id']
            msg.destination_id = frame['destination_id']
            msg.kind = int(frame['kind'])
            msg.payload = list(frame['payload'])
            msg.send_stamp = to_time_msg(frame['send_stamp'])
            msg.receive_stamp = to_time_msg(frame['receive_stamp'])
            self.acoustic_pub.publish(msg)


def main(args: Optional[list] = None) -> None:
    """Run the world node."""
    rclpy.init(args=args)
    node = None
    try:
        node = WorldNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():  # a take/publish racing the SIGINT shutdown is part of it
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()

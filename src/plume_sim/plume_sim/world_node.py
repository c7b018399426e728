"""World node: the thin ROS 2 shell around :class:`plume_sim.core.world.World`.

It owns ``/clock`` and advances the world in fixed steps (32 ms default) at a configurable
real-time factor, driven by a steady (wall) timer so that it never depends on the clock it
publishes. Real-time factor 0 runs as fast as the slowest controller allows (lockstep,
:class:`plume_sim.core.lockstep.LockstepGate`): the controllers' commands are stamped with the
sim time of their tick, the world applies a command and records its stamp as the controller's
witness in the same callback, and with the controllers' periods known (``control_periods``)
it steps only once every controller has commanded its last tick, so commands act from the
next step as in the headless runner.

It builds the world from a world set-up (:mod:`plume_sim.core.setup`): the file
``world_file`` that the launcher writes, already resolved (``<run_dir>/world.yaml``: world
block, robots with explicit start poses, seed, events), or without a file from ``scenario``
and ``robots``. What each robot gets follows its vehicle's capabilities
(:mod:`plume_sim.core.vehicles`). Per robot it subscribes to ``<robot>/cmd_vel``
(geometry_msgs/TwistStamped; vehicles that ``accepts_twist``: Kheperas, flyer ``linear.z``,
unicycle) and ``<robot>/reference`` (plume_msgs/SpeedHeadingReference; ``accepts_reference``:
MEDUSA, unicycle), and publishes ``<robot>/ground_truth/odom`` (nav_msgs/Odometry),
``<robot>/wheel_encoders`` (``has_wheel_encoders``: Kheperas and the flyer),
``<robot>/navigation/odom`` (``has_navigation``: MEDUSA, unicycle, flyer),
``<robot>/ground_truth/flow`` (geometry_msgs/Vector3Stamped, local wind/current in the map
frame, direction it blows to), ``<robot>/ground_truth/line_of_sight``
(plume_msgs/LineOfSight: ``World.line_of_sight`` to every other robot, the one occlusion
model), all at ``odometry_period`` from the same world state, ``<robot>/ground_truth/odour``
(plume_msgs/OdourConcentration: ``World.odour_concentration``, (7.17) at the robot's odour
sensor) after every world step, and, in marine scenarios, ``<robot>/ground_truth/salinity``
(plume_msgs/SalinityReading, noise-free). World-wide it publishes ``world/filaments``,
``world/markers`` (low rate) and the latched ``world/info``, and carries ``world/acoustic_tx``
frames through the acoustic medium to ``world/acoustic_rx``. Every stamp is world (sim) time.
Topic names and QoS follow docs/CONTRACTS.md; the message builders are
:mod:`plume_sim.conversions`. The set-up's world events (see :mod:`plume_sim.core.events`:
silence, radio and acoustic loss, outages, scripted flow) are applied at the first step that
starts at or after their time; ``world/info`` keeps the initial description.

Input checks (docs/threat_model.md): a command whose stamp is not finite, lies more than
:data:`STAMP_TOLERANCE` plus one step in the future of the world, or is older than the robot's
last witnessed stamp is rejected: neither applied nor witnessed
(:meth:`plume_sim.core.lockstep.LockstepGate.stamp_problem`). A command with a valid stamp
but values that are not finite or beyond :data:`COMMAND_BOUND` is not applied, and still
witnesses (the controller has ticked); one stamped more than ``command_timeout`` before the
world's time is not applied either (it has expired) but still witnesses, so a controller that
fell behind rejoins the lockstep. Every reject is counted by reason on ``/diagnostics``
(status ``world``); every callback is guarded (an exception is logged and counted, never
raised into the executor).
"""

from __future__ import annotations

import math
import time
from typing import Callable, Dict, List, Optional

import numpy as np
import rclpy
from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import TwistStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from plume_common.diagnostics import Diagnostics, guarded, reject_task
from plume_common.guards import finite, RejectCounter
from plume_common.qos import LATCHED_QOS as LATCHED, reliable
from plume_msgs.msg import (AcousticFrame, FilamentArray, LineOfSight, OdourConcentration,
                            SalinityReading, SpeedHeadingReference, WheelEncoders, WorldInfo)
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from plume_sim.conversions import (acoustic_frame_dict, acoustic_frame_msg, filament_msg,
                                   flow_msg, from_time_msg, line_of_sight_msg, marker_msg,
                                   odometry_msg, odour_truth_msgs, salinity_msg, tf_msg,
                                   tf_static_msg, to_time_msg, wheel_encoders_msg,
                                   world_info_msg)
from plume_sim.core.events import apply_world_event, EventSchedule
from plume_sim.core.lockstep import LockstepGate, parse_control_periods
from plume_sim.core.schedule import Schedule
from plume_sim.core.setup import (build_world, check_world_setup, parse_robot_spec,
                                  read_world_setup, setup_events, setup_from_specs)
from plume_sim.node_parameters import WORLD_NODE_PARAMETERS

MAX_SYNC_LEAD = 5.0          # s, cap of the adaptive lockstep lead
STAMP_TOLERANCE = 1e-6       # s beyond one step a command stamp may lie ahead of the world
COMMAND_BOUND = 1.0e3        # |value| of a command (m/s, rad/s, rad, m) beyond this is corrupt
TIMER_FAILURE_LIMIT = 50     # consecutive failed timer calls after which the world exits


class CommandRejected(ValueError):
    """A command's values are unusable; ``reason`` is the reject count's name."""

    def __init__(self, reason: str, values: tuple) -> None:
        super().__init__(f'{reason.replace("_", " ")}: {values}')
        self.reason = reason


class WorldNode(Node):
    """ROS 2 node that owns the sim clock and the world (see the module docstring)."""

    def __init__(self, **kwargs) -> None:
        super().__init__('world', **kwargs)
        for name, default in WORLD_NODE_PARAMETERS.items():    # plume_sim.node_parameters
            self.declare_parameter(name, default)
        g = self.get_parameter
        setup = self._world_setup()
        time_step = float(g('time_step').value)
        if time_step < 0:
            raise ValueError(f'time_step: must be >= 0 s (0 = from the set-up), got {time_step}')
        if time_step > 0:
            setup['world']['time_step'] = time_step
        self.real_time_factor = float(g('real_time_factor').value)
        if self.real_time_factor < 0:
            raise ValueError(f'real_time_factor: must be >= 0, got {self.real_time_factor}')
        for param in ('odometry_period', 'wheel_encoder_period', 'filament_period',
                      'marker_period', 'command_timeout', 'max_wall_per_callback',
                      'sync_lead', 'sync_timeout'):
            if float(g(param).value) < 0:
                raise ValueError(f'{param}: must be >= 0 s, got {g(param).value}')
        self.world = build_world(setup)
        # the set-up's timed world events (plume_sim.core.events), applied before each step
        self.events = EventSchedule(setup_events(setup, self.world))
        self._apply_events()
        self.scenario_name = setup['name']
        self.formation_edges = list(setup.get('formation_edges') or [])
        self.command_timeout = float(g('command_timeout').value)
        self.max_wall = max(float(g('max_wall_per_callback').value), 1e-3)
        # lockstep at real-time factor 0: witnesses are the stamps of the robots' commands
        self.sync_lead = float(g('sync_lead').value)
        self.sync_timeout = float(g('sync_timeout').value)
        self.lockstep = LockstepGate(parse_control_periods(g('control_periods').value),
                                     self.sync_lead, max(self.sync_timeout, 1e-3),
                                     dt=self.world.dt, max_lead=MAX_SYNC_LEAD)
        self._witness_topics: Dict[str, List[str]] = {}
        self._controller_cache: Dict[str, tuple] = {}
        self._last_clock_wall = -math.inf
        self._odom_schedule = Schedule(g('odometry_period').value)
        self._wheel_schedule = Schedule(g('wheel_encoder_period').value)
        self._filament_schedule = Schedule(g('filament_period').value)
        self._marker_schedule = Schedule(g('marker_period').value)
        self._last_marker_wall = -math.inf
        self._last_wheel_t: Dict[str, float] = {}
        self._last_command_t: Dict[str, float] = {}
        #: commands and frames accepted and rejected by reason (on /diagnostics)
        self.rejects = RejectCounter()
        self._create_interfaces()
        self.info_pub.publish(world_info_msg(self.world, self.scenario_name,
                                             to_time_msg(self.world.t)))
        self._publish_odour_truth()
        self._publish_clock()
        self._publish_outputs(force=True)
        # stepping: a steady-clock timer, independent of use_sim_time and of /clock
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        dt = self.world.dt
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
        self._guarded_timer = guarded(self, self.rejects, self._on_timer, 'timer')
        self._timer_failures = 0
        self.timer = self.create_timer(min(period, 0.01), self._timer_tick,
                                       clock=self._steady)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.diagnostics = Diagnostics(self, 'world', 'sim')
        self.diagnostics.add(reject_task(self.rejects, label='commands'))
        self.get_logger().info(
            f'world {self.scenario_name!r} ({self.world.scenario}), seed {self.world.seed}, '
            f'dt {dt * 1e3:.1f} ms, real-time factor {self.real_time_factor:g}, robots '
            f'{self.world.robot_names}')

    def _world_setup(self) -> dict:
        """Return the set-up: ``world_file`` (+ ``robots``), or ``scenario`` + ``robots``.

        ``seed`` >= 0 replaces the set-up's seed (-1: the file's, or 1 without a file).
        """
        g = self.get_parameter
        seed = int(g('seed').value)
        specs = [s for s in g('robots').value if s.strip()]
        world_file = g('world_file').value
        if not world_file:
            return setup_from_specs(g('scenario').value, specs, seed if seed >= 0 else 1)
        setup = read_world_setup(world_file)
        setup['robots'] += [parse_robot_spec(s) for s in specs]
        if seed >= 0:
            setup['seed'] = seed
        return check_world_setup(setup, where=f'world_file {world_file}')

    def _create_interfaces(self) -> None:
        """Create the world-wide and per-robot publishers and the command subscriptions."""
        self.clock_pub = self.create_publisher(ClockMsg, '/clock', reliable(10))
        self.info_pub = self.create_publisher(WorldInfo, 'world/info', LATCHED)
        self.filament_pub = self.create_publisher(FilamentArray, 'world/filaments', reliable(1))
        self.marker_pub = self.create_publisher(MarkerArray, 'world/markers', reliable(1))
        # REP 105 frames (plume_common.frames): /tf_static once (latched), /tf with the poses
        self.tf_static_pub = self.create_publisher(TFMessage, '/tf_static', LATCHED)
        self.tf_pub = self.create_publisher(TFMessage, '/tf', reliable(100))
        self.tf_static_pub.publish(tf_static_msg(self.world, to_time_msg(self.world.t)))
        self.acoustic_pub = self.create_publisher(AcousticFrame, 'world/acoustic_rx',
                                                  reliable(50))
        self.create_subscription(AcousticFrame, 'world/acoustic_tx', guarded(
            self, self.rejects, self._on_acoustic_tx, 'on_acoustic_tx'), reliable(50))
        # a robot lost at run time (its host died): silenced as by a mission's silence event
        self.create_subscription(String, 'world/silence', guarded(
            self, self.rejects, self._on_silence, 'on_silence'), reliable(10))
        self.odom_pubs, self.nav_pubs, self.wheel_pubs, self.flow_pubs = {}, {}, {}, {}
        self.salinity_pubs, self.odour_truth_pubs, self.sight_pubs = {}, {}, {}
        for robot in self.world.robot_names:
            vehicle = self.world.vehicles[robot]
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
            if vehicle.has_wheel_encoders:
                self.wheel_pubs[robot] = self.create_publisher(
                    WheelEncoders, f'{robot}/wheel_encoders', qos_profile_sensor_data)
                self._last_wheel_t[robot] = 0.0
            if vehicle.has_navigation:
                self.nav_pubs[robot] = self.create_publisher(
                    Odometry, f'{robot}/navigation/odom', reliable(10))
            # the robot's stamped commands: applied, and the lockstep witnesses of its controller
            self.lockstep.add(robot)
            self._witness_topics[robot] = []
            if vehicle.accepts_twist:
                self._subscribe_command(robot, TwistStamped, 'cmd_vel', lambda r, m: (
                    self.world.command_twist(r, *self._command_values(
                        m.twist.linear.x, m.twist.angular.z, m.twist.linear.z))))
            if vehicle.accepts_reference:
                self._subscribe_command(robot, SpeedHeadingReference, 'reference',
                                        lambda r, m: self.world.command_reference(
                                            r, *self._command_values(m.speed, m.heading,
                                                                     m.depth)))

    def _subscribe_command(self, robot: str, msg_type, name: str,
                           apply: Callable[[str, object], None]) -> None:
        topic = f'{robot}/{name}'
        self._witness_topics[robot].append(topic)
        self.create_subscription(msg_type, topic, guarded(
            self, self.rejects, lambda msg: self._on_command(robot, topic, apply, msg),
            f'on_{name}'), reliable(10))

    @staticmethod
    def _command_values(*values: float) -> tuple:
        """Return a command's values if finite and within :data:`COMMAND_BOUND`.

        Raises
        ------
        CommandRejected
            ``command_not_finite`` or ``command_out_of_range`` (not applied).
        """
        if not finite(*values):
            raise CommandRejected('command_not_finite', values)
        if any(abs(float(v)) > COMMAND_BOUND for v in values):
            raise CommandRejected('command_out_of_range', values)
        return values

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
                self.timer = self.create_timer(min(period, 0.01), self._timer_tick,
                                               clock=self._steady)
                self.get_logger().info(f'real-time factor now {self.real_time_factor:g}')
        return SetParametersResult(successful=True)

    def _on_command(self, robot: str, topic: str, apply: Callable[[str, object], None],
                    msg) -> None:
        """Apply a stamped command, then witness its stamp (lockstep), in this one callback.

        A command with an unusable stamp (not finite, in the future, older than the robot's
        last witnessed one) is neither applied nor witnessed. A command with a usable stamp
        whose values are rejected (not finite, out of range, not for this vehicle) or which
        has expired (``command_timeout``) is not applied and still witnesses: the controller
        has ticked. Every reject is counted by reason.
        """
        stamp = from_time_msg(msg.header.stamp)
        problem = self.lockstep.stamp_problem(robot, stamp, self.world.t,
                                              self.world.dt + STAMP_TOLERANCE)
        if problem:
            self.rejects.reject(problem)
            self.get_logger().warn(f'{topic} rejected: {problem} ({stamp:.6g} s at world '
                                   f'{self.world.t:.3f} s)', throttle_duration_sec=5.0)
            return
        # Expiry is a wall-paced rule: under the lockstep (real-time factor 0) a controller
        # without a known period may trail the world by its lead, by design.
        if self.command_timeout > 0 and stamp > 0.0 and self.real_time_factor > 0 and \
                self.world.t - stamp > self.command_timeout:
            self.rejects.reject('command_expired')
        else:
            try:
                apply(robot, msg)
                self._last_command_t[robot] = self.world.t
                self.rejects.accept()
            except ValueError as exc:      # CommandRejected, or not for this vehicle
                self.rejects.reject(getattr(exc, 'reason', 'command_rejected'))
                self.get_logger().warn(f'{topic} rejected: {exc}', throttle_duration_sec=5.0)
        self._on_witness(robot, msg.header.stamp)

    def _on_witness(self, robot: str, stamp: TimeMsg) -> None:
        """Record the sim time a robot's controller has reached (its command's stamp)."""
        self.lockstep.witness(robot, from_time_msg(stamp))

    def _on_acoustic_tx(self, msg: AcousticFrame) -> None:
        # The frame left the modem at its send_stamp (the driver's sim time), which may be a
        # few steps behind the world when it is processed; ranges are computed from that
        # stamp, so the medium must use it (bounded to the last second, never the future).
        t_send = self.world.t
        stamp = from_time_msg(msg.send_stamp)
        if stamp > 0.0:
            t_send = min(max(stamp, self.world.t - 1.0), self.world.t)
        try:
            self.world.acoustic.send(acoustic_frame_dict(msg), t_send)
        except ValueError as exc:
            self.rejects.reject('frame_rejected')
            self.get_logger().warn(f'acoustic frame rejected: {exc}', throttle_duration_sec=5.0)

    def _timer_tick(self) -> None:
        """Run one guarded timer call; end the process after repeated failures.

        One exception is logged and counted (``exception_timer``) and the world goes on; after
        :data:`TIMER_FAILURE_LIMIT` in a row the world cannot be stepping any more, so it exits
        non-zero (the launcher then ends the mission as a dead child instead of waiting on a
        clock that never moves).
        """
        before = self.rejects.rejected.get('exception_timer', 0)
        self._guarded_timer()
        if self.rejects.rejected.get('exception_timer', 0) == before:
            self._timer_failures = 0
            return
        self._timer_failures += 1
        if self._timer_failures >= TIMER_FAILURE_LIMIT:
            self.get_logger().fatal(f'the world step failed {self._timer_failures} times in a '
                                    'row; exiting')
            raise SystemExit(1)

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
            # the t = 0 truth again, now that the robots' nodes are up: a controller has its
            # first pose (navigation/odom) at its first tick, as in the headless runner
            self._publish_odour_truth()
            self._publish_truth(self.world.t)
            self._publish_clock()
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
        """Return True if a command topic of ``robot`` (``cmd_vel``, ``reference``) has a
        publisher.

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

        A controller's progress in sim time is the stamp of its latest command (``cmd_vel``
        or ``reference``), witnessed when the command is applied. With its control period
        known (``control_periods``, set by the launcher from the controller's parameters)
        the world steps from ``t`` only once that controller has commanded its last tick at
        or before ``t``; otherwise it stays within a learnt lead. A controller that commands
        nothing for ``sync_timeout`` wall seconds (a crashed node, or one that skips a tick:
        the lawnmower leader before its first navigation fix, a follower whose core cannot
        command yet) is not waited for until it commands again; robots without a command
        publisher are never waited for.
        """
        if self.sync_lead <= 0:
            return True
        t = self.world.t
        present = {r: self._has_controller(r) for r in self.lockstep.blocking(t)}
        releases = self.lockstep.releases
        ready = self.lockstep.ready(t, time.monotonic(), present)
        if self.lockstep.releases > releases:
            self.get_logger().warn(
                f'lockstep: world at {t:.2f} s, no command from '
                f'{sorted(present)} within {self.sync_timeout:g} s; not waiting for them until '
                f'they command again ({self.lockstep.releases} releases)',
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

    def _on_silence(self, msg: String) -> None:
        name = msg.data
        if name not in self.world.vehicles:
            self.rejects.reject('silence_unknown_robot')
            return
        self.rejects.accept()
        if name not in self.world.silenced:
            self.world.silence(name)
            self.get_logger().info(f'{name} silenced at {self.world.t:.3f} s (lost)')

    def _stop_robot(self, robot: str) -> None:
        self.world.stop_vehicle(robot)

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

    def _publish_truth(self, t: float) -> None:
        """Publish every robot's pose, navigation, flow, salinity and line of sight at ``t``."""
        world = self.world
        stamp = to_time_msg(t)
        names = list(self.odom_pubs)
        points = np.array([world.pose(r)[:3] for r in names]).reshape(-1, 3)
        flows = world.flow(points)
        salinity = world.salinity(points) if self.salinity_pubs else None
        self.tf_pub.publish(tf_msg(world, stamp))
        for i, robot in enumerate(names):
            msg = odometry_msg(world, robot, stamp)
            self.odom_pubs[robot].publish(msg)
            if robot in self.nav_pubs:
                self.nav_pubs[robot].publish(msg)
            self.flow_pubs[robot].publish(flow_msg(flows[i], stamp))
            if salinity is not None:
                self.salinity_pubs[robot].publish(
                    salinity_msg(robot, float(salinity[i]), float(points[i, 2]), stamp))
            # the same world state as the poses: the IR driver measures these poses
            self.sight_pubs[robot].publish(line_of_sight_msg(world, robot, stamp))

    def _publish_outputs(self, force: bool = False) -> None:
        world = self.world
        t = world.t
        stamp = to_time_msg(t)
        if self._odom_schedule.due(t) or force:
            self._publish_truth(t)
        if self._wheel_schedule.due(t) or force:
            for robot, pub in self.wheel_pubs.items():
                pub.publish(wheel_encoders_msg(robot, world.wheel_increments(robot),
                                               t - self._last_wheel_t[robot], stamp))
                self._last_wheel_t[robot] = t
        if world.plume is not None and (self._filament_schedule.due(t) or force):
            self.filament_pub.publish(filament_msg(world, stamp))
        if self._marker_schedule.due(t) or force:
            now = time.monotonic()
            if now - self._last_marker_wall >= 0.5:          # <= 2 Hz in wall time too
                self._last_marker_wall = now
                self.marker_pub.publish(marker_msg(world, stamp,
                                                   edges=self.formation_edges))
        for frame in world.acoustic.deliver(t):
            self.acoustic_pub.publish(acoustic_frame_msg(frame))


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

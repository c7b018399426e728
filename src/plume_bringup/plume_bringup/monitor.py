"""The launcher's own small node: watches a running mission, applies its controller events.

It only translates messages: ``/clock`` (sim time), the latched ``/world/info`` (source, mean
flow and arena, from which it builds the mission's :class:`~plume_bringup.end_rule.EndRule`),
every robot's ``ground_truth/odom`` and the tracers' ``tracer/status`` (mode, declaration).
Whether the mission has ended is the end rule's answer, the same rule the headless runner
asks.

Events (:mod:`plume_bringup.events`): the world node applies the world actions itself; the
monitor applies the controller side at its sim time --

* ``set_mode``: a ``tracer/set_mode`` (plume_msgs/srv/SetMode) request to the named tracer,
  or to every tracer not silenced; a rejection is printed, not fatal;
* ``silence``: the robot is dropped from the end rule and :meth:`MissionMonitor.apply_events`
  returns its name, so the launcher stops that robot's nodes (its host process): it no longer
  senses, commands or shares. The world has silenced the vehicle at the same sim time (it
  stops, its commands are ignored, its modem, radio and IR board are off). Not modelled: the
  few control periods of sim time between the world's silence and the host's exit (DDS and
  lockstep latency), during which the robot's last shares may still arrive.

Inputs are checked (docs/threat_model.md): a pose that is not finite is dropped, every callback
is guarded (an exception is logged and counted, never raised into the executor), and the
counts by reason are published on ``/diagnostics`` (status ``launcher/monitor``).
"""

from __future__ import annotations

import math
import os
import time
from typing import Dict, List, Optional

import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from plume_common.guards import finite, RejectCounter

from plume_bringup.end_rule import EndRule, member_names, MEMBER_ROLES
from plume_bringup.events import (controller_events, EventSchedule, mode_value,
                                  set_mode_targets, TRACER_ROLES)
from plume_bringup.mission import Mission, RobotSpec

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
MODE_NAMES = {0: 'parked', 1: 'finding', 2: 'tracing', 3: 'windless', 4: 'declared',
              5: 'stopped'}
SERVICE_WAIT = 10.0   # s (wall), how long a set_mode request waits for its service


class MissionMonitor:
    """Subscribes to /clock, world info, ground truth and status topics of a mission."""

    def __init__(self, mission: Mission, robots: List[RobotSpec], env: Dict[str, str],
                 duration: float, simulated: bool = True) -> None:
        from plume_msgs.msg import (FollowerStatus, SpeedHeadingReference, TracerStatus,
                                    WorldInfo)
        from std_msgs.msg import String
        from plume_msgs.srv import SetMode
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        for key in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE'):
            os.environ[key] = env[key]
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        self.context = rclpy.context.Context()
        # The launcher handles SIGINT/SIGTERM itself (to stop its children in order).
        rclpy.init(context=self.context, args=[],
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node('launcher_monitor', context=self.context,
                         parameter_overrides=[Parameter('use_sim_time', value=simulated)])
        self._reset(mission, robots, duration, simulated)
        from plume_common.diagnostics import Diagnostics, guarded, reject_task
        self._set_mode_request = SetMode.Request

        def subscribe(msg_type, topic, callback, qos, name):
            self.node.create_subscription(msg_type, topic,
                                          guarded(self.node, self.rejects, callback, name), qos)
        subscribe(Clock, '/clock', self._on_clock, 10, 'on_clock')
        subscribe(WorldInfo, '/world/info', self._on_info, LATCHED, 'on_info')
        for robot in robots:
            subscribe(Odometry, f'/{robot.name}/ground_truth/odom',
                      lambda msg, name=robot.name: self._on_odom(name, msg), 10, 'on_odom')
            if robot.role in MEMBER_ROLES:           # tracers and baselines report status
                subscribe(TracerStatus, f'/{robot.name}/tracer/status',
                          lambda msg, name=robot.name: self._on_status(name, msg), 10,
                          'on_status')
            if robot.role in TRACER_ROLES:
                self.mode_clients[robot.name] = self.node.create_client(
                    SetMode, f'/{robot.name}/tracer/set_mode')
            if robot.role == 'follower':
                subscribe(FollowerStatus, f'/{robot.name}/follower/status',
                          lambda msg, name=robot.name: self.heard.add(name), 10, 'on_follower')
            if robot.role == 'leader':               # a leader's controller: its references
                subscribe(SpeedHeadingReference, f'/{robot.name}/reference',
                          lambda msg, name=robot.name: self.heard.add(name), 10, 'on_leader')
        # a robot lost mid-mission is silenced in the world too (its IR emitter and modem go
        # quiet, as for a silence event; its shares stopped with its host), so its neighbours
        # drop it (17.2.3)
        self._silence_msg = String
        self.silence_pub = self.node.create_publisher(String, '/world/silence', 10)
        self.diagnostics = Diagnostics(self.node, 'launcher/monitor', 'launcher')
        self.diagnostics.add(reject_task(self.rejects))
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _reset(self, mission: Mission, robots: List[RobotSpec], duration: float,
               simulated: bool) -> None:
        """Set the bookkeeping (no ROS here; the unit tests build the monitor with this)."""
        self.mission = mission
        self.duration = duration
        self.simulated = simulated
        self.robots = robots
        self.sim_time = 0.0
        self.started = False
        self.rule: Optional[EndRule] = None
        self.positions: Dict[str, np.ndarray] = {}
        self.modes: Dict[str, int] = {}
        self.declared: Dict[str, bool] = {}
        self.members = member_names(robots)
        self.tracers = [r.name for r in robots if r.role in TRACER_ROLES]
        self.events = EventSchedule(controller_events(list(getattr(mission, 'events', []))))
        self.silenced: set = set()
        self.lost: List[Dict] = []          # robots whose host died (on_robot_exit: continue)
        self.heard: set = set()             # robots whose controller has published status
        self.events_applied: List[str] = []
        self.mode_clients: Dict[str, object] = {}
        self._requests: List[tuple] = []        # (robot, mode name, event, wall deadline)
        #: inputs accepted and rejected by reason (on /diagnostics)
        self.rejects = RejectCounter()

    # -- callbacks ---------------------------------------------------------------------------
    def _on_clock(self, msg) -> None:
        self.sim_time = msg.clock.sec + 1e-9 * msg.clock.nanosec
        self.started = True

    def _on_info(self, msg) -> None:
        if self.rule is not None:
            return                               # the end rule's geometry is the start's
        source = (msg.source_position.x, msg.source_position.y, msg.source_position.z)
        flow = (msg.mean_flow.x, msg.mean_flow.y, msg.mean_flow.z)
        arena = ((msg.arena_min.x, msg.arena_min.y, msg.arena_min.z),
                 (msg.arena_max.x, msg.arena_max.y, msg.arena_max.z))
        if not self.rejects.check(None if finite(*source, *flow, *arena[0], *arena[1])
                                  else 'info_not_finite'):
            return
        self.rule = EndRule(self.mission.end, self.duration, source, flow, self.members, arena)
        for name in self.silenced:
            self.rule.drop(name)

    def _on_odom(self, name: str, msg) -> None:
        p = msg.pose.pose.position
        if self.rejects.check(None if finite(p.x, p.y, p.z) else 'odom_not_finite'):
            self.positions[name] = np.array([p.x, p.y, p.z])

    def _on_status(self, name: str, msg) -> None:
        self.heard.add(name)
        self.modes[name] = msg.mode
        self.declared[name] = bool(msg.source_declared)

    # -- events ------------------------------------------------------------------------------
    def apply_events(self) -> List[str]:
        """Apply the controller events due at the current sim time.

        Returns
        -------
        list of str
            the robots silenced now: the launcher stops their nodes.
        """
        if not self.started:
            return []
        silenced_now = []
        for event in self.events.due(self.sim_time):
            if event.action == 'silence':
                name = event.params['silence']
                self.silenced.add(name)
                if self.rule is not None:
                    self.rule.drop(name)
                if any(r.name == name for r in self.robots):
                    silenced_now.append(name)
                self._log(event, f'{name} silenced (its nodes are stopped)')
            elif event.action == 'set_mode':
                deadline = time.monotonic() + SERVICE_WAIT
                for name in set_mode_targets(event, self.tracers, self.silenced):
                    self._requests.append((name, event.params['set_mode'], event, deadline))
        self._send_requests()
        return silenced_now

    def robot_lost(self, name: str, code: Optional[int]) -> None:
        """Note that robot ``name``'s host died (exit ``code``): it leaves the end rule."""
        self.silenced.add(name)
        self.lost.append({'robot': name, 'exit_code': code, 'sim_time': self.sim_time})
        if self.rule is not None:
            self.rule.drop(name)
        silence = getattr(self, 'silence_pub', None)
        if silence is not None:
            silence.publish(self._silence_msg(data=name))

    def _send_requests(self) -> None:
        waiting = []
        for name, mode, event, deadline in self._requests:
            client = self.mode_clients.get(name)
            if client is None:
                self._log(event, f'set_mode {mode}: {name} is not started here; skipped')
            elif client.service_is_ready():
                future = client.call_async(self._set_mode_request(mode=mode_value(mode)))
                future.add_done_callback(
                    lambda f, n=name, m=mode, e=event: self._on_mode_reply(n, m, e, f))
            elif time.monotonic() > deadline:
                self._log(event, f'set_mode {mode}: {name}/tracer/set_mode not available '
                                 f'within {SERVICE_WAIT:g} s; not applied')
            else:
                waiting.append((name, mode, event, deadline))
        self._requests = waiting

    def _on_mode_reply(self, name: str, mode: str, event, future) -> None:
        response = future.result()
        if response is not None and response.success:
            self._log(event, f'{name} set to {mode}')
        else:
            why = response.message if response is not None else 'no response'
            self._log(event, f'{name} rejected set_mode {mode}: {why}')

    def _log(self, event, text: str) -> None:
        line = f'{event.where} (t={event.t:g} s) at t_sim={self.sim_time:.2f} s: {text}'
        self.events_applied.append(line)
        print(f'[plume-launch] event {line}', flush=True)

    # -- queries -----------------------------------------------------------------------------
    def spin_once(self, timeout: float) -> None:
        """Process pending callbacks for at most ``timeout`` s."""
        self.executor.spin_once(timeout_sec=timeout)

    def end_reason(self) -> Optional[str]:
        """Return why the mission ends now (the end rule's reason), or None."""
        if self.rule is None or not self.started:
            return None
        return self.rule.update(self.sim_time, self.positions, self.declared)

    def distance_to_source(self) -> float:
        """Return the members' centroid horizontal distance to the source (m), NaN if unknown."""
        return math.nan if self.rule is None else self.rule.distance_to_source(self.positions)

    def crosswind_error(self) -> float:
        """Return the members' centroid crosswind distance from the source (m), NaN if unknown."""
        return math.nan if self.rule is None else self.rule.crosswind_error(self.positions)

    def progress_line(self, wall: float) -> str:
        """Return one progress line."""
        rtf = self.sim_time / wall if wall > 0 else 0.0
        modes = ','.join(sorted({MODE_NAMES.get(m, str(m)) for m in self.modes.values()}))
        return (f'[plume-launch] t_sim={self.sim_time:7.1f} s  rtf={rtf:5.1f}  '
                f'd_source={self.distance_to_source():6.2f} m  mode={modes or "-"}')

    def summary(self, reason: str, wall: float) -> Dict:
        """Return the end-of-mission summary."""
        return {
            'reason': reason,
            'sim_time': self.sim_time,
            'wall_time': wall,
            'real_time_factor': self.sim_time / wall if wall > 0 else 0.0,
            'centroid_distance_to_source': self.distance_to_source(),
            'final_crosswind_error': self.crosswind_error(),
            'arrival_time': None if self.rule is None else self.rule.arrival_time,
            'modes': {n: MODE_NAMES.get(m, str(m)) for n, m in self.modes.items()},
            'source_declared': any(self.declared.values()),
            'silenced': sorted(self.silenced - {lost['robot'] for lost in self.lost}),
            'robots_lost': list(self.lost),
            'events': list(self.events_applied),
        }

    def close(self) -> None:
        """Destroy the node and shut its context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

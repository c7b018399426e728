"""The launcher's own small node: watches a running mission for progress and its end."""

from __future__ import annotations

import math
import os
from typing import Dict, List, Optional

import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from plume_bringup.mission import Mission, RobotSpec

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
STILL_AIR_UPWIND = np.array([1.0, 0.0])   #: upwind axis when the mean flow is zero
END_GRACE = 1.0  # s (sim), recording continues this long after the centroid's arrival
MODE_NAMES = {0: 'parked', 1: 'finding', 2: 'tracing', 3: 'windless', 4: 'declared',
              5: 'stopped'}


class MissionMonitor:
    """Subscribes to /clock, world info, ground truth and status topics of a mission."""

    def __init__(self, mission: Mission, robots: List[RobotSpec], env: Dict[str, str],
                 duration: float, simulated: bool = True) -> None:
        from plume_msgs.msg import FollowerStatus, TracerStatus, WorldInfo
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
        self.duration = duration
        self.simulated = simulated
        self.robots = robots
        self.sim_time = 0.0
        self.started = False
        self.source: Optional[np.ndarray] = None
        self.flow_upwind: Optional[np.ndarray] = None
        self.positions: Dict[str, np.ndarray] = {}
        self.modes: Dict[str, int] = {}
        self.declared: Dict[str, bool] = {}
        self.centroid_track: List[tuple] = []
        self.arrival_time: Optional[float] = None
        self.node.create_subscription(Clock, '/clock', self._on_clock, 10)
        self.node.create_subscription(WorldInfo, '/world/info', self._on_info, LATCHED)
        for robot in robots:
            self.node.create_subscription(
                Odometry, f'/{robot.name}/ground_truth/odom',
                lambda msg, name=robot.name: self._on_odom(name, msg), 10)
            if robot.role in ('tracer', 'marine_leader'):
                self.node.create_subscription(
                    TracerStatus, f'/{robot.name}/tracer/status',
                    lambda msg, name=robot.name: self._on_status(name, msg), 10)
            if robot.role == 'follower':
                self.node.create_subscription(
                    FollowerStatus, f'/{robot.name}/follower/status', lambda msg: None, 10)
        self.tracers = [r.name for r in robots if r.role in ('tracer', 'marine_leader')]
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    # -- callbacks ---------------------------------------------------------------------------
    def _on_clock(self, msg) -> None:
        self.sim_time = msg.clock.sec + 1e-9 * msg.clock.nanosec
        self.started = True

    def _on_info(self, msg) -> None:
        self.source = np.array([msg.source_position.x, msg.source_position.y,
                                msg.source_position.z])
        flow = np.array([msg.mean_flow.x, msg.mean_flow.y])
        norm = float(np.hypot(*flow))
        # in still air (19.3) there is no upwind: see the upwind property
        self.flow_upwind = -flow / norm if norm > 0 else None

    @property
    def upwind(self) -> Optional[np.ndarray]:
        """Unit upwind axis: against the mean flow; in still air +x.

        Every scenario has its inlet at the high-x end (plume_sim.core.scenarios), and the
        analysis and the headless runner test arrival at ``x >= x_s - stop_distance``, so +x
        keeps the launcher's end rule the same as theirs.
        """
        if self.flow_upwind is not None:
            return self.flow_upwind
        return STILL_AIR_UPWIND

    def _on_odom(self, name: str, msg) -> None:
        p = msg.pose.pose.position
        self.positions[name] = np.array([p.x, p.y, p.z])
        members = [n for n in (self.tracers or self.positions) if n in self.positions]
        if members and name == members[-1]:
            centroid = np.mean([self.positions[n] for n in members], axis=0)
            self.centroid_track.append((self.sim_time, *centroid))

    def _on_status(self, name: str, msg) -> None:
        self.modes[name] = msg.mode
        self.declared[name] = bool(msg.source_declared)

    # -- queries -----------------------------------------------------------------------------
    def spin_once(self, timeout: float) -> None:
        """Process pending callbacks for at most ``timeout`` s."""
        self.executor.spin_once(timeout_sec=timeout)

    def centroid(self) -> Optional[np.ndarray]:
        """Return the tracers' (or all robots') current centroid, if known."""
        members = [n for n in (self.tracers or self.positions) if n in self.positions]
        if not members:
            return None
        return np.mean([self.positions[n] for n in members], axis=0)

    def distance_to_source(self) -> float:
        """Return the centroid's horizontal distance to the source (m), NaN if unknown."""
        centroid = self.centroid()
        if centroid is None or self.source is None:
            return math.nan
        return float(np.hypot(*(centroid[:2] - self.source[:2])))

    def crosswind_error(self) -> float:
        """Return the centroid's crosswind distance from the source (m), NaN if unknown."""
        centroid = self.centroid()
        if centroid is None or self.source is None or self.upwind is None:
            return math.nan
        delta = centroid[:2] - self.source[:2]
        return float(abs(delta[0] * -self.upwind[1] + delta[1] * self.upwind[0]))

    def end_reason(self, end_config: Dict) -> Optional[str]:
        """Return why the mission should end now, or None."""
        if self.started and self.sim_time >= self.duration:
            return f'timeout ({self.duration:.0f} s sim time)'
        if end_config.get('source_declared', True) and self.tracers and \
                any(self.declared.get(n) for n in self.tracers):
            return 'source declared'
        if end_config.get('reach_source_x', True) and self.tracers:
            centroid = self.centroid()
            if centroid is not None and self.source is not None and self.upwind is not None \
                    and len(self.positions) >= len(self.tracers):
                stop_distance = float(end_config.get('stop_distance', 0.1))
                if float(np.dot(centroid[:2] - self.source[:2], self.upwind)) >= -stop_distance:
                    if self.arrival_time is None:
                        self.arrival_time = self.sim_time
                # END_GRACE s of sim time after arrival, so the bag surely holds the crossing.
                if self.arrival_time is not None and \
                        self.sim_time >= self.arrival_time + END_GRACE:
                    return 'centroid reached the source'
        return None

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
            'modes': {n: MODE_NAMES.get(m, str(m)) for n, m in self.modes.items()},
            'source_declared': any(self.declared.values()),
        }

    def close(self) -> None:
        """Destroy the node and shut its context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

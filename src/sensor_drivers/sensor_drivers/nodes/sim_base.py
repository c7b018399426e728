"""Base of the simulated drivers: rig parameters, ground truth, seeded generator, diagnostics.

A sim driver node is a thin adapter around its sensor rig (:mod:`sensor_drivers.core.rigs`):
it declares the rig's parameters (one ROS parameter per field of the rig's parameters
dataclass, with the field's default), builds the rig with the driver's own stream
``driver_generator(seed, robot_id, node name)`` once ``/world/info`` arrived, and at every
sample instant converts the truth messages into ``rig.sample(...)`` and the result into a
message. No physics lives in the nodes.

Rate: the timer only wakes the node; the instants come from
:class:`sensor_drivers.core.sampling.SampleSchedule` (every ``1 / rate`` s of the node clock,
sim time under ``use_sim_time``, caught up after clock jumps), so the configured rate holds in
sim time whatever the real-time factor; each reading is stamped with its instant and uses the
truth in force then (:class:`~sensor_drivers.core.sampling.TruthHistory`). ``/diagnostics``
reports the achieved rate over the last period and WARNs below 90 % of the configured one.

Inputs: a truth with a non-finite or implausible field, or a stamp more than 1 s ahead of the
node clock or 10 s behind it, is dropped and counted by reason (``rejected_<reason>``); no
callback lets an exception escape.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Dict, Optional, Tuple

import numpy as np
from nav_msgs.msg import Odometry
from plume_msgs.msg import WorldInfo
from rclpy.node import Node

from sensor_drivers.core.parameters import SIM_NODE_PARAMETERS
from plume_common.diagnostics import guarded, reject_task
from plume_common.guards import RejectCounter

from sensor_drivers.core.rigs import make_rig, params_from_values, RIG_TYPES, ros_default
from sensor_drivers.core.sampling import (flow_problem, pose_problem, sample_horizon,
                                          SampleSchedule, truth_stamp_problem, TruthHistory)
from sensor_drivers.core.sim_models import driver_generator
from sensor_drivers.nodes.common import (LATCHED_QOS, OK, RELIABLE_QOS, WARN, Diagnostics,
                                         RateMeter, robot_id_of, stamp_to_sec,
                                         yaw_from_quaternion)

RATE_WARN_FRACTION = 0.9
"""Diagnostics WARN when the achieved rate of a full period is below this x the configured."""


class SimDriverNode(Node):
    """Common part of every ``sim_*_node`` (not instantiated by itself).

    Parameters declared here: ``robot_id`` (str, default: namespace), ``seed`` (int, -1: the
    ``/world/info`` seed; mixed with robot id and driver name), ``diagnostic_period`` (s), and
    every field of the rig's parameters dataclass (``rate`` in Hz among them). A subclass sets
    ``sensor`` (a key of ``RIG_TYPES``); one without a rig (the emulated boards) leaves it
    empty and gets a ``rate`` parameter of default ``default_rate``.
    """

    sensor = ''
    default_rate = 10.0

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        for name, default in SIM_NODE_PARAMETERS.items():   # robot_id, seed, diagnostic_period
            self.declare_parameter(name, default)
        self.robot_id = robot_id_of(self)
        self.rig: Any = None
        self.rig_params: Any = None
        if self.sensor:
            params_type, _ = RIG_TYPES[self.sensor]
            names = [f.name for f in dataclasses.fields(params_type)]
            for field in dataclasses.fields(params_type):
                self.declare_parameter(field.name, ros_default(field.default))
            self.rig_params = params_from_values(
                self.sensor, {n: self.get_parameter(n).value for n in names})
            # build the rig once with a throw-away generator: a malformed parameter fails at
            # start-up naming ``<driver>.<parameter>``
            self.sample_rate = 1.0 / make_rig(self.sensor, self.rig_params,
                                              np.random.default_rng(0)).period
        else:
            self.declare_parameter('rate', self.default_rate)
            self.sample_rate = float(self.get_parameter('rate').value)
            if not self.sample_rate > 0.0:
                raise ValueError(f'{node_name}.rate: must be > 0 Hz, got {self.sample_rate}')
        self.pose: Optional[np.ndarray] = None          # x, y, z, yaw (at the instant)
        self.poses = TruthHistory()
        self.world_info: Optional[WorldInfo] = None
        self.rng: Optional[np.random.Generator] = None
        self.rate_meter = RateMeter()
        self.rejects = RejectCounter()
        self.schedule = SampleSchedule(self.sample_rate)
        self._ready_since: Optional[float] = None
        self._horizon = -math.inf
        self.create_subscription(Odometry, 'ground_truth/odom', self.guarded(self._on_odom),
                                 RELIABLE_QOS)
        self.create_subscription(WorldInfo, '/world/info', self.guarded(self._on_info),
                                 LATCHED_QOS)
        self.diagnostics = Diagnostics(self, f'{self.robot_id}/{node_name}', 'sim',
                                       float(self.get_parameter('diagnostic_period').value))
        self.diagnostics.add(self._sim_status)
        self.diagnostics.add(reject_task(self.rejects, label='truths'))
        self._sample_guarded = self.guarded(self.sample, 'sample')
        self.timer = self.create_timer(1.0 / self.sample_rate, self.guarded(self._on_timer))

    def guarded(self, callback: Any, name: Optional[str] = None) -> Any:
        """``callback`` with exceptions logged and counted in ``rejects``, never raised."""
        return guarded(self, self.rejects, callback, name)

    def truth_ok(self, msg: Any, problem: Optional[str] = None) -> bool:
        """Count a truth: accepted unless ``problem`` or its header stamp says otherwise."""
        if problem is None and hasattr(msg, 'header'):
            problem = truth_stamp_problem(stamp_to_sec(msg.header.stamp), self.now())
        return self.rejects.check(problem)

    def _on_odom(self, msg: Odometry) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        if self.truth_ok(msg, pose_problem(p.x, p.y, p.z, (q.x, q.y, q.z, q.w))):
            self.poses.add(stamp_to_sec(msg.header.stamp), pose_of(msg))
            self.pose = self.poses.latest()

    def _on_info(self, msg: WorldInfo) -> None:
        f = msg.mean_flow
        if not self.rejects.check(flow_problem(f.x, f.y, f.z)):
            return
        self.world_info = msg
        if self.rng is None:
            seed = int(self.get_parameter('seed').value)
            # one independent, reproducible stream per (seed, robot, driver): the launcher
            # gives every node of a robot the same ``seed``, so the driver name is mixed in
            base = int(msg.seed) if seed < 0 else seed
            self.rng = driver_generator(base, self.robot_id, self.get_name())
            self.on_world_ready(msg)

    def now(self) -> float:
        """Node clock time (s): sim time under use_sim_time."""
        return self.get_clock().now().nanoseconds * 1e-9

    def ready(self) -> bool:
        """True once ground truth and the world info have arrived."""
        return bool(self.poses) and self.rng is not None

    def on_world_ready(self, info: WorldInfo) -> None:
        """Build the rig with this driver's generator (subclasses may add subscriptions)."""
        if self.sensor:
            self.rig = make_rig(self.sensor, self.rig_params, self.rng)

    def sample(self, t: float) -> None:
        """Publish one reading at time ``t`` (subclasses)."""
        raise NotImplementedError

    def _on_timer(self) -> None:
        now = self.now()
        if not self.ready():
            self.schedule.reset()
            self._ready_since = None
            return
        if self._ready_since is None or now < self._ready_since:
            self._ready_since = now
        if now < self._horizon:
            self._horizon = -math.inf                 # the clock went back: start again
        self._horizon = max(self._horizon, sample_horizon(now, self.truth_histories()))
        for t in self.schedule.due(self._horizon):
            self.pose = self.poses.at(t)
            self.select_truth(t)
            self._sample_guarded(t)

    def select_truth(self, t: float) -> None:
        """Set the subclass's truths to those in force at ``t`` (subclasses with a history)."""

    def truth_histories(self) -> list:
        """The truth streams a reading needs (the pose; subclasses add theirs)."""
        return [self.poses]

    def published(self) -> None:
        """Count one published reading."""
        self.rate_meter.tick()

    def _sim_status(self) -> Tuple[bytes, str, Dict[str, object]]:
        now = self.now()
        since = self.rate_meter.last_t
        rate = self.rate_meter.update(now)
        values = {'rate_hz': f'{rate:.2f}', 'configured_rate_hz': f'{self.sample_rate:.2f}',
                  'published': self.rate_meter.count, 'skipped_samples': self.schedule.skipped,
                  'have_ground_truth': bool(self.poses),
                  'have_world_info': self.world_info is not None}
        if not self.ready():
            return WARN, 'waiting for ground truth and /world/info', values
        full_period = (since is not None and self._ready_since is not None and
                       self._ready_since <= since < now)
        if full_period and rate < RATE_WARN_FRACTION * self.sample_rate:
            return WARN, (f'publishing {rate:.1f} Hz of the configured '
                          f'{self.sample_rate:g} Hz'), values
        return OK, 'simulated', values


def pose_of(msg: Odometry) -> np.ndarray:
    """Return ``[x, y, z, yaw]`` (m, rad, map frame) of a ground-truth Odometry."""
    p = msg.pose.pose.position
    return np.array([p.x, p.y, p.z, yaw_from_quaternion(msg.pose.pose.orientation)])


def finite_or_nan(value: float) -> float:
    """Return ``value`` if finite, else NaN."""
    return value if math.isfinite(value) else math.nan

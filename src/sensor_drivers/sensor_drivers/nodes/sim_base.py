"""Base of the simulated drivers: ground truth, world info, seeded generator, diagnostics."""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import numpy as np
from nav_msgs.msg import Odometry
from plume_msgs.msg import WorldInfo
from rclpy.node import Node

from sensor_drivers.core.sim_models import driver_generator
from sensor_drivers.nodes.common import (LATCHED_QOS, OK, RELIABLE_QOS, WARN, Diagnostics,
                                         RateMeter, robot_id_of, yaw_from_quaternion)


class SimDriverNode(Node):
    """Common part of every ``sim_*_node`` (not instantiated by itself).

    Parameters declared here: ``robot_id`` (str, default: namespace), ``seed`` (int, -1: the
    ``/world/info`` seed; mixed with robot id and driver name), ``rate`` (Hz),
    ``diagnostic_period`` (s).
    """

    default_rate = 10.0

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.declare_parameter('robot_id', '')
        self.declare_parameter('seed', -1)
        self.declare_parameter('rate', self.default_rate)
        self.declare_parameter('diagnostic_period', 1.0)
        self.robot_id = robot_id_of(self)
        self.sample_rate = float(self.get_parameter('rate').value)
        if not self.sample_rate > 0.0:
            raise ValueError(f'{node_name}: parameter rate must be > 0 Hz, got '
                             f'{self.sample_rate}')
        self.pose: Optional[np.ndarray] = None          # x, y, z, yaw
        self.world_info: Optional[WorldInfo] = None
        self.rng: Optional[np.random.Generator] = None
        self.rate_meter = RateMeter()
        self.create_subscription(Odometry, 'ground_truth/odom', self._on_odom, RELIABLE_QOS)
        self.create_subscription(WorldInfo, '/world/info', self._on_info, LATCHED_QOS)
        self.diagnostics = Diagnostics(self, f'{self.robot_id}/{node_name}', 'sim',
                                       float(self.get_parameter('diagnostic_period').value))
        self.diagnostics.add(self._sim_status)
        self.timer = self.create_timer(1.0 / self.sample_rate, self._on_timer)

    def _on_odom(self, msg: Odometry) -> None:
        p = msg.pose.pose.position
        self.pose = np.array([p.x, p.y, p.z, yaw_from_quaternion(msg.pose.pose.orientation)])

    def _on_info(self, msg: WorldInfo) -> None:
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
        return self.pose is not None and self.rng is not None

    def make_model(self, rng: np.random.Generator) -> Any:
        """Build the sensor model from the declared parameters (subclasses).

        Called once with a throw-away generator at construction, so a malformed parameter
        fails at start-up naming the field, and again with the driver's own generator.
        """
        return None

    def validate(self) -> None:
        """Build the model once to check the parameters (end of subclass ``__init__``)."""
        self.make_model(np.random.default_rng(0))

    def on_world_ready(self, info: WorldInfo) -> None:
        """Create the sensor model with this driver's generator."""
        self.model = self.make_model(self.rng)

    def sample(self, t: float) -> None:
        """Publish one reading at time ``t`` (subclasses)."""
        raise NotImplementedError

    def _on_timer(self) -> None:
        if not self.ready():
            return
        self.sample(self.now())

    def published(self) -> None:
        """Count one published reading."""
        self.rate_meter.tick()

    def _sim_status(self) -> Tuple[bytes, str, Dict[str, object]]:
        rate = self.rate_meter.update(self.now())
        values = {'rate_hz': f'{rate:.2f}', 'published': self.rate_meter.count,
                  'have_ground_truth': self.pose is not None,
                  'have_world_info': self.world_info is not None}
        if not self.ready():
            return WARN, 'waiting for ground_truth/odom and /world/info', values
        return OK, 'simulated', values


def finite_or_nan(value: float) -> float:
    """Return ``value`` if finite, else NaN."""
    return value if math.isfinite(value) else math.nan

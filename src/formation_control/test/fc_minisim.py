"""A tiny kinematic test bench for the tracer core (unicycles, analytic plume, ideal radio).

Not a world model: it exists so the core's closed-loop properties (convergence, centring,
dropping a silent robot) can be tested without plume_sim. Wind blows towards -x (upwind = +x),
the time-averaged plume is a Gaussian in y whose width grows downwind of the source.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Set

import numpy as np

from formation_control.core import NeighbourMeasurement, TracerCore, TracerParams
from formation_control.core.behaviours import wrap_angle
from formation_control.core.formation import Formation


def plume(x: float, y: float, source=(10.0, 0.0), peak: float = 1000.0) -> float:
    """Mean concentration of a Gaussian plume downwind (x < x_s) of the source."""
    dx = source[0] - x
    if dx < 0.0:
        return 0.0
    sigma = 0.1 + 0.04 * dx
    return peak * 0.1 / sigma * math.exp(-0.5 * ((y - source[1]) / sigma) ** 2)


class MiniBench:
    """Unicycle robots stepped at ``dt`` with a tracer core each (control every step)."""

    def __init__(self, formation: Formation, params: TracerParams, starts: Dict[str, tuple],
                 rng: np.random.Generator, dt: float = 0.1, source=(10.0, 0.0),
                 wind_sigma: float = 0.05, odour_noise: float = 0.0,
                 finding: Optional[Formation] = None, concentration=None) -> None:
        self.formation = formation
        self.dt = dt
        self.rng = rng
        self.source = source
        self.wind_sigma = wind_sigma
        self.odour_noise = odour_noise
        self.concentration = concentration or (lambda x, y: plume(x, y, source))
        self.pose = {r: np.array(starts[r], dtype=float) for r in formation.robot_ids}
        self.cores = {r: TracerCore(params, r, formation, finding) for r in formation.robot_ids}
        self.shares: Dict[str, dict] = {}
        self.silent: Set[str] = set()
        self.t = 0.0
        self.last_outputs = {}

    def centroid(self, robots=None) -> np.ndarray:
        """Mean (x, y) of the given robots (default: all not silent)."""
        robots = robots or [r for r in self.formation.robot_ids if r not in self.silent]
        return np.mean([self.pose[r][:2] for r in robots], axis=0)

    def step(self) -> None:
        """Sense, control and move every robot once."""
        t = self.t
        for rid, core in self.cores.items():
            if rid in self.silent:
                continue
            x, y, yaw = self.pose[rid]
            wind = wrap_angle(-yaw + self.rng.normal(0.0, self.wind_sigma))
            core.add_wind(wind, 1.0, t)
            c = self.concentration(x, y)
            core.add_odour(max(c + self.rng.normal(0.0, self.odour_noise), 0.0), t)
            core.add_pose(heading=yaw)
            for other, pose in self.pose.items():
                if other == rid or other in self.silent:
                    continue
                d = pose[:2] - self.pose[rid][:2]
                core.add_range(NeighbourMeasurement(other, float(np.hypot(*d)),
                                                    wrap_angle(math.atan2(d[1], d[0]) - yaw),
                                                    0.0, t))
            for share in self.shares.values():
                core.add_share(share, t)
        new_shares = {}
        for rid, core in self.cores.items():
            if rid in self.silent:
                continue
            out = core.step(t)
            self.last_outputs[rid] = out
            new_shares[rid] = out.share
            x, y, yaw = self.pose[rid]
            v, w = out.linear_velocity, out.angular_velocity
            dyaw = w * self.dt
            core.add_odometry(-dyaw * core.params.axle_length / 2 + v * self.dt,
                              dyaw * core.params.axle_length / 2 + v * self.dt, t + self.dt)
            self.pose[rid] = np.array([x + v * math.cos(yaw) * self.dt,
                                       y + v * math.sin(yaw) * self.dt,
                                       wrap_angle(yaw + dyaw)])
        self.shares = new_shares
        self.t += self.dt

    def run(self, duration: float, stop=None) -> None:
        """Step for ``duration`` s or until ``stop(bench)`` is true."""
        end = self.t + duration
        while self.t < end - 1e-9:
            self.step()
            if stop is not None and stop(self):
                return

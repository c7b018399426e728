"""Headless wiring of the single-robot baselines: sensor models in, the core controller out.

The controllers themselves (surge-cast, casting, upwind), their parameters and the dead
reckoning are ROS-free in :mod:`formation_control.core.baselines`, shared with the ROS node
``formation_control.baseline_node``. This module only samples the world for them in the
Monte Carlo harness.
"""

from __future__ import annotations

from typing import Dict, Tuple

from formation_control.core.baselines import BaselineController, DeadReckoning


class BaselineAgent:
    """HeadlessRunner component: one Khepera sensing the world and running a baseline.

    Every ``period`` s it samples the wind sensor (true flow at the robot, true yaw, 7.14
    noise), feeds the true concentration through the odour sensor model and the baseline
    subtractor, integrates the wheel encoders, runs the controller and commands the twist.

    Parameters
    ----------
    name : str
        robot name in the world.
    controller : BaselineController
        the behaviour (:func:`formation_control.core.baselines.make_controller`).
    wind_model, odour_model, baseline :
        ``sensor_drivers.core.sim_models`` objects (``WindSensorModel``,
        ``OdourSensorModel``, ``BaselineSubtractor``).
    wheel_base : float
        m, for dead reckoning (Khepera III 0.0841 m).
    period : float
        s, control period (0.1 s as the tracer's ``control_period``).
    """

    def __init__(self, name: str, controller: BaselineController, wind_model, odour_model,
                 baseline, wheel_base: float = 0.0841, period: float = 0.1) -> None:
        self.name = name
        self.controller = controller
        self.wind_model = wind_model
        self.odour_model = odour_model
        self.baseline = baseline
        self.odometry = DeadReckoning(wheel_base)
        self.period = float(period)
        self.last_command: Tuple[float, float] = (0.0, 0.0)
        self.status: Dict[str, object] = {}

    def step(self, t: float, world) -> None:
        """Sense, decide and command once at sim time ``t`` (s)."""
        pose = world.pose(self.name)
        point = pose[:3].reshape(1, 3)
        flow = world.flow(point)[0]
        wind_direction, _speed = self.wind_model.sample(flow[:2], float(pose[3]))
        raw = self.odour_model.update(float(world.concentration(point)[0]), t)
        odour, _air, _ready = self.baseline.update(raw, t)
        odo = self.odometry.update(*world.wheel_increments(self.name))
        v, omega = self.controller.step(t, wind_direction, odour, odo)
        world.command_twist(self.name, v, omega)
        self.last_command = (v, omega)
        self.status = {'mode': self.controller.mode, 'odour': odour}

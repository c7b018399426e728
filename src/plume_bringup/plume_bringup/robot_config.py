"""How a robot of a mission is configured: its nodes' parameter values and its controller.

ROS-free. The launcher gives each robot's nodes the mission's parameter files and a generated
per-robot file; :func:`node_values` resolves them for one node as rcl would, and
:func:`make_controller` builds the robot's controller (the nodes' own ROS-free halves) from
them. The headless runner and the bag analysis both configure robots here.
"""

from __future__ import annotations

import pathlib
from typing import Any, Dict, List, Sequence

from formation_control.controller import TracerController
from formation_control.core.baselines import BaselineRunner
from plume_bringup import params as param_files
from plume_bringup.events import TRACER_ROLES
from plume_bringup.launcher import parameter_sources
from plume_bringup.mission import Mission, RobotSpec
from range_follower.controllers import FollowerController, LeaderController


def robot_parameter_sources(mission: Mission, robot: RobotSpec, seed: int) -> List[Any]:
    """Return the parameter documents a robot's nodes are started with, in order."""
    return parameter_sources(mission, robot, seed, pathlib.Path('devices'))


def node_values(sources: Sequence[Any], robot: RobotSpec, node: str) -> Dict[str, Any]:
    """Return the values the parameter files give node ``node`` of ``robot``."""
    return param_files.node_parameters(sources, f'/{robot.name}', node)


def make_controller(mission: Mission, robot: RobotSpec, sources: Sequence[Any]):
    """Return the controller of ``robot``'s role, built as its node builds it (None: passive).

    The controllers are the nodes' own ROS-free halves (``formation_control.controller``,
    ``range_follower.controllers``, ``formation_control.core.baselines``).
    """
    if robot.role in TRACER_ROLES:
        return TracerController(node_values(sources, robot, 'tracer'), robot.name,
                                where=f'/{robot.name}/tracer')
    if robot.role == 'follower':
        return FollowerController(node_values(sources, robot, 'follower'), robot.name)
    if robot.role == 'leader':
        return LeaderController(node_values(sources, robot, 'leader'), robot.name)
    if robot.role == 'baseline':
        return BaselineRunner.from_parameters(node_values(sources, robot, 'baseline'),
                                              robot.name)
    return None

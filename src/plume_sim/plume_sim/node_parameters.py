"""The world node's ROS parameters, ROS-free: name -> default (the default's type is the type).

:class:`plume_sim.world_node.WorldNode` declares exactly these; a mission loader can check a
parameter set against them without ROS. The launcher sets ``world_file`` (the resolved world
set-up it writes, :mod:`plume_sim.core.setup`), ``seed``, ``time_step``, ``real_time_factor``,
``control_periods`` and ``start_clock_subscribers`` from the mission. Units: s; string lists
hold ``['']`` for "none" (ROS cannot type an empty list).
"""

from __future__ import annotations

from typing import Any, Dict

WORLD_NODE_PARAMETERS: Dict[str, Any] = {
    'world_file': '',               # world set-up YAML: name, seed, world, robots, events
    'scenario': 'wind_tunnel',      # scenario without a world file
    'robots': [''],                 # extra 'name platform x y z yaw' robot specs
    'seed': -1,                     # -1: the world file's seed (or 1)
    'time_step': 0.0,               # s, 0 = the world file's (scenario's)
    'real_time_factor': 1.0,        # 0 = lockstep, as fast as the controllers allow
    'odometry_period': 0.1,         # s
    'wheel_encoder_period': 0.1,    # s
    'filament_period': 0.1,         # s
    'marker_period': 0.5,           # s
    'command_timeout': 0.5,         # s without a command -> stop
    'max_wall_per_callback': 0.05,  # s of wall time per timer callback
    'sync_lead': 0.25,              # s, lockstep lead over the slowest controller
    'sync_timeout': 2.0,            # s, lockstep wait before stepping anyway
    'control_periods': [''],        # 'robot:seconds' of each controller (lockstep)
    'start_clock_subscribers': 0,   # hold t = 0 until this many /clock subscribers
    'start_timeout': 60.0,          # s of wall time to wait for them
}

__all__ = ['WORLD_NODE_PARAMETERS']

"""Walls for the robots: vehicles stay inside the arena (ROS-free).

The filament plume is confined to the arena (its filaments leave or are reflected at the
walls); the vehicles get walls too. :func:`confine` runs after every vehicle's step: a body
whose footprint (its ``radius``) would cross a side wall is put back against it and the
velocity component into the wall is removed, as a robot pushing against a wall stays where
it is (its wheels may still turn: the encoders count what the wheels did). Only the
horizontal walls are enforced here; vertical limits belong to the platforms (the traversing
system's height range, a vehicle's depth).
"""

from __future__ import annotations

from typing import Iterable, Sequence, Tuple

import numpy as np


def inside_bounds(arena: Tuple[Sequence[float], Sequence[float]], radius: float
                  ) -> Tuple[float, float, float, float]:
    """Return (min_x, min_y, max_x, max_y) reachable by the centre of a body of ``radius``.

    Parameters
    ----------
    arena : tuple
        ``(min, max)`` corners of the arena, m (x, y, z each).
    radius : float
        Body radius, m; a body wider than the arena is centred on it.

    Returns
    -------
    tuple of float
        m.
    """
    lo, hi = np.asarray(arena[0], float), np.asarray(arena[1], float)
    r = max(float(radius), 0.0)
    x0, x1 = lo[0] + r, hi[0] - r
    y0, y1 = lo[1] + r, hi[1] - r
    if x0 > x1:
        x0 = x1 = 0.5 * (lo[0] + hi[0])
    if y0 > y1:
        y0 = y1 = 0.5 * (lo[1] + hi[1])
    return x0, y0, x1, y1


def confine(vehicles: Iterable, arena: Tuple[Sequence[float], Sequence[float]]) -> list:
    """Keep every vehicle's footprint inside the arena's side walls.

    Parameters
    ----------
    vehicles : iterable
        Objects with ``x``, ``y``, ``radius`` and a ``_velocity`` array (vx, vy, vz, yaw
        rate), as :class:`plume_sim.core.vehicles.Vehicle`.
    arena : tuple
        ``(min, max)`` corners, m.

    Returns
    -------
    list of str
        Names of the vehicles that touched a wall in this step.
    """
    touched = []
    reachable = {}                  # radius -> inside_bounds (computed once per body size)
    for vehicle in vehicles:
        bounds = reachable.get(vehicle.radius)
        if bounds is None:
            bounds = reachable[vehicle.radius] = inside_bounds(arena, vehicle.radius)
        x0, y0, x1, y1 = bounds
        x = min(max(vehicle.x, x0), x1)
        y = min(max(vehicle.y, y0), y1)
        if x != vehicle.x or y != vehicle.y:
            velocity = getattr(vehicle, '_velocity', None)
            if velocity is not None:
                if x != vehicle.x:
                    velocity[0] = 0.0
                if y != vehicle.y:
                    velocity[1] = 0.0
            vehicle.x, vehicle.y = x, y
            touched.append(getattr(vehicle, 'name', ''))
    return touched

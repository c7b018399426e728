"""Headless runner: steps components (sensor models, controllers) and the world in sim time.

No DDS: one process, deterministic given the world seed and the components' own seeds. A
component is any object with a ``period`` (s) and a ``step(t, world)`` method; the runner calls
each at its own rate (on the first world step at or after each due time: a
:class:`~plume_sim.core.schedule.Schedule`, the world node's own), then advances the world by
one step. This is what Monte Carlo evaluation drives.
"""

from __future__ import annotations

from typing import Callable, List, Optional

from plume_sim.core.schedule import Schedule
from plume_sim.core.world import World


class HeadlessRunner:
    """Run a :class:`World` with periodic components, faster than real time.

    Parameters
    ----------
    world : World
        the world to step.
    """

    def __init__(self, world: World) -> None:
        self.world = world
        self.components: List[object] = []
        self._schedules: List[Schedule] = []

    def add(self, component, first: Optional[float] = None) -> None:
        """Add a component with ``period`` (s, > 0) and ``step(t, world)``.

        It is first called at the world's current time, or on the first step at or after
        ``first`` (s) if given: a ROS timer of period P created at t = 0 first fires at P.

        Raises
        ------
        ValueError
            if the component has no positive ``period`` or no ``step`` method.
        """
        period = getattr(component, 'period', None)
        if not isinstance(period, (int, float)) or not period > 0:
            raise ValueError(f'component {component!r}: period must be a positive number of '
                             f'seconds, got {period!r}')
        if not callable(getattr(component, 'step', None)):
            raise ValueError(f'component {component!r} has no step(t, world) method')
        self.components.append(component)
        self._schedules.append(Schedule(period, self.world.t if first is None else first))

    def run(self, until_t: float, stop: Optional[Callable[[World], bool]] = None) -> float:
        """Step until the world time reaches ``until_t`` (s) or ``stop(world)`` is true.

        Returns
        -------
        float
            the world time when the run ended (s).
        """
        world = self.world
        eps = 1e-9 * max(1.0, world.dt)
        while world.t < until_t - eps:
            if stop is not None and stop(world):
                break
            t = world.t
            for component, schedule in zip(self.components, self._schedules):
                if schedule.due(t):        # on the component's own grid (no drift, no bursts)
                    component.step(t, world)
            world.step()
        return world.t

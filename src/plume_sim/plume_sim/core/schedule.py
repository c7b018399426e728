"""Periodic outputs on a fixed-step clock (ROS-free): fire on the first step at or after each
due time.

The world node publishes its ground truth (odometry, wheel increments, filaments, markers) at
sim-time periods that are not multiples of the world step; the headless runner
(``plume_bringup.runner``) hands the same outputs to its components. Both use
:class:`Schedule`, so the two fire on exactly the same steps: due times lie on the grid
``start + k * period`` (no drift, no bursts after a long step), and a call at ``t`` fires if a
due time ``<= t`` has not fired yet.
"""

from __future__ import annotations

import math

#: s, tolerance of "at or after" (world time is a multiple of the step in floating point)
EPSILON = 1e-9


class Schedule:
    """Fire at a sim-time period on the first step at or after each due time.

    Parameters
    ----------
    period : float
        s, time between due times; ``<= 0`` never fires.
    start : float
        s, the first due time (0: fires on the first call; a ROS timer created at t = 0
        first fires at ``period``).
    """

    def __init__(self, period: float, start: float = 0.0) -> None:
        self.period = float(period)
        self.start = float(start)
        if not (math.isfinite(self.period) and math.isfinite(self.start)):
            raise ValueError(f'Schedule: period and start must be finite, got {period!r}, '
                             f'{start!r}')
        self._k = 0                       # index of the next due time on the grid
        self._next = self._due_time()     # s, start + k period (inf: never fires)

    def _due_time(self) -> float:
        if self.period <= 0:
            return math.inf
        return self.start + self._k * self.period

    @property
    def next(self) -> float:
        """s, the next due time (``inf`` for a schedule that never fires)."""
        return self._next

    def due(self, t: float) -> bool:
        """Return True (and move to the first due time after ``t``) if one is reached at ``t``.

        Parameters
        ----------
        t : float
            s, the current step's time.
        """
        if t + EPSILON < self._next or self.period <= 0:
            return False
        # the first grid index strictly after t (within the tolerance)
        self._k = max(self._k + 1,
                      math.floor((t + EPSILON - self.start) / self.period) + 1)
        self._next = self._due_time()
        return True


__all__ = ['EPSILON', 'Schedule']

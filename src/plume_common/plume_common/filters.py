"""Small signal filters shared by the controllers."""

from __future__ import annotations

import math
from collections import deque
from typing import Deque, Optional, Tuple


class SlidingMaxFilter:
    """Maximum of the last N odour samples (17.1.1), or over the last ``window`` s (24.1).

    The count form keeps the N most recent samples whatever their age (the Kheperas' filter,
    N = 5 in the tunnel, 50 in Webots); the time form keeps the samples of the half-open
    window ``(t - window, t]`` (4 s on the marine vehicles' odour or freshness, 24.1), where
    ``t`` is the time of the query, so the value ages out when the samples stop.

    An empty filter (no sample yet, or none left in the time window) has the value NaN, not
    0: "no measurement" must not read as "no odour". The follower then relays no odour in its
    ranging request and a tracer leaves its own value out of the class means (17.1.1), as it
    already does for a team mate's missing share. Non-finite samples are ignored.

    Parameters
    ----------
    samples : int
        N, number of most recent samples kept; used when ``window`` is 0.
    window : float
        Window length in s; 0 selects the sample-count form.

    Raises
    ------
    ValueError
        ``window`` is negative, or 0 with ``samples`` < 1.
    """

    def __init__(self, samples: int = 5, window: float = 0.0) -> None:
        if window < 0.0 or not math.isfinite(window):
            raise ValueError(f'window: must be >= 0 s, got {window}')
        if window == 0.0 and samples < 1:
            raise ValueError(f'samples: max filter needs samples >= 1 or window > 0, '
                             f'got {samples}')
        self.samples = int(samples)
        self.window = float(window)
        self._count = 0
        self._latest_t: Optional[float] = None
        # (sample number, t, value) with values strictly decreasing from the front: the front
        # is the maximum of what is still in the window
        self._kept: Deque[Tuple[int, float, float]] = deque()

    def update(self, value: float, t: float) -> float:
        """Add one sample and return the maximum.

        Parameters
        ----------
        value : float
            Sample (sensor units); a non-finite value is ignored.
        t : float
            Time of the sample (s), not decreasing from call to call.

        Returns
        -------
        float
            The maximum after this sample, as :meth:`value` at ``t``.
        """
        value, t = float(value), float(t)
        if math.isfinite(value):
            while self._kept and self._kept[-1][2] <= value:
                self._kept.pop()
            self._kept.append((self._count, t, value))
            self._count += 1
            self._latest_t = t
        return self.value(t)

    def value(self, t: Optional[float] = None) -> float:
        """Return the maximum, NaN when the filter is empty.

        Parameters
        ----------
        t : float, optional
            Time of the query (s); the time form drops the samples at or before
            ``t - window``. Default: the time of the latest sample. Ignored by the count form.

        Returns
        -------
        float
            The maximum of the kept samples, or NaN.
        """
        if self.window > 0.0:
            now = self._latest_t if t is None else float(t)
            while self._kept and self._kept[0][1] <= now - self.window:
                self._kept.popleft()
        else:
            while self._kept and self._kept[0][0] <= self._count - 1 - self.samples:
                self._kept.popleft()
        return self._kept[0][2] if self._kept else math.nan

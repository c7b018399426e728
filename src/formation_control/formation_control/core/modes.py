"""The tracer's mode machine (thesis 19.1-19.7), ROS-free.

A tracer is parked until it smells the plume, then finds (19.1), traces (17) or traces without
wind (19.4); tracing ends in a source declaration (19.2) when the front robots persistently
smell much less than the back ones; the operator can stop, park or switch it (SetMode).
:class:`ModeMachine` holds the mode and applies these rules; :class:`SourceDeclaration` is the
test of 19.2.
"""

from __future__ import annotations

import collections
import math
from typing import Deque, Tuple

import numpy as np

# Modes, identical to plume_msgs/TracerStatus MODE_* (kept numeric so the core stays ROS-free).
MODE_PARKED = 0
MODE_FINDING = 1
MODE_TRACING = 2
MODE_WINDLESS = 3
MODE_SOURCE_DECLARED = 4
MODE_STOPPED = 5
MODE_NAMES = {MODE_PARKED: 'parked', MODE_FINDING: 'finding', MODE_TRACING: 'tracing',
              MODE_WINDLESS: 'windless', MODE_SOURCE_DECLARED: 'source_declared',
              MODE_STOPPED: 'stopped'}
MODE_BY_NAME = {name: mode for mode, name in MODE_NAMES.items()}
#: modes in which the formation moves
MOVING_MODES = (MODE_FINDING, MODE_TRACING, MODE_WINDLESS)


class SourceDeclaration:
    """Source declaration test (19.2): c_f << c_b persistently over a time window."""

    def __init__(self) -> None:
        self._samples: Deque[Tuple[float, float, float]] = collections.deque()

    def clear(self) -> None:
        """Forget the window (no front/back means, or the mode was switched)."""
        self._samples.clear()

    def update(self, t: float, front: float, back: float, window: float, ratio: float,
               min_back: float) -> bool:
        """Add the class means c_f, c_b at ``t`` (s); return True when the source is found.

        Parameters
        ----------
        t : float
            s, time of the control cycle.
        front, back : float
            Mean max-filtered odour of the front and back robots (sensor units); NaN clears
            the window.
        window : float
            s, minimum duration the means must cover.
        ratio : float
            Declare when mean c_f < ``ratio`` * mean c_b over the window.
        min_back : float
            Mean c_b must be at least this (sensor units).

        Returns
        -------
        bool
            True when the window is covered and its means satisfy the test.
        """
        if not (math.isfinite(front) and math.isfinite(back)):
            self._samples.clear()
            return False
        self._samples.append((t, front, back))
        # keep one sample at or before the window start, so the window is fully covered
        while len(self._samples) >= 2 and self._samples[1][0] <= t - window:
            self._samples.popleft()
        if t - self._samples[0][0] < window:
            return False
        mean_front = float(np.mean([f for _, f, _ in self._samples]))
        mean_back = float(np.mean([b for _, _, b in self._samples]))
        return mean_back >= min_back and mean_front < ratio * mean_back


class ModeMachine:
    """Mode of one tracer and the rules that change it.

    Parameters
    ----------
    initial_mode : str
        'tracing', 'finding' or 'windless': the mode requested at start.
    park_until_odour : bool
        Parked until the first odour above the parked threshold (finding never parks).
    finding_available : bool
        A finding formation exists (19.1); required for the finding mode.

    Raises
    ------
    ValueError
        When the tracer starts in the finding mode without a finding formation.
    """

    def __init__(self, initial_mode: str, park_until_odour: bool,
                 finding_available: bool) -> None:
        self.finding_available = finding_available
        self.mode = MODE_PARKED
        #: the mode a parked tracer enters once it smells the plume
        self.requested = MODE_BY_NAME[initial_mode]
        if not park_until_odour or self.requested == MODE_FINDING:
            self.mode = self.requested
        if self.mode == MODE_FINDING and not finding_available:
            raise ValueError('initial_mode: finding needs a finding formation '
                             '(parameter finding_formation_file)')
        self.source_declared = False
        self.declaration = SourceDeclaration()

    @property
    def moving(self) -> bool:
        """True in the modes in which the formation moves."""
        return self.mode in MOVING_MODES

    def update(self, peak: float, parked_threshold: float, finding_threshold: float) -> int:
        """Apply the odour transitions for the highest team odour ``peak``; return the mode.

        Parked -> the requested mode above ``parked_threshold``; finding -> tracing above
        ``finding_threshold`` (19.1: plume found).
        """
        if self.mode == MODE_PARKED and peak > parked_threshold:
            self.mode = self.requested
        if self.mode == MODE_FINDING and peak > finding_threshold:
            self.mode = MODE_TRACING  # 19.1: plume found, switch to tracing
        return self.mode

    def check_declaration(self, t: float, front: float, back: float, window: float,
                          ratio: float, min_back: float) -> bool:
        """Run the declaration test (19.2); declare the source and stop when it holds.

        Arguments as :meth:`SourceDeclaration.update`; returns True once declared.
        """
        if self.declaration.update(t, front, back, window, ratio, min_back):
            self.source_declared = True
            self.mode = MODE_SOURCE_DECLARED
        return self.source_declared

    def request(self, mode: int, windless_available: bool = True) -> Tuple[bool, str]:
        """Switch the mode on request (SetMode service); return (accepted, message).

        Parameters
        ----------
        mode : int
            One of MODE_*; source_declared cannot be requested.
        windless_available : bool
            False for a marine leader, which has no windless tracing.

        Returns
        -------
        tuple of (bool, str)
            Whether the mode was switched, and why not or to what.
        """
        if mode not in MODE_NAMES:
            return False, f'unknown mode {mode}'
        if mode == MODE_SOURCE_DECLARED:
            return False, 'source_declared is a result of the tracer, not a request'
        if mode == MODE_FINDING and not self.finding_available:
            return False, 'finding needs a finding formation (finding_formation_file)'
        if mode == MODE_WINDLESS and not windless_available:
            return False, 'windless tracing is not defined for the marine leader'
        if mode in (MODE_TRACING, MODE_WINDLESS):
            self.declaration.clear()
            self.source_declared = False
        if mode == MODE_PARKED:
            self.requested = MODE_TRACING if self.mode == MODE_PARKED else self.mode
        self.mode = mode
        return True, f'mode set to {MODE_NAMES[mode]}'

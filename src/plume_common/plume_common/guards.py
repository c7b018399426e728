"""Input guards shared by every node: plausibility checks and counted rejects (ROS-free).

The rule at every boundary of the graph (docs/threat_model.md): a message is checked before
it touches a controller, filter or model; a message that fails is *dropped and counted by
reason*, never used and never allowed to raise out of a callback. The counts reach
``/diagnostics`` through :func:`plume_common.diagnostics.reject_task` (WARN when the reject
rate over the last diagnostics period exceeds a threshold).

- :class:`RejectCounter`: accepted/rejected counts per reason, and the rate over a window;
- :func:`finite`, :func:`finite_sequence`: every value a finite float;
- :func:`in_range`: finite and within closed bounds;
- :func:`vector3`: a configured 3-vector as a finite array, or a ValueError naming the field;
- :func:`stamp_problem`: the reason a stamp is unusable (future beyond a tolerance, older than
  an expiry, not finite), or ``None``; :func:`message_stamp_problem` the same for a received
  message, where a zero stamp means "unstamped";
- :data:`SALINITY_BOUNDS`: the plausible salinity of any probe;
- :func:`guard`: wrap a callback so that an exception is logged, counted and swallowed.
"""

from __future__ import annotations

import math
import traceback
from collections import Counter
from typing import Any, Callable, Dict, Iterable, Optional

import numpy as np


def finite(*values: Any) -> bool:
    """True when every value converts to a finite float (bools and ints included)."""
    return finite_sequence(values)


def finite_sequence(values: Iterable[Any]) -> bool:
    """True when every element of ``values`` is a finite number (an empty sequence is)."""
    isfinite = math.isfinite
    try:
        for value in values:
            try:
                if not isfinite(value):         # a number: what float(value) would give
                    return False
            except TypeError:                   # not a number itself (a numeric string)
                if not isfinite(float(value)):
                    return False
        return True
    except (TypeError, ValueError, OverflowError):
        return False


def in_range(value: Any, low: float, high: float) -> bool:
    """True when ``value`` is finite and ``low <= value <= high``."""
    return finite(value) and low <= float(value) <= high


def vector3(value: Any, name: str) -> np.ndarray:
    """Return ``value`` as a finite float array of shape (3,); else ValueError naming ``name``."""
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be 3 finite numbers, got {value!r}') from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f'{name} must be 3 finite numbers, got {value!r}')
    return arr


def stamp_problem(stamp: float, now: float, future_tolerance: float = 1.0,
                  expiry: Optional[float] = None) -> Optional[str]:
    """Return why ``stamp`` (s) is unusable at ``now`` (s, same clock), or ``None``.

    Parameters
    ----------
    stamp, now : float
        The message's stamp and the receiver's clock (sim time under ``use_sim_time``).
    future_tolerance : float
        s a stamp may lie ahead of ``now`` (clock skew between hosts, one publish period).
    expiry : float, optional
        s after which a stamp is too old to use; ``None`` accepts any age.

    Returns
    -------
    str or None
        ``'stamp_not_finite'``, ``'stamp_future'``, ``'stamp_stale'`` or ``None``.
    """
    if not finite(stamp, now):
        return 'stamp_not_finite'
    if stamp > now + future_tolerance:
        return 'stamp_future'
    if expiry is not None and now - stamp > expiry:
        return 'stamp_stale'
    return None


def message_stamp_problem(stamp: float, now: float, future_tolerance: float = 1.0,
                          expiry: Optional[float] = None) -> Optional[str]:
    """Return why a received message's stamp is unusable, or ``None`` (see :func:`stamp_problem`).

    A zero stamp is an unstamped message (a test publisher, a hand-written command): the
    receiver uses its own reception time, and the stamp is not judged.
    """
    if stamp == 0.0:
        return None
    return stamp_problem(stamp, now, future_tolerance, expiry)


#: ppt, the salinity any probe could report (fresh water near 0, sea water 30-40, brine < 100;
#: a little below 0 for a calibration offset)
SALINITY_BOUNDS = (-10.0, 100.0)


class RejectCounter:
    """Counts of accepted and rejected inputs, rejects by reason.

    :meth:`window` returns the reject count and the reject fraction since its previous call,
    which is what the diagnostics task reports per period.
    """

    def __init__(self) -> None:
        self.accepted = 0
        self.rejected: Counter = Counter()
        self._window_accepted = 0
        self._window_rejected = 0

    def accept(self) -> None:
        """Count one accepted input."""
        self.accepted += 1
        self._window_accepted += 1

    def reject(self, reason: str) -> None:
        """Count one rejected input with its ``reason`` (short snake_case, e.g. ``range_nan``)."""
        self.rejected[reason] += 1
        self._window_rejected += 1

    def check(self, reason: Optional[str]) -> bool:
        """Count ``reason`` as a reject, or an accept when it is ``None``; True when accepted."""
        if reason is None:
            self.accept()
            return True
        self.reject(reason)
        return False

    @property
    def total_rejected(self) -> int:
        """Rejects of every reason."""
        return sum(self.rejected.values())

    def window(self) -> tuple:
        """Return ``(rejects, reject_fraction)`` since the previous call and start a new one."""
        rejects, accepts = self._window_rejected, self._window_accepted
        self._window_rejected = self._window_accepted = 0
        total = rejects + accepts
        return rejects, (rejects / total if total else 0.0)

    def as_dict(self) -> Dict[str, int]:
        """``{'accepted': n, 'rejected': n, 'rejected_<reason>': n, ...}`` (for diagnostics)."""
        out = {'accepted': self.accepted, 'rejected': self.total_rejected}
        out.update({f'rejected_{reason}': n for reason, n in sorted(self.rejected.items())})
        return out


def guard(callback: Callable[..., Any], counter: RejectCounter,
          log: Callable[[str], None], name: Optional[str] = None) -> Callable[..., Any]:
    """Wrap ``callback`` so that an exception is logged, counted and swallowed.

    The count's reason is ``exception_<name>`` (``name`` defaults to the callback's
    ``__name__``); ``log`` receives the traceback's last line and the exception (the caller
    throttles it). Exceptions that end a program (``KeyboardInterrupt``, ``SystemExit``) pass.
    """
    label = name or getattr(callback, '__name__', 'callback')

    def guarded(*args: Any, **kwargs: Any) -> Any:
        try:
            return callback(*args, **kwargs)
        except Exception as error:  # noqa: BLE001 - the point: nothing escapes the executor
            counter.reject(f'exception_{label}')
            where = traceback.extract_tb(error.__traceback__)[-1]
            log(f'{label}: {type(error).__name__}: {error} '
                f'({where.filename.rsplit("/", 1)[-1]}:{where.lineno})')
            return None

    guarded.__name__ = label
    guarded.__wrapped__ = callback
    return guarded

"""``builtin_interfaces/Time`` stamps <-> seconds (float)."""

from __future__ import annotations

from typing import Any

from builtin_interfaces.msg import Time as TimeMsg

NANOSECONDS_PER_SECOND = 1_000_000_000


def seconds(stamp: Any) -> float:
    """Return a stamp as seconds.

    Parameters
    ----------
    stamp : Any
        builtin_interfaces/Time (or anything with ``sec`` and ``nanosec``).

    Returns
    -------
    float
        ``sec + 1e-9 nanosec`` in s.
    """
    return stamp.sec + stamp.nanosec * 1e-9


def to_time_msg(t: float) -> TimeMsg:
    """Return seconds as a builtin_interfaces/Time, rounded to the nearest nanosecond.

    The rounding is done on the whole count of nanoseconds, so a time just below a whole
    second carries into ``sec`` (1.9999999999 s is 2 s, 0 ns) and a negative time has
    ``sec < 0`` with ``0 <= nanosec < 1e9`` (-0.25 s is sec -1, nanosec 750000000).

    Parameters
    ----------
    t : float
        Time in s.

    Returns
    -------
    builtin_interfaces.msg.Time
        The stamp.
    """
    ns = int(round(t * 1e9))
    return TimeMsg(sec=ns // NANOSECONDS_PER_SECOND, nanosec=ns % NANOSECONDS_PER_SECOND)

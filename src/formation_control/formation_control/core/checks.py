"""Plausibility checks of the tracers' inputs (ROS-free): each returns a reject reason or None.

The rule at every input of a controller (docs/threat_model.md): a reading or a team mate's
share is checked before it touches a filter, the neighbourhood or a control law; one that
fails is dropped, and its reason (short snake_case, e.g. ``range_not_finite``) is counted in
the controller's :class:`plume_common.guards.RejectCounter`. The bounds below are far beyond
anything the sensors or the arenas produce; they catch corrupted and hostile values (inf,
1e30, a negative range), not merely unusual ones. A plausible lie inside the bounds is not
detectable here: that needs authentication of the sender (SROS2), not content checks.

The same checks serve the formation tracer, the baselines and (for the radio shares) the
Part III leaders of ``range_follower``.
"""

from __future__ import annotations

import math
from typing import AbstractSet, Any, Optional

from plume_common import guards
from plume_common.guards import finite, finite_sequence, in_range, SALINITY_BOUNDS

#: sensor units: |odour| above this is no reading of any board (12-bit ADC counts, ppm, the
#: simulated concentration of 7.17 stay orders of magnitude below)
ODOUR_BOUND = 1.0e6
#: m: an IR range-and-bearing measurement or a shared range beyond this is corrupt
RANGE_BOUND = 100.0
#: m: |coordinate| of a map position (GPS on the local tangent plane, arenas, lakes)
POSITION_BOUND = 1.0e5
#: rad: |angle| of a direction, bearing or heading (the messages use (-pi, pi])
ANGLE_BOUND = 2.0 * math.pi
#: rad: |elevation| of a range-and-bearing measurement
ELEVATION_BOUND = 0.5 * math.pi + 1e-6
#: m/s: wind or current speed
SPEED_BOUND = 100.0
#: m: wheel travel of one encoder message (a Khepera drives < 1 m/s)
WHEEL_INCREMENT_BOUND = 1.0
#: ppt: salinity (sea water ~35 ppt)
#: dimensionless: a shared scale factor s_cw
SCALE_BOUND = 1.0e3
#: neighbour entries a share may carry (a formation has a handful of robots)
MAX_SHARE_ENTRIES = 64
#: s a message stamp may lie ahead of the receiver's clock
FUTURE_TOLERANCE = 1.0
#: s after which a stamped sensor message is too old to use
SENSOR_EXPIRY = 5.0


def message_stamp_problem(stamp: float, now: float, expiry: Optional[float] = SENSOR_EXPIRY,
                          future_tolerance: float = FUTURE_TOLERANCE) -> Optional[str]:
    """Return why a message stamp (s) is unusable at ``now`` (s), or None (0 = unstamped).

    :func:`plume_common.guards.message_stamp_problem` with the controllers' limits.
    """
    return guards.message_stamp_problem(stamp, now, future_tolerance, expiry)


def wind_problem(direction: Any, speed: Any = math.nan, variance: Any = 0.0) -> Optional[str]:
    """Check an anemometer reading: direction (rad), speed (m/s, NaN = not measured)."""
    if isinstance(direction, float) and isinstance(speed, float) and \
            isinstance(variance, float) and abs(direction) <= ANGLE_BOUND and \
            (speed != speed or 0.0 <= speed <= SPEED_BOUND) and 0.0 <= variance < math.inf:
        return None                 # the common reading (NaN fails every bound) at once
    if not finite(direction):
        return 'wind_not_finite'
    if abs(float(direction)) > ANGLE_BOUND:
        return 'wind_out_of_range'
    if not _is_nan(speed):
        if not finite(speed):
            return 'wind_not_finite'
        if not 0.0 <= float(speed) <= SPEED_BOUND:
            return 'wind_out_of_range'
    if not finite(variance) or float(variance) < 0.0:
        return 'wind_variance_invalid'
    return None


def _is_nan(value: Any) -> bool:
    """True for a NaN float (a field that carries no value)."""
    try:
        return math.isnan(float(value))
    except (TypeError, ValueError):
        return False


def odour_problem(value: Any, name: str = 'odour') -> Optional[str]:
    """Check an odour (or freshness) sample, sensor units."""
    if isinstance(value, float) and abs(value) <= ODOUR_BOUND:
        return None                 # the common sample (NaN and inf fail the bound) at once
    if not finite(value):
        return f'{name}_not_finite'
    if abs(float(value)) > ODOUR_BOUND:
        return f'{name}_out_of_range'
    return None


def salinity_problem(salinity: Any) -> Optional[str]:
    """Check a salinity sample (ppt)."""
    if not finite(salinity):
        return 'salinity_not_finite'
    if not in_range(salinity, *SALINITY_BOUNDS):
        return 'salinity_out_of_range'
    return None


def wheels_problem(left: Any, right: Any) -> Optional[str]:
    """Check the wheel travel (m) of one encoder message."""
    if isinstance(left, float) and isinstance(right, float) and \
            abs(left) <= WHEEL_INCREMENT_BOUND and abs(right) <= WHEEL_INCREMENT_BOUND:
        return None                 # the common message (NaN and inf fail the bound) at once
    if not finite(left, right):
        return 'wheels_not_finite'
    if max(abs(float(left)), abs(float(right))) > WHEEL_INCREMENT_BOUND:
        return 'wheels_out_of_range'
    return None


def range_problem(range_m: Any, bearing: Any, elevation: Any = 0.0) -> Optional[str]:
    """Check one range (m), bearing and elevation (rad) of the IR board."""
    if isinstance(range_m, float) and isinstance(bearing, float) and \
            isinstance(elevation, float) and 0.0 <= range_m <= RANGE_BOUND and \
            abs(bearing) <= ANGLE_BOUND and abs(elevation) <= ELEVATION_BOUND:
        return None                 # the common reading (NaN and inf fail the bounds) at once
    if not finite(range_m, bearing, elevation):
        return 'range_not_finite'
    if not (0.0 <= float(range_m) <= RANGE_BOUND and abs(float(bearing)) <= ANGLE_BOUND
            and abs(float(elevation)) <= ELEVATION_BOUND):
        return 'range_out_of_range'
    return None


def position_problem(*coordinates: Any) -> Optional[str]:
    """Check map coordinates (m)."""
    if not finite(*coordinates):
        return 'position_not_finite'
    if any(abs(float(c)) > POSITION_BOUND for c in coordinates):
        return 'position_out_of_range'
    return None


def heading_problem(heading: Any) -> Optional[str]:
    """Check a heading (rad, map frame)."""
    if not finite(heading):
        return 'heading_not_finite'
    if abs(float(heading)) > ANGLE_BOUND:
        return 'heading_out_of_range'
    return None


def speed_problem(speed: Any) -> Optional[str]:
    """Check a vehicle's own speed (m/s, e.g. the surge of navigation/odom)."""
    if not finite(speed):
        return 'speed_not_finite'
    if abs(float(speed)) > SPEED_BOUND:
        return 'speed_out_of_range'
    return None


def _optional_odour(value: Any) -> bool:
    """Return True for NaN (no value) or a finite odour within the bound."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        return False
    return math.isnan(value) or (math.isfinite(value) and abs(value) <= ODOUR_BOUND)


def _plain_share_ok(share: Any) -> bool:
    """True for the common share, floats within every bound of :func:`share_problem`.

    A quick pass over the value checks of :func:`share_problem` for floats only (a float
    within closed bounds is finite; NaN fails every comparison); False sends the share
    through the full checks, which name the problem (or accept an unusual but valid share).
    """
    for r in share.neighbour_ranges:
        if not (isinstance(r, float) and 0.0 <= r <= RANGE_BOUND):
            return False
    for value in (share.max_filtered_odour, share.relayed_odour):   # NaN: no value
        if not (isinstance(value, float) and (value != value or abs(value) <= ODOUR_BOUND)):
            return False
    position = share.position
    if not (isinstance(position, tuple) and len(position) == 3):
        return False
    for c in position:
        if not (isinstance(c, float) and abs(c) <= POSITION_BOUND):
            return False
    heading, scale = share.heading, share.crosswind_scale
    return isinstance(heading, float) and abs(heading) <= ANGLE_BOUND and \
        isinstance(scale, float) and 0.0 <= scale <= SCALE_BOUND


def share_problem(share: Any, members: Optional[AbstractSet[str]] = None) -> Optional[str]:
    """Check a team mate's share (a :class:`~formation_control.core.records.Share`).

    Parameters
    ----------
    share : Share
        The record (``neighbour_ids`` and ``neighbour_ranges`` sequences).
    members : set of str, optional
        The robots of the formation; a sender outside it is ``share_foreign_id``.

    Returns
    -------
    str or None
        The reject reason, or None when the share may be used.
    """
    sender = str(share.robot_id)
    if not sender:
        return 'share_no_id'
    if members is not None and sender not in members:
        return 'share_foreign_id'
    ids, ranges = share.neighbour_ids, share.neighbour_ranges
    if len(ids) != len(ranges):
        return 'share_length_mismatch'
    if len(ids) > MAX_SHARE_ENTRIES:
        return 'share_too_long'
    if _plain_share_ok(share):
        return None
    if not finite_sequence(ranges):
        return 'share_not_finite'
    if any(not 0.0 <= float(r) <= RANGE_BOUND for r in ranges):
        return 'share_out_of_range'
    if not (_optional_odour(share.max_filtered_odour) and _optional_odour(share.relayed_odour)):
        return 'share_odour_out_of_range'
    if len(tuple(share.position)) != 3 or position_problem(*share.position):
        return 'share_position_invalid'
    if heading_problem(share.heading):
        return 'share_heading_invalid'
    if not in_range(share.crosswind_scale, 0.0, SCALE_BOUND):
        return 'share_scale_invalid'
    return None


def command_finite(*values: Any) -> bool:
    """True when every value of a command is finite (the final guard before a publish)."""
    return finite(*values)

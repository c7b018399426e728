"""Formation scale and depth adjustment for the follower (thesis 24.16, 26.1, 26.2).

Ranges are slant ranges: a follower at depth D, an up-flow offset d_x behind the leaders'
baseline and centred between two surface leaders s_cw d apart sees both at
sqrt(d_x^2 + (s_cw d / 2)^2 + D^2).
"""

from __future__ import annotations

import math


def default_upflow_offset(leader_separation: float, depth: float = 0.0) -> float:
    """Return d_x (m) that makes (26.1) equal d at s_cw = 1, s_v = 1.

    This is the up-flow offset of the equilateral formation of Part III seen from depth D:
    d_x = sqrt(d^2 - (d/2)^2 - D^2) (sqrt(3)/2 d at the surface).
    """
    value = leader_separation ** 2 * 0.75 - depth ** 2
    if value <= 0.0:
        raise ValueError(f'depth: {depth} m is too deep for leader_separation '
                         f'{leader_separation} m (no up-flow offset reaches range d)')
    return math.sqrt(value)


def desired_range(upflow_offset: float, leader_separation: float, crosswind_scale: float = 1.0,
                  depth: float = 0.0, vertical_scale: float = 1.0) -> float:
    """Return d_f (m), the scaled desired range to each leader.

    # (26.1) d_f = sqrt(d_x^2 + (s_cw d/2)^2 + D^2)
    # (26.2) d_f = sqrt(d_x^2 + (s_cw d/2)^2 + (s_v D)^2)

    Parameters
    ----------
    upflow_offset : float
        d_x (m).
    leader_separation : float
        d, the base cross-flow bias between the leaders (m).
    crosswind_scale : float
        s_cw (dimensionless).
    depth : float
        D, the follower's nominal depth (m, positive down).
    vertical_scale : float
        s_v (dimensionless); 1 gives (26.1).
    """
    return math.sqrt(upflow_offset ** 2 + (crosswind_scale * leader_separation / 2.0) ** 2
                     + (vertical_scale * depth) ** 2)


def crosswind_scale_bound(leader_separation: float, depth: float = 0.0) -> float:
    """Return the largest s_cw for which a fixed desired range d is reachable from depth D.

    # (24.16) s_cw < 2 sqrt(1 - (D/d)^2)
    """
    ratio = depth / leader_separation
    if ratio >= 1.0:
        return 0.0
    return 2.0 * math.sqrt(1.0 - ratio ** 2)

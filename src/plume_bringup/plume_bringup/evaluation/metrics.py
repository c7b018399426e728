"""Per-run and per-configuration statistics of the evaluation (18.2.2 and the facts' protocol).

Per run, from ground-truth tracks sampled at a fixed rate:

- distance overhead alpha = d / Delta - 1 (18.2.2): d the path length of the formation
  centroid (Riemann sum of its step displacements), Delta the norm of its displacement;
- team alpha = sum of all robots' path lengths / Delta - 1, so an N-robot formation is not
  flattered against one robot (for one robot it equals alpha);
- final crosswind error eps = |y_c - y_s| (18.2.2) at the end of the run;
- SPL (Anderson et al. 2018): S * l / max(p, l), l the straight-line start-to-source
  distance, p the centroid's path length, S the success flag (failures count 0).

Per configuration: success rate with a Wilson 95 % score interval, means, sd, median, IQR.
"""

from __future__ import annotations

import math
from typing import Dict, Iterable, Sequence, Tuple

import numpy as np

Z95 = 1.959963984540054   #: two-sided 95 % standard-normal quantile


def wilson_interval(successes: int, runs: int, z: float = Z95) -> Tuple[float, float]:
    """Return the Wilson score interval (low, high) of a binomial proportion.

    Parameters
    ----------
    successes : int
        number of successes k (0 <= k <= n).
    runs : int
        number of trials n; with n = 0 the interval is (0, 1).
    z : float
        standard-normal quantile (1.96 for 95 %).
    """
    if runs < 0 or not 0 <= successes <= runs:
        raise ValueError(f'need 0 <= successes <= runs, got {successes}, {runs}')
    if runs == 0:
        return 0.0, 1.0
    p = successes / runs
    z2 = z * z
    centre = (p + z2 / (2 * runs)) / (1 + z2 / runs)
    half = z / (1 + z2 / runs) * math.sqrt(p * (1 - p) / runs + z2 / (4 * runs * runs))
    low = 0.0 if successes == 0 else max(0.0, centre - half)    # exact at the edges:
    high = 1.0 if successes == runs else min(1.0, centre + half)  # no 1 - 1e-16 bounds
    return low, high


def path_length(track: np.ndarray) -> float:
    """Return the length (m) of a polyline (K, 2 or 3) as the sum of its step lengths."""
    pts = np.asarray(track, float)
    if pts.shape[0] < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def displacement(track: np.ndarray) -> float:
    """Return the straight-line distance (m) between the first and last points of a track."""
    pts = np.asarray(track, float)
    if pts.shape[0] < 2:
        return 0.0
    return float(np.linalg.norm(pts[-1] - pts[0]))


def distance_overhead(track: np.ndarray) -> float:
    """Return alpha = d / Delta - 1 (18.2.2) of a centroid track (fraction, NaN if Delta = 0)."""
    delta = displacement(track)
    if delta <= 0:
        return float('nan')
    return path_length(track) / delta - 1.0


def team_distance_overhead(centroid: np.ndarray, robot_tracks: Iterable[np.ndarray]) -> float:
    """Return sum_i d_i / Delta - 1 (fraction): all robots' paths over the centroid's Delta."""
    delta = displacement(centroid)
    if delta <= 0:
        return float('nan')
    return sum(path_length(tr) for tr in robot_tracks) / delta - 1.0


def crosswind_error(final_y: float, source_y: float) -> float:
    """Return eps = |y_c - y_s| (m) (18.2.2)."""
    return abs(float(final_y) - float(source_y))


def spl(success: bool, shortest: float, travelled: float) -> float:
    """Return success weighted by path length, S * l / max(p, l) (1 for a straight success)."""
    if not success:
        return 0.0
    longest = max(float(travelled), float(shortest))
    return float(shortest) / longest if longest > 0 else 1.0


def describe(values: Sequence[float]) -> Dict[str, float]:
    """Return mean, sd (ddof 1), median, q1, q3 and n of the finite values (NaN when empty)."""
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], float)
    if arr.size == 0:
        nan = float('nan')
        return {'n': 0, 'mean': nan, 'sd': nan, 'median': nan, 'q1': nan, 'q3': nan}
    q1, med, q3 = np.percentile(arr, [25, 50, 75])
    return {'n': int(arr.size), 'mean': float(arr.mean()),
            'sd': float(arr.std(ddof=1)) if arr.size > 1 else 0.0,
            'median': float(med), 'q1': float(q1), 'q3': float(q3)}

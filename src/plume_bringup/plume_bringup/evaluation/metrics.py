"""Per-run and per-configuration statistics of the evaluation (18.2.2).

The comparison protocol and its public sources: docs/sources.md#evaluation-protocol.

Per run, from ground-truth tracks sampled at a fixed rate (:func:`team_metrics`,
:func:`follower_errors`, :func:`follower_metrics`: the one computation every sweep row uses):

- distance overhead alpha = d / Delta - 1 (18.2.2): d the path length of the formation
  centroid (Riemann sum of its step displacements), Delta the norm of its displacement;
- team alpha = sum of all robots' path lengths / Delta - 1, so an N-robot formation is not
  flattered against one robot (for one robot it equals alpha);
- final crosswind error eps = |y_c - y_s| (18.2.2) at the end of the run;
- SPL (Anderson et al. 2018): S * l / max(p, l), l the straight-line start-to-source
  distance, p the centroid's path length, S the success flag (failures count 0).

Per configuration: success rate with a Wilson 95 % score interval, means, sd, median, IQR.

Measured tracks (:func:`measured_tracks`): the wind-tunnel trials measured the robots with an
overhead tracker (SwisTrack, 6.1.2) whose jitter was low-pass filtered out before the metrics
(18.2.2). A scenario with a ``tracking`` section (``plume_sim.core.scenarios``) gets the same:
the ground truth resampled at the tracker's ``rate``, seeded Gaussian jitter of
``jitter_std`` per axis and frame, then a zero-phase Butterworth low-pass of ``lowpass_order``
at ``lowpass_cutoff``. The parameters and their sources: docs/fidelity.md.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Iterable, Mapping, Optional, Sequence, Tuple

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


# -- measured tracks (tracker jitter and the low-pass of 18.2.2) ------------------------------
#: keys of a scenario's ``tracking`` section and their defaults
TRACKING_DEFAULTS = {'rate': 10.0, 'jitter_std': 0.0, 'lowpass_cutoff': 0.0,
                     'lowpass_order': 2}


def tracking_settings(tracking: Optional[Mapping[str, Any]]) -> Optional[Dict[str, float]]:
    """Return a scenario's ``tracking`` section completed with defaults (None: none).

    Raises
    ------
    ValueError
        for an unknown key or a value out of range.
    """
    if not tracking:
        return None
    unknown = set(tracking) - set(TRACKING_DEFAULTS)
    if unknown:
        raise ValueError(f'world.tracking: unknown key(s) {sorted(unknown)}; known: '
                         f'{sorted(TRACKING_DEFAULTS)}')
    cfg = {**TRACKING_DEFAULTS, **dict(tracking)}
    if not float(cfg['rate']) > 0 or float(cfg['jitter_std']) < 0 or \
            float(cfg['lowpass_cutoff']) < 0 or int(cfg['lowpass_order']) < 1:
        raise ValueError(f'world.tracking: need rate > 0, jitter_std >= 0, lowpass_cutoff >= 0'
                         f' and lowpass_order >= 1, got {cfg}')
    if float(cfg['lowpass_cutoff']) >= 0.5 * float(cfg['rate']):
        raise ValueError(f'world.tracking: lowpass_cutoff must be below half the rate, got '
                         f'{cfg}')
    return cfg


def measured_tracks(tracks: Mapping[str, np.ndarray], tracking: Optional[Mapping[str, Any]],
                    seed: int = 0) -> Dict[str, np.ndarray]:
    """Return the tracks as the overhead tracker of 18.2.2 would give them, filtered.

    Parameters
    ----------
    tracks : mapping of str to numpy.ndarray
        Per robot (N, 5) ground-truth rows ``(t, x, y, z, yaw)`` (s, m, rad).
    tracking : mapping or None
        A scenario's ``tracking`` section (:data:`TRACKING_DEFAULTS`); None or empty returns
        ``tracks`` unchanged.
    seed : int
        The run's seed: the jitter of robot ``r`` is drawn from the stream
        ``(seed, 'tracking/<r>')`` on frames ``k / rate``, so a graph run and a headless run
        of the same trajectories get the same jitter.

    Returns
    -------
    dict of str to numpy.ndarray
        Per robot (M, 5) rows on the tracker's frames; x and y jittered and low-pass
        filtered (zero phase), z and yaw interpolated.
    """
    cfg = tracking_settings(tracking)
    if cfg is None:
        return {k: np.asarray(v, float) for k, v in tracks.items()}
    from plume_common.seeding import stream
    from scipy.signal import butter, filtfilt
    rate = float(cfg['rate'])
    out: Dict[str, np.ndarray] = {}
    for name in sorted(tracks):
        track = np.asarray(tracks[name], float)
        if track.shape[0] < 2:
            out[name] = track
            continue
        k0 = int(math.ceil(track[0, 0] * rate - 1e-9))
        k1 = int(math.floor(track[-1, 0] * rate + 1e-9))
        times = np.arange(k0, k1 + 1) / rate
        rows = np.column_stack([times, resample(times, track, (1, 2, 3, 4))])
        if float(cfg['jitter_std']) > 0:
            rng = stream(int(seed), f'tracking/{name}')
            # frame k gets draw k whatever the first recorded frame (graph = headless)
            first = min(k0, 0)
            noise = rng.normal(0.0, float(cfg['jitter_std']), size=(k1 - first + 1, 2))
            rows[:, 1:3] += noise[k0 - first:]
        cutoff = float(cfg['lowpass_cutoff'])
        order = int(cfg['lowpass_order'])
        if cutoff > 0:
            b, a = butter(order, cutoff / (0.5 * rate))
            if len(times) > 3 * max(len(a), len(b)):
                rows[:, 1:3] = filtfilt(b, a, rows[:, 1:3], axis=0)
        out[name] = rows
    return out


# -- per-run metrics from ground-truth tracks (the one computation of the sweeps) -------------
def resample(times: np.ndarray, track: np.ndarray, columns: Sequence[int] = (1, 2, 3)
             ) -> np.ndarray:
    """Return ``track``'s ``columns`` (rows ``(t, x, y, z, yaw)``) interpolated at ``times``."""
    track = np.asarray(track, float)
    return np.column_stack([np.interp(times, track[:, 0], track[:, k]) for k in columns])


def vertical_error(tracks: Mapping[str, np.ndarray], members: Sequence[str],
                   flyers: Sequence[str], source: Sequence[float],
                   stop_distance: float) -> Dict[str, float]:
    """Return the flyers' mean height and its error at the end of a 3D tracer run.

    The end is the sample of :func:`team_metrics`: the first at which the centroid of
    ``members`` reaches ``x >= x_s - stop_distance``, else the last. Beyond the thesis
    (whose 3D runs of 20.2 report the crosswind error only): the vertical counterpart of
    epsilon for formations whose flyers should reach the plume's height.

    Returns
    -------
    dict
        ``flyer_z_m`` (mean flyer height at the end, m) and ``err_v_m`` (|flyer_z_m - z_s|,
        m); empty without flyers.
    """
    members = [m for m in members if m in tracks and len(tracks[m])]
    flyers = [f for f in flyers if f in tracks and len(tracks[f])]
    if not members or not flyers:
        return {}
    source = np.asarray(source, float)
    base = np.asarray(tracks[members[0]], float)[:, 0]
    centroid = np.mean([resample(base, tracks[m], (1,)) for m in members], axis=0)[:, 0]
    hits = np.nonzero(centroid >= float(source[0]) - float(stop_distance))[0]
    k = int(hits[0]) if hits.size else len(base) - 1
    z = float(np.mean([resample(base[k:k + 1], tracks[f], (3,))[0, 0] for f in flyers]))
    return {'flyer_z_m': z, 'err_v_m': abs(z - float(source[2]))}


def team_metrics(tracks: Mapping[str, np.ndarray], members: Sequence[str],
                 source: Sequence[float], stop_distance: float,
                 tight_tolerance: float = 0.10) -> Dict[str, float]:
    """Return the method-comparison metrics of a tracer run from its ground-truth tracks.

    The centroid of ``members`` (on the first member's time base) is followed up to the
    first sample at the final coordinate ``x >= x_s - stop_distance`` (18.2.2), or to the
    end when it never gets there. Horizontal quantities only.

    Parameters
    ----------
    tracks : mapping of str to numpy.ndarray
        Per robot (N, 5) rows ``(t, x, y, z, yaw)`` (s, m, rad).
    members : sequence of str
        The robots whose centroid is the formation's position (one robot for a baseline).
    source : sequence of float
        Source position (m).
    stop_distance : float
        m, the final coordinate's distance downwind of the source.
    tight_tolerance : float
        m, |y_c - y_s| of a tight success (about one Khepera III diameter).

    Returns
    -------
    dict
        ``robots``, ``alpha_team_pct`` (sum_i d_i / Delta - 1, %), ``path_m`` (centroid
        path, m), ``team_path_m`` (m), ``shortest_m`` (start centroid to source, m: the l of
        :func:`spl`), ``min_distance_m`` (closest centroid approach to the source, m) and
        ``eps_tight_ok`` (the final coordinate reached with |y_c - y_s| <=
        ``tight_tolerance``).
    """
    members = [m for m in members if m in tracks and len(tracks[m])]
    source = np.asarray(source, float)
    if not members:
        return {}
    base = np.asarray(tracks[members[0]], float)[:, 0]
    robot_xy = [resample(base, tracks[m], (1, 2)) for m in members]
    centroid = np.mean(robot_xy, axis=0)
    hits = np.nonzero(centroid[:, 0] >= float(source[0]) - float(stop_distance))[0]
    last = int(hits[0]) + 1 if hits.size else centroid.shape[0]
    track = centroid[:last]
    shortest = float(np.linalg.norm(centroid[0] - source[:2]))
    final_y = float(track[-1, 1])
    if hits.size and hits[0] > 0:     # interpolated at the final coordinate, as epsilon is
        k = int(hits[0])
        x0, x1 = centroid[k - 1, 0], centroid[k, 0]
        w = 0.0 if x1 == x0 else (float(source[0]) - float(stop_distance) - x0) / (x1 - x0)
        final_y = float((1.0 - w) * centroid[k - 1, 1] + w * centroid[k, 1])
    return {
        'robots': len(members),
        'alpha_team_pct': 100.0 * team_distance_overhead(track, [r[:last] for r in robot_xy]),
        'path_m': path_length(track),
        'team_path_m': float(sum(path_length(r[:last]) for r in robot_xy)),
        'shortest_m': shortest,
        'min_distance_m': float(np.min(np.linalg.norm(centroid - source[:2], axis=1))),
        'eps_tight_ok': bool(hits.size and crosswind_error(final_y, source[1]) <=
                             tight_tolerance),
    }


def follower_errors(times: np.ndarray, leader_a: np.ndarray, leader_b: np.ndarray,
                    follower: np.ndarray, desired_range, formation: str = 'range',
                    desired_along: float = math.nan, desired_cross: float = -10.0,
                    side: int = -1) -> Dict[str, np.ndarray]:
    """Return the follower's true errors per sample (ground truth, m).

    ``range`` formation (11.1): epsilon = (z_A + z_B)/2 - d (common mode), delta = z_B - z_A
    (differential mode) on the true slant ranges, and ``following`` when the follower is
    behind the leaders' baseline (A on the right, B on the left, forward = baseline rotated
    by -90 deg). ``along_cross`` (13.1-13.2): epsilon = -(a - a_d), delta = -(c - c_d) in the
    front leader's frame, ``following`` on the ``side`` of the leaders (-1 right).

    Parameters
    ----------
    times : numpy.ndarray
        (N,) s.
    leader_a, leader_b, follower : numpy.ndarray
        (N, 3) positions (m) at ``times``.
    desired_range : float or numpy.ndarray
        d (m), a scalar or per sample (d_f of 26.1 with the scale adjustment).
    formation, desired_along, desired_cross, side :
        the follower's formation parameters (FollowerParams).
    """
    pa, pb, pf = (np.asarray(p, float) for p in (leader_a, leader_b, follower))
    z_a = np.linalg.norm(pa - pf, axis=1)
    z_b = np.linalg.norm(pb - pf, axis=1)
    if formation == 'along_cross':
        forward = pa[:, :2] - pb[:, :2]
        forward /= np.maximum(np.linalg.norm(forward, axis=1), 1e-9)[:, None]
        left = np.column_stack([-forward[:, 1], forward[:, 0]])
        rel = pf[:, :2] - pa[:, :2]
        along = np.sum(rel * forward, axis=1)
        cross = np.sum(rel * left, axis=1)
        return {'eps': -(along - desired_along), 'delta': -(cross - desired_cross),
                'following': cross * side > 0.0, 'z_a': z_a, 'z_b': z_b}
    baseline = pb[:, :2] - pa[:, :2]
    forward = np.column_stack([baseline[:, 1], -baseline[:, 0]])
    mid = 0.5 * (pa[:, :2] + pb[:, :2])
    following = np.sum((pf[:, :2] - mid) * forward, axis=1) < 0.0
    return {'eps': 0.5 * (z_a + z_b) - np.asarray(desired_range, float),
            'delta': z_b - z_a, 'following': following, 'z_a': z_a, 'z_b': z_b}


def follower_metrics(times: np.ndarray, errors: Mapping[str, np.ndarray],
                     in_turn: Optional[np.ndarray] = None, settle: float = 150.0,
                     eps_tolerance: float = 3.0, delta_tolerance: float = 4.0,
                     following_from: float = 60.0) -> Dict[str, float]:
    """Return the follower's per-run statistics from its true errors (12.x, 13.1, 25.3).

    After ``settle`` s: mean and sd of epsilon, the 95th percentile of |delta| (all samples,
    and on the straight legs), the largest |delta| in the turns, and the fraction of samples
    "in formation" (|epsilon| <= ``eps_tolerance``, |delta| <= ``delta_tolerance`` and on the
    following side). ``following_fraction`` is over every sample; ``following_throughout``
    over the samples from ``following_from`` s.

    Parameters
    ----------
    times : numpy.ndarray
        (N,) s.
    errors : mapping
        :func:`follower_errors` of the run.
    in_turn : numpy.ndarray of bool, optional
        (N,) True while the sample counts as "in a turn" (None: no turns, all straight).
    settle, eps_tolerance, delta_tolerance, following_from : float
        s, m, m, s (see above).
    """
    t = np.asarray(times, float)
    eps, delta = np.asarray(errors['eps'], float), np.asarray(errors['delta'], float)
    following = np.asarray(errors['following'], bool)
    turn = np.zeros(t.size, bool) if in_turn is None else np.asarray(in_turn, bool)
    after = t >= t[0] + settle if t.size and t[-1] - t[0] > settle else np.ones(t.size, bool)
    straight, turning = after & ~turn, after & turn
    nan = float('nan')
    in_formation = after & following & (np.abs(eps) <= eps_tolerance) & \
        (np.abs(delta) <= delta_tolerance)
    late = t >= min(following_from, t[-1]) if t.size else t.astype(bool)
    return {
        'eps_mean_m': float(np.mean(eps[after])) if after.any() else nan,
        'eps_sd_m': float(np.std(eps[after])) if after.any() else nan,
        'delta_abs_p95_m': float(np.percentile(np.abs(delta[after]), 95))
        if after.any() else nan,
        'delta_straight_p95_m': float(np.percentile(np.abs(delta[straight]), 95))
        if straight.any() else nan,
        'delta_turn_max_m': float(np.max(np.abs(delta[turning]))) if turning.any() else nan,
        'in_formation_fraction': float(np.sum(in_formation) / max(int(np.sum(after)), 1)),
        'following_fraction': float(np.mean(following)) if following.size else nan,
        'following_throughout': bool(np.all(following[late])) if following.size else False,
    }

"""Plume-tracing metrics of 18.2.2: distance overhead alpha, final crosswind error epsilon.

Plain functions over arrays (centroid positions and times, source position), shared by the
headless evaluation and the bag analysis (``plume-analyze``). Frame: the upwind axis is +x
and crosswind is y (docs/CONTRACTS.md); other axes can be given explicitly.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Sequence

import numpy as np


def distance_overhead(positions: np.ndarray) -> float:
    """Movement overhead alpha = d / Delta - 1 (18.2.2), dimensionless.

    Parameters
    ----------
    positions : numpy.ndarray
        (T, 2) or (T, 3) formation-centroid positions, m, in time order.

    Returns
    -------
    float
        alpha, with d the Riemann sum of the step lengths and Delta the straight-line
        distance between the first and last positions; NaN if Delta is zero.
    """
    p = np.asarray(positions, dtype=float)
    if p.ndim != 2 or p.shape[0] < 2:
        return math.nan
    travelled = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
    displacement = float(np.linalg.norm(p[-1] - p[0]))
    if displacement == 0.0:
        return math.nan
    return travelled / displacement - 1.0


def crossing_index(positions: np.ndarray, end_x: float, upwind_axis: int = 0) -> Optional[int]:
    """Index of the first sample whose upwind coordinate reaches ``end_x`` (None if never)."""
    p = np.asarray(positions, dtype=float)
    hits = np.nonzero(p[:, upwind_axis] >= end_x)[0]
    return int(hits[0]) if hits.size else None


def final_crosswind_error(positions: np.ndarray, source: Sequence[float],
                          end_x: Optional[float] = None, upwind_axis: int = 0,
                          crosswind_axis: int = 1) -> float:
    """Final crosswind error epsilon = |y_c - y_s| (18.2.2), m.

    Parameters
    ----------
    positions : numpy.ndarray
        (T, >=2) formation-centre positions, m.
    source : sequence of float
        Source position, m.
    end_x : float, optional
        Final upwind coordinate: y_c is interpolated where the track first reaches it; by
        default (or if never reached) the last sample is used.
    upwind_axis, crosswind_axis : int
        Axes of the upwind and crosswind coordinates.

    Returns
    -------
    float
        epsilon, m.
    """
    p = np.asarray(positions, dtype=float)
    y_s = float(source[crosswind_axis])
    if end_x is not None:
        k = crossing_index(p, end_x, upwind_axis)
        if k is not None and k > 0:
            x0, x1 = p[k - 1, upwind_axis], p[k, upwind_axis]
            w = 0.0 if x1 == x0 else (end_x - x0) / (x1 - x0)
            y_c = (1.0 - w) * p[k - 1, crosswind_axis] + w * p[k, crosswind_axis]
            return abs(float(y_c) - y_s)
        if k == 0:
            return abs(float(p[0, crosswind_axis]) - y_s)
    return abs(float(p[-1, crosswind_axis]) - y_s)


def time_to_source(times: np.ndarray, positions: np.ndarray, end_x: float,
                   upwind_axis: int = 0) -> float:
    """Time (s, from the first sample) at which the track first reaches ``end_x``; NaN if never."""
    k = crossing_index(positions, end_x, upwind_axis)
    if k is None:
        return math.nan
    t = np.asarray(times, dtype=float)
    return float(t[k] - t[0])


def mean_crosswind_offset(times: np.ndarray, positions: np.ndarray, source: Sequence[float],
                          end_x: float, after: float = 0.0, upwind_axis: int = 0,
                          crosswind_axis: int = 1) -> float:
    """Signed mean crosswind offset (m) of a track from the source's axis, y_c - y_s.

    Not a metric of 18.2.2: a low-variance measure of where a formation tracks, averaged
    over the samples from ``after`` s (after the start transient) up to the first sample at
    ``end_x`` (the whole track if it never gets there). Where epsilon is one sample of the
    centring's oscillation at the end line, this averages the oscillation out and keeps a
    systematic bias (a mis-calibrated sensor); NaN without samples in the window.
    """
    t = np.asarray(times, dtype=float)
    p = np.asarray(positions, dtype=float)
    k = crossing_index(p, end_x, upwind_axis)
    stop = p.shape[0] if k is None else k + 1
    window = t[:stop] >= t[0] + after if stop else np.zeros(0, dtype=bool)
    if not np.any(window):
        return math.nan
    return float(np.mean(p[:stop][window, crosswind_axis]) - float(source[crosswind_axis]))


def evaluate_run(times: np.ndarray, centroid: np.ndarray, source: Sequence[float],
                 end_x: float, timeout: float = math.inf, success_tolerance: float = 0.25,
                 upwind_axis: int = 0, crosswind_axis: int = 1) -> Dict[str, float]:
    """All metrics of one run.

    Success: the centroid reaches the final coordinate ``end_x`` within ``timeout`` and its
    crosswind error there is at most ``success_tolerance`` (our definition; the thesis
    reports "a neighbourhood of the source smaller than one robot diameter", 0.13 m).

    Parameters
    ----------
    times : numpy.ndarray
        (T,) sample times, s.
    centroid : numpy.ndarray
        (T, 2|3) formation-centroid positions, m.
    source : sequence of float
        Source position, m.
    end_x : float
        Final upwind coordinate, m.
    timeout : float
        s, the run fails if ``end_x`` is reached later than this.
    success_tolerance : float
        m, maximum epsilon of a successful run.
    upwind_axis, crosswind_axis : int
        Axes of the upwind and crosswind coordinates.

    Returns
    -------
    dict
        ``reached`` (bool), ``success`` (bool), ``alpha`` (dimensionless, over the track up
        to the final coordinate), ``epsilon`` (m), ``time_to_source`` (s or NaN),
        ``final_distance`` (m, centroid to source in the horizontal plane at the end).
    """
    t = np.asarray(times, dtype=float)
    p = np.asarray(centroid, dtype=float)
    k = crossing_index(p, end_x, upwind_axis)
    track = p if k is None else p[:k + 1]
    tts = time_to_source(t, p, end_x, upwind_axis)
    reached = k is not None and tts <= timeout
    eps = final_crosswind_error(p, source, end_x, upwind_axis, crosswind_axis)
    horizontal = [upwind_axis, crosswind_axis]
    final = p[k] if k is not None else p[-1]
    return {
        'reached': bool(reached),
        'success': bool(reached and eps <= success_tolerance),
        'alpha': distance_overhead(track[:, horizontal]),
        'epsilon': eps,
        'time_to_source': tts,
        'final_distance': float(np.linalg.norm(final[horizontal]
                                               - np.asarray(source, float)[horizontal])),
    }

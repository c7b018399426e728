"""Reference kernel of the filament plume: the plain-numpy step and kernel sum, kept verbatim.

This is a frozen copy of :class:`plume_sim.core.plume.FilamentPlume` and
:class:`plume_sim.core.plume.FilamentIndex` as they were before the fast kernel (thesis
7.15-7.17, with the deviations listed in :mod:`plume_sim.core.plume`). It is kept **only** for
the benchmark (``world_speedup_vs_reference`` in :mod:`plume_sim.bench`) and the equivalence
test (``test/test_plume_fast.py``), which shows the fast step draws the same random numbers in
the same order and gives the same filaments and concentrations. Nothing else may use it; do not
edit the dynamics here (change :mod:`plume_sim.core.plume` and the test will show the
difference).
"""

from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from plume_sim.core.plume import FilamentPlumeParams, FlowFunction


class ReferenceFilamentIndex:
    """Uniform x-y grid hash of a filament snapshot, for cut-off kernel sums.

    Parameters
    ----------
    positions : ndarray, shape (M, 3)
        m, filament centres.
    widths : ndarray, shape (M,)
        m, filament widths.
    cutoff_widths : float
        cut-off radius in widths; the grid cell is ``cutoff_widths * max(widths)``.
    """

    def __init__(self, positions: np.ndarray, widths: np.ndarray,
                 cutoff_widths: float = 3.0) -> None:
        self.positions = np.asarray(positions, dtype=float).reshape(-1, 3)
        self.widths = np.asarray(widths, dtype=float).reshape(-1)
        if self.positions.shape[0] != self.widths.shape[0]:
            raise ValueError('filament positions and widths must have the same length')
        self.cutoff_widths = float(cutoff_widths)
        w = self.widths
        self._inv_w2 = 1.0 / (w * w)
        self._inv_w3 = self._inv_w2 / w
        self._r2_cut = (self.cutoff_widths * w) ** 2
        self._grid_built = False

    #: below this many point-filament pairs a dense evaluation beats building the hash
    DENSE_PAIRS = 40000

    def _build_grid(self) -> None:
        """Sort the filaments by x-y cell (done once, on the first large query)."""
        self._grid_built = True
        m = self.widths.shape[0]
        if m == 0:
            self.cell = 1.0
            return
        self.cell = max(self.cutoff_widths * float(self.widths.max()), 1e-6)
        ij = np.floor(self.positions[:, :2] / self.cell).astype(np.int64)
        self._origin = ij.min(axis=0) - 1
        ij -= self._origin
        self._ny = int(ij[:, 1].max()) + 3
        keys = ij[:, 0] * self._ny + ij[:, 1]
        self._order = np.argsort(keys)
        self._sorted_keys = keys[self._order]
        # Per-filament kernel constants in hash order.
        self._p = self.positions[self._order]
        self._g_inv_w2 = self._inv_w2[self._order]
        self._g_inv_w3 = self._inv_w3[self._order]
        self._g_r2_cut = self._r2_cut[self._order]

    def _kernel_sum_dense(self, pts: np.ndarray) -> np.ndarray:
        # |p - q|^2 = |p|^2 + |q|^2 - 2 p.q as one small matrix product (centred on the first
        # point to keep the cancellation error far below w^2); exp only inside the cut-off.
        origin = pts[0]
        p = pts - origin
        q = self.positions - origin
        r2 = (p * p).sum(1)[:, None] + (q * q).sum(1)[None, :] - 2.0 * (p @ q.T)
        rows, cols = np.nonzero(r2 < self._r2_cut)
        contrib = self._inv_w3[cols] * np.exp(-np.maximum(r2[rows, cols], 0.0) *
                                              self._inv_w2[cols])
        return np.bincount(rows, weights=contrib, minlength=pts.shape[0])

    def kernel_sum(self, points: np.ndarray) -> np.ndarray:
        """Return ``sum_i w_i^-3 exp(-|p - p_i|^2 / w_i^2)`` at each point (7.17, squared).

        Parameters
        ----------
        points : ndarray, shape (N, 3)
            m, query points.

        Returns
        -------
        ndarray, shape (N,)
            kernel sums in m^-3 (multiply by molecules per filament for (7.17)).
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        n = pts.shape[0]
        out = np.zeros(n)
        if n == 0 or self.widths.shape[0] == 0:
            return out
        if n * self.widths.shape[0] <= self.DENSE_PAIRS:
            return self._kernel_sum_dense(pts)
        if not self._grid_built:
            self._build_grid()
        ij = np.floor(pts[:, :2] / self.cell).astype(np.int64) - self._origin
        offsets = np.array([(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)], dtype=np.int64)
        cells = ij[:, None, :] + offsets[None, :, :]                      # (N, 9, 2)
        valid = (cells[..., 1] >= 0) & (cells[..., 1] < self._ny)
        keys = cells[..., 0] * self._ny + cells[..., 1]
        starts = np.searchsorted(self._sorted_keys, keys, side='left')
        ends = np.searchsorted(self._sorted_keys, keys, side='right')
        counts = np.where(valid, ends - starts, 0).reshape(-1)
        total = int(counts.sum())
        if total == 0:
            return out
        starts = starts.reshape(-1)
        # Expand every (point, cell) range into filament indices without a Python loop.
        rep_start = np.repeat(starts - np.concatenate(([0], np.cumsum(counts)[:-1])), counts)
        idx = rep_start + np.arange(total)
        point_of = np.repeat(np.repeat(np.arange(n), 9), counts)
        d = pts[point_of] - self._p[idx]
        r2 = np.einsum('ij,ij->i', d, d)
        inside = r2 < self._g_r2_cut[idx]
        contrib = np.where(inside, self._g_inv_w3[idx] * np.exp(-r2 * self._g_inv_w2[idx]), 0.0)
        return np.bincount(point_of, weights=contrib, minlength=n)


class ReferenceFilamentPlume:
    """Bounded ring buffer of odour filaments advected by a flow field (7.15-7.16).

    Parameters
    ----------
    params : FilamentPlumeParams
        plume parameters.
    arena : tuple of ndarray
        (min_xyz, max_xyz) in m; filaments leaving the arena horizontally are recycled, and
        the floor and ceiling reflect them (an impermeable floor keeps the odour mass).
    rng : numpy.random.Generator
        random stream of the plume (release positions, random walk, Poisson counts).
    """

    def __init__(self, params: FilamentPlumeParams, arena: Tuple[np.ndarray, np.ndarray],
                 rng: np.random.Generator) -> None:
        params.validate()
        self.params = params
        self.rng = rng
        self.arena_min = np.asarray(arena[0], dtype=float)
        self.arena_max = np.asarray(arena[1], dtype=float)
        self.capacity = int(params.max_filaments)
        # Compact storage of the active filaments, oldest first (no holes, no gathers).
        self._pos = np.zeros((0, 3))
        self._w2 = np.zeros(0)
        self._birth = np.zeros(0)
        self._release_accumulator = 0.0
        self.released = 0
        self.overwritten = 0
        self._index: Optional[ReferenceFilamentIndex] = None

    # -- state -------------------------------------------------------------------------
    @property
    def source_position(self) -> np.ndarray:
        """m, source centre (3,)."""
        return np.asarray(self.params.source_position, dtype=float)

    @property
    def count(self) -> int:
        """Number of active filaments."""
        return int(self._w2.shape[0])

    def filaments(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return (positions (M, 3) m, widths (M,) m) of the active filaments, oldest first."""
        return self._pos.copy(), np.sqrt(self._w2)

    def ages(self, t: float) -> np.ndarray:
        """Return the ages (s) of the active filaments at time ``t``, oldest first."""
        return t - self._birth

    # -- dynamics ----------------------------------------------------------------------
    def _release_count(self, dt: float) -> int:
        expected = self.params.release_rate * dt
        if self.params.release_mode == 'poisson':
            return int(self.rng.poisson(expected))
        self._release_accumulator += expected
        n = int(np.floor(self._release_accumulator + 1e-9))
        self._release_accumulator -= n
        return n

    def _source_samples(self, n: int) -> np.ndarray:
        """Uniform points in the source sphere, reflected into the arena vertically."""
        r = self.params.source_radius
        direction = self.rng.normal(size=(n, 3))
        norm = np.linalg.norm(direction, axis=1, keepdims=True)
        norm[norm == 0] = 1.0
        radius = r * self.rng.random((n, 1)) ** (1.0 / 3.0)
        pts = self.source_position + direction / norm * radius
        return self._reflect_vertical(pts)

    def _reflect_vertical(self, pts: np.ndarray) -> np.ndarray:
        lo, hi = self.arena_min[2], self.arena_max[2]
        z = pts[:, 2]
        np.copyto(z, 2 * lo - z, where=z < lo)
        np.copyto(z, 2 * hi - z, where=z > hi)
        np.clip(z, lo, hi, out=z)
        return pts

    def step(self, t: float, dt: float, flow: FlowFunction) -> None:
        """Advance the plume from ``t`` to ``t + dt``.

        Parameters
        ----------
        t : float
            s, time at the start of the step.
        dt : float
            s, step length.
        flow : callable
            ``flow(points (N, 3), t) -> (N, 3)`` velocity (m/s, direction the flow blows to).
        """
        self._index = None
        m = self._w2.shape[0]
        # Release new filaments with a uniform sub-step age (no clumping at large dt); they
        # are moved together with the old ones, each by its own age.
        n = self._release_count(dt)
        if n:
            age = self.rng.random(n) * dt
            self._pos = np.concatenate([self._pos, self._source_samples(n)])
            self._w2 = np.concatenate([self._w2, np.full(n, self.params.initial_width ** 2)])
            self._birth = np.concatenate([self._birth, t + dt - age])
            self.released += n
            step_dt = np.concatenate([np.full(m, dt), age])
        else:
            step_dt = np.full(m, dt)
        if self._w2.shape[0]:
            p = self._pos
            dt_col = step_dt[:, None]
            noise = self.rng.normal(size=p.shape)
            # (7.15) advection by the local flow plus a Wiener random walk scaled by sqrt(dt)
            p += flow(p, t) * dt_col
            p += (self.params.random_walk_std * np.sqrt(dt_col)) * noise
            self._reflect_vertical(p)
            # (7.16) dw/dt = gamma / (2 w)  <=>  w^2 += gamma dt (exact step, see module doc)
            self._w2 += self.params.growth_rate * step_dt
        # Recycle filaments that left the arena horizontally; bound the storage (ring buffer:
        # the oldest filaments are overwritten first, as in the DISAL plug-in).
        xy = self._pos[:, :2]
        keep = np.all((xy >= self.arena_min[:2]) & (xy <= self.arena_max[:2]), axis=1)
        extra = int(keep.sum()) - self.capacity
        if extra > 0:
            oldest = np.flatnonzero(keep)[:extra]
            keep[oldest] = False
            self.overwritten += extra
        if not keep.all():
            self._pos = self._pos[keep]
            self._w2 = self._w2[keep]
            self._birth = self._birth[keep]

    # -- sensing -----------------------------------------------------------------------
    def index(self) -> ReferenceFilamentIndex:
        """Grid hash of the current snapshot (cached until the next step)."""
        if self._index is None:
            pos, width = self.filaments()
            self._index = ReferenceFilamentIndex(pos, width, self.params.cutoff_widths)
        return self._index

    def concentration(self, points: np.ndarray) -> np.ndarray:
        """Concentration (world units) at points (N, 3) m, (7.17) with squared distance."""
        return (self.params.concentration_scale * self.params.molecules_per_filament
                * self.index().kernel_sum(points))


def use_reference_plume(world) -> None:
    """Give ``world`` (a :class:`plume_sim.core.world.World`) a fresh reference plume.

    The new plume has the same parameters, arena and seeded ``plume`` stream as the one the
    world was built with; call it right after construction, before any step.
    """
    from plume_common.seeding import stream
    plume = world.plume
    if plume is None:
        raise ValueError('the world has no filament plume')
    if world.t != 0.0 or plume.params.warmup:
        raise ValueError('use_reference_plume needs a fresh world without plume warm-up')
    world.plume = ReferenceFilamentPlume(plume.params, world.arena, stream(world.seed, 'plume'))

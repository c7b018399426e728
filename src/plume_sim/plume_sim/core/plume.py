"""Filament odour plume (thesis 7.15-7.17, after Farrell et al. 2002), in 3D.

Deviations from the thesis text, all deliberate and for physical consistency:

* (7.15) writes the random walk as a fixed ``v_p ~ N(0, sigma_p^2)`` per step, so the plume
  spread would depend on the step. Here the walk is a Wiener increment
  ``random_walk_std * sqrt(dt)``: the filament spread after a time T is
  ``random_walk_std * sqrt(T)`` whatever the step. ``random_walk_std`` is in m/sqrt(s).
* (7.16) writes ``w += gamma / (2 w)`` with no time step. The physical law is
  ``dw/dt = gamma / (2 w)`` (``w^2`` grows linearly at rate gamma, gamma in m^2/s), whose exact
  step is ``w <- sqrt(w^2 + gamma dt)``; that is what is integrated (the Euler form
  ``w += gamma/(2w) dt`` agrees to first order).
* (7.17) as transcribed uses ``exp(-|p - p_i| / w^2)``, which is not dimensionless. Farrell et
  al. and the DISAL Webots plug-in (``OdorModel.cpp``) use the squared distance; so do we:
  ``c = sum_i s / w_i^3 * exp(-|p - p_i|^2 / w_i^2)``.
* New filaments get a random sub-step age, so releasing 6 filaments in one 64 ms step does not
  clump them at the source (the release is as smooth as with an 8 ms step).

The concentration is the kernel sum times ``concentration_scale`` (sensor-independent units),
evaluated with a cut-off at ``cutoff_widths`` filament widths and a uniform grid hash in x-y,
so the cost grows with the number of filaments near the query points, not the total.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Callable, Optional, Tuple

import numpy as np

FlowFunction = Callable[[np.ndarray, float], np.ndarray]


@dataclass
class FilamentPlumeParams:
    """Parameters of the filament plume (SI units).

    Attributes
    ----------
    source_position : tuple of float
        m, centre of the odour source (map frame).
    source_radius : float
        m, radius of the sphere (clipped to the arena) over which filaments are released.
    release_rate : float
        filaments/s (thesis: 100).
    release_mode : str
        ``'constant'`` (deterministic accumulator) or ``'poisson'`` (intermittent source).
    initial_width : float
        m, ``w_{i,0}`` (thesis: 0.1 m).
    growth_rate : float
        m^2/s, gamma of (7.16) (thesis: 4e-7 standard, 1e-3 for the wide plume of Fig 18.3).
    random_walk_std : float
        m/sqrt(s), standard deviation of the filament random walk per sqrt(second) (7.15).
    molecules_per_filament : float
        s of (7.17) (thesis: 8.3e9).
    concentration_scale : float
        factor applied to the kernel sum of (7.17) to give the world's concentration units.
    max_filaments : int
        ring-buffer capacity; the oldest filament is overwritten when it is full.
    cutoff_widths : float
        kernel cut-off radius in filament widths (3 -> exp(-9) = 1.2e-4 of the peak).
    warmup : float
        s of release and transport before t = 0 (applied by ``World``): the thesis ran the
        odour pump for ten minutes before its still-air trials to flood the tunnel (19.3).
    """

    source_position: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    source_radius: float = 0.02
    release_rate: float = 100.0
    release_mode: str = 'constant'
    initial_width: float = 0.1
    growth_rate: float = 4.0e-7
    random_walk_std: float = 0.1
    molecules_per_filament: float = 8.3e9
    concentration_scale: float = 1.0e-10
    max_filaments: int = 4000
    cutoff_widths: float = 3.0
    warmup: float = 0.0

    @classmethod
    def from_dict(cls, cfg: dict) -> 'FilamentPlumeParams':
        """Build from a config dict, naming any unknown or malformed field in the error."""
        known = {f.name for f in fields(cls)}
        unknown = set(cfg) - known - {'model'}
        if unknown:
            raise ValueError(f'plume: unknown field(s) {sorted(unknown)}; known: {sorted(known)}')
        kwargs = {k: v for k, v in cfg.items() if k in known}
        for key in ('source_radius', 'release_rate', 'initial_width', 'growth_rate',
                    'random_walk_std', 'molecules_per_filament', 'concentration_scale',
                    'cutoff_widths', 'warmup'):
            if key in kwargs:
                try:
                    kwargs[key] = float(kwargs[key])
                except (TypeError, ValueError):
                    raise ValueError(f'plume.{key} must be a number, got {kwargs[key]!r}') \
                        from None
        if 'source_position' in kwargs:
            try:
                kwargs['source_position'] = tuple(float(v) for v in kwargs['source_position'])
            except (TypeError, ValueError):
                raise ValueError(f"plume.source_position must be 3 numbers, got "
                                 f"{kwargs['source_position']!r}") from None
        params = cls(**kwargs)
        params.validate()
        return params

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first malformed field."""
        pos = np.asarray(self.source_position, dtype=float)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            raise ValueError(f'plume.source_position must be 3 finite numbers, got '
                             f'{self.source_position!r}')
        positive = ('initial_width', 'cutoff_widths')
        non_negative = ('source_radius', 'release_rate', 'growth_rate', 'random_walk_std',
                        'molecules_per_filament', 'concentration_scale')
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f'plume.{name} must be a positive number, got {value!r}')
        for name in non_negative:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value >= 0):
                raise ValueError(f'plume.{name} must be a non-negative number, got {value!r}')
        if not isinstance(self.max_filaments, (int, np.integer)) or self.max_filaments < 1:
            raise ValueError(f'plume.max_filaments must be a positive integer, got '
                             f'{self.max_filaments!r}')
        if self.release_mode not in ('constant', 'poisson'):
            raise ValueError(f"plume.release_mode must be 'constant' or 'poisson', got "
                             f'{self.release_mode!r}')


class FilamentIndex:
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
        # The per-filament kernel constants (1/w^2, 1/w^3, cut-off radius^2) are computed
        # when needed: a few-point query only needs them for the filaments near its points.
        self._reach: Optional[float] = None
        self._grid_built = False

    #: below this many point-filament pairs a dense evaluation beats building the hash
    DENSE_PAIRS = 40000
    #: from this many points the dense sum's matrix product is taken over every filament
    FULL_PRODUCT_POINTS = 12

    def _kernel_constants(self, w: np.ndarray, cut: bool = True
                          ) -> Tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
        # 1/w^2, 1/w^3 and the squared cut-off radius of filaments of widths w
        inv_w2 = 1.0 / (w * w)
        return inv_w2, inv_w2 / w, (self.cutoff_widths * w) ** 2 if cut else None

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
        self._g_inv_w2, self._g_inv_w3, self._g_r2_cut = \
            self._kernel_constants(self.widths[self._order])

    def _kernel_sum_dense(self, pts: np.ndarray) -> np.ndarray:
        # Kernel sum of (7.17). |p - q|^2 = |p|^2 + |q|^2 - 2 p.q, p.q a matrix product (centred on
        # the first point to keep the cancellation error far below w^2); exp only inside the
        # cut-off. Only the filaments in the x band of the points, grown by the largest
        # cut-off radius, can contribute: the work is done on those columns only, with the
        # same operations in the same order as the all-pairs sum, so the values are the same.
        # From a dozen points on, OpenBLAS picks the kernel of the product by its shape (and
        # so its last bits): there the product is taken over every filament, as the all-pairs
        # sum did, and its band columns are used.
        if self._reach is None:
            # a hair wider than the largest cut-off radius (1e-6 of it: far above the rounding
            # of |p - q|^2 below), so the band drops no filament the all-pairs sum would keep
            self._reach = self.cutoff_widths * float(self.widths.max()) * (1.0 + 1e-6) + 1e-9
        px = pts[:, 0]
        lo, hi = float(px.min()), float(px.max())
        m = self.widths.shape[0]
        cols = None                     # every filament
        if math.isfinite(hi - lo):      # (a non-finite point: no band, each point on its own)
            # |x - centre| <= half width (its rounding is far below the band's margin)
            offset = np.subtract(self.positions[:, 0], 0.5 * (lo + hi))
            near = np.flatnonzero(np.abs(offset, out=offset) <= 0.5 * (hi - lo) + self._reach)
            if near.size == 0:
                return np.zeros(pts.shape[0])
            if 2 * near.size <= m:      # else keeping them all is cheaper than gathering
                cols = near
        origin = pts[0]
        p = pts - origin
        if cols is not None and pts.shape[0] < self.FULL_PRODUCT_POINTS:
            q = self.positions[cols] - origin
            w = self.widths[cols]
            pq = p @ q.T
        else:
            q = self.positions - origin
            w = self.widths
            pq = p @ q.T
            if cols is not None:
                pq, q, w = pq[:, cols], q[cols], w[cols]
        r2 = (p * p).sum(1)[:, None] + (q * q).sum(1)[None, :] - 2.0 * pq
        rows, near_cols = np.nonzero(r2 < (self.cutoff_widths * w) ** 2)
        inv_w2, inv_w3, _ = self._kernel_constants(w[near_cols], cut=False)
        contrib = inv_w3 * np.exp(-np.maximum(r2[rows, near_cols], 0.0) * inv_w2)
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
        if n == 0 or self.widths.shape[0] == 0:
            return np.zeros(n)
        if n * self.widths.shape[0] <= self.DENSE_PAIRS:
            return self._kernel_sum_dense(pts)
        out = np.zeros(n)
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


def concentration_from_filaments(positions: np.ndarray, widths: np.ndarray,
                                 points: np.ndarray, molecules: float,
                                 concentration_scale: float = 1.0,
                                 cutoff_widths: float = 3.0) -> np.ndarray:
    """Odour concentration at ``points`` from a filament snapshot (7.17, squared distance).

    This is the function the simulated odour driver applies to the ``FilamentArray`` the world
    publishes (``x, y, z, width, molecules_per_filament, concentration_scale``); it gives the
    same values as :meth:`FilamentPlume.concentration` for the same snapshot.

    Parameters
    ----------
    positions : ndarray, shape (M, 3)
        m, filament centres.
    widths : ndarray, shape (M,)
        m, filament widths w_i.
    points : ndarray, shape (N, 3) or (3,)
        m, query points.
    molecules : float
        molecules per filament, s of (7.17).
    concentration_scale : float
        factor mapping kernel sums to the world's concentration units.
    cutoff_widths : float
        contributions beyond this many widths are dropped.

    Returns
    -------
    ndarray, shape (N,)
        concentration at each point, ``scale * sum_i s / w_i^3 exp(-|p - p_i|^2 / w_i^2)``.
    """
    index = FilamentIndex(positions, widths, cutoff_widths)
    return concentration_scale * molecules * index.kernel_sum(points)


class FilamentPlume:
    """Bounded ring buffer of odour filaments advected by a flow field (7.15-7.16).

    The active filaments, oldest first, are the rows ``[start, start + count)`` of
    preallocated buffers: a step works in place on views (no per-step concatenation), and
    recycling moves only the rows on the cheaper side of the recycled filaments. The random
    draws are those of the plain-numpy kernel kept in :mod:`plume_sim.core.plume_reference`,
    in the same order from the same generator, so a seed gives the same plume.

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
        self._source = np.asarray(params.source_position, dtype=float)
        self._xy_bounds = tuple(float(v) for v in (self.arena_min[0], self.arena_max[0],
                                                   self.arena_min[1], self.arena_max[1]))
        self._z_bounds = float(self.arena_min[2]), float(self.arena_max[2])
        self._start = 0
        self._m = 0
        self._allocate(min(2 * self.capacity + 64, 4096))       # grown on demand
        self._release_accumulator = 0.0
        self.released = 0
        self.overwritten = 0
        self._index: Optional[FilamentIndex] = None

    def _allocate(self, rows: int) -> None:
        """(Re)allocate the buffers with ``rows`` rows, keeping the active filaments first."""
        s, m = self._start, self._m
        old = getattr(self, '_buf_pos', None)
        self._rows = int(rows)
        pos, w2, birth = np.empty((rows, 3)), np.empty(rows), np.empty(rows)
        if old is not None and m:
            pos[:m] = self._buf_pos[s:s + m]
            w2[:m] = self._buf_w2[s:s + m]
            birth[:m] = self._buf_birth[s:s + m]
        self._buf_pos, self._buf_w2, self._buf_birth = pos, w2, birth
        self._start = 0
        # scratch for one step: the random walk draws, z reflection, inside-arena masks
        self._noise = np.empty((rows, 3))
        self._ztmp = np.empty(rows)
        self._keep = np.empty(rows, dtype=bool)
        self._mask = np.empty(rows, dtype=bool)

    def _reserve(self, total: int) -> None:
        """Make room for ``total`` rows from the window start (slide to the front or grow)."""
        if self._start + total <= self._rows:
            return
        if total > self._rows // 2:
            self._allocate(2 * total + 64)
            return
        s, m = self._start, self._m
        # the window moves to the front; it cannot overlap itself (m < total <= rows/2 < s)
        self._buf_pos[:m] = self._buf_pos[s:s + m]
        self._buf_w2[:m] = self._buf_w2[s:s + m]
        self._buf_birth[:m] = self._buf_birth[s:s + m]
        self._start = 0

    # -- state -------------------------------------------------------------------------
    @property
    def _pos(self) -> np.ndarray:
        return self._buf_pos[self._start:self._start + self._m]

    @property
    def _w2(self) -> np.ndarray:
        return self._buf_w2[self._start:self._start + self._m]

    @property
    def _birth(self) -> np.ndarray:
        return self._buf_birth[self._start:self._start + self._m]

    @property
    def source_position(self) -> np.ndarray:
        """m, source centre (3,)."""
        return np.asarray(self.params.source_position, dtype=float)

    @property
    def count(self) -> int:
        """Number of active filaments."""
        return self._m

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

    def _source_samples(self, out: np.ndarray) -> None:
        """Fill ``out`` (n, 3) with uniform points in the source sphere, reflected vertically."""
        n = out.shape[0]
        direction = self.rng.normal(size=(n, 3))
        norm = np.sqrt(np.square(direction).sum(axis=1, keepdims=True))
        if not norm.all():
            norm[norm == 0] = 1.0
        radius = self.params.source_radius * self.rng.random((n, 1)) ** (1.0 / 3.0)
        direction /= norm
        direction *= radius
        np.add(direction, self._source, out=out)
        self._reflect_vertical(out[:, 2], norm[:, 0])

    def _reflect_vertical(self, z: np.ndarray, tmp: np.ndarray) -> None:
        """Reflect heights ``z`` (a view, changed in place) off the floor and the ceiling.

        ``max(z, 2 lo - z)`` is ``2 lo - z`` exactly when ``z < lo`` (and ``z`` otherwise),
        likewise ``min(z, 2 hi - z)`` at the ceiling; then clip, as the reference does. After
        the floor reflection every ``z >= lo``, so with nothing above the ceiling the rest is
        the identity and is skipped.
        """
        lo, hi = self._z_bounds
        column = z.copy()                     # contiguous: ufuncs on it are faster
        np.subtract(2 * lo, column, out=tmp)
        np.maximum(column, tmp, out=column)
        if column.size and not column.max() <= hi:          # (a NaN takes this path too)
            np.subtract(2 * hi, column, out=tmp)
            np.minimum(column, tmp, out=column)
            np.maximum(column, lo, out=column)
            np.minimum(column, hi, out=column)
        z[...] = column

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
        m = self._m
        # Release new filaments with a uniform sub-step age (no clumping at large dt); they
        # are moved together with the old ones, each by its own age. Draw order (as in the
        # reference): Poisson count, ages, directions, radii, then the random walk.
        n = self._release_count(dt)
        total = m + n
        self._reserve(total)
        s = self._start
        pos = self._buf_pos[s:s + total]
        w2 = self._buf_w2[s:s + total]
        if n:
            age = self.rng.random(n) * dt
            self._source_samples(pos[m:])
            w2[m:] = self.params.initial_width ** 2
            self._buf_birth[s + m:s + total] = t + dt - age
            self.released += n
        self._m = total
        if total:
            noise = self._noise[:total]
            self.rng.standard_normal(out=noise)      # the draws of rng.normal(size=(M, 3))
            # (7.15) advection by the local flow plus a Wiener random walk scaled by sqrt(dt)
            v = np.asarray(flow(pos, t), dtype=float)
            if v.shape != pos.shape or not v.flags.writeable:
                v = np.broadcast_to(v, pos.shape).copy()
            v[:m] *= dt
            noise[:m] *= self.params.random_walk_std * math.sqrt(dt)
            if n:
                v[m:] *= age[:, None]
                noise[m:] *= (self.params.random_walk_std * np.sqrt(age))[:, None]
            pos += v
            pos += noise
            self._reflect_vertical(pos[:, 2], self._ztmp[:total])
            # (7.16) dw/dt = gamma / (2 w)  <=>  w^2 += gamma dt (exact step, see module doc)
            w2[:m] += self.params.growth_rate * dt
            if n:
                w2[m:] += self.params.growth_rate * age
        self._recycle()

    def _recycle(self) -> None:
        """Drop filaments that left the arena horizontally; bound the storage.

        Ring buffer: when more than ``capacity`` filaments are inside, the oldest are
        overwritten first, as in the DISAL plug-in.
        """
        total = self._m
        if not total:
            return
        pos = self._pos
        keep, mask = self._keep[:total], self._mask[:total]
        # (contiguous copies of the columns: ufuncs on them are faster than on the views)
        x, y = pos[:, 0].copy(), pos[:, 1].copy()
        x_lo, x_hi, y_lo, y_hi = self._xy_bounds
        np.greater_equal(x, x_lo, out=keep)
        keep &= np.less_equal(x, x_hi, out=mask)
        keep &= np.greater_equal(y, y_lo, out=mask)
        keep &= np.less_equal(y, y_hi, out=mask)
        kept = int(np.count_nonzero(keep))
        extra = kept - self.capacity
        if extra > 0:
            keep[np.flatnonzero(keep)[:extra]] = False
            self.overwritten += extra
            kept = self.capacity
        if kept == total:
            return
        gone = np.flatnonzero(~keep)
        first, last = int(gone[0]), int(gone[-1])
        s = self._start
        buffers = (self._buf_pos, self._buf_w2, self._buf_birth)
        if last + 1 == gone.size:
            # only the oldest left: the window just starts later
            self._start = s + gone.size
        elif last + 1 - gone.size <= total - first - gone.size:
            # move the survivors older than the last dropped one forward (order kept)
            rows = s + np.flatnonzero(keep[:last])
            new_start = s + gone.size
            for buf in buffers:
                buf[new_start:s + last + 1] = buf[rows]
            self._start = new_start
        else:
            # move the survivors younger than the first dropped one back
            rows = s + first + np.flatnonzero(keep[first:])
            for buf in buffers:
                buf[s + first:s + first + rows.size] = buf[rows]
        self._m = kept

    # -- sensing -----------------------------------------------------------------------
    def index(self) -> FilamentIndex:
        """Grid hash of the current snapshot (cached until the next step)."""
        if self._index is None:
            pos, width = self.filaments()
            self._index = FilamentIndex(pos, width, self.params.cutoff_widths)
        return self._index

    def concentration(self, points: np.ndarray) -> np.ndarray:
        """Concentration (world units) at points (N, 3) m, (7.17) with squared distance."""
        return (self.params.concentration_scale * self.params.molecules_per_filament
                * self.index().kernel_sum(points))

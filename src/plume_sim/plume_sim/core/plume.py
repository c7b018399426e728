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
evaluated with a cut-off at ``cutoff_widths`` filament widths; a large query uses a uniform
grid hash in x-y, so its cost grows with the number of filaments near the query points, not
the total. The step and the few-point sum are compiled (:mod:`plume_sim.core.plume_kernels`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Callable, Optional, Tuple

import numpy as np

from plume_sim.core import plume_kernels as kernels
from plume_sim.core.flow import UniformFlow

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
        self._grid_built = False

    #: below this many point-filament pairs a dense evaluation beats building the hash
    DENSE_PAIRS = 40000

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
        # Kernel sum of (7.17) over every filament within the cut-off of each point (compiled)
        out = np.empty(pts.shape[0])
        kernels.kernel_sum(_c(self.positions), _c(self.widths), 0, self.widths.shape[0],
                           _c(pts), self.cutoff_widths, out)
        return out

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


def _c(array: np.ndarray) -> np.ndarray:
    """Return ``array`` as a C-contiguous, writeable float64 array (the compiled kernels' type)."""
    if array.dtype == np.float64 and array.flags.c_contiguous and array.flags.writeable:
        return array
    return np.array(array, dtype=np.float64, order='C')


class FilamentPlume:
    """Bounded ring buffer of odour filaments advected by a flow field (7.15-7.16).

    The active filaments, oldest first, are the rows ``[start, start + count)`` of
    preallocated buffers, stepped in place by the compiled kernels of
    :mod:`plume_sim.core.plume_kernels` (release, advection, the random walk, reflection,
    growth, recycling). The random draws are those of the plain-numpy kernel kept in
    :mod:`plume_sim.core.plume_reference`, in the same order from the same generator (its
    PCG64 state advanced in place), so a seed gives the same plume.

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
        # the generator's state words, advanced by the kernels (None: numpy draws instead)
        self._words = kernels.pcg64_words(rng)
        self.arena_min = np.asarray(arena[0], dtype=float)
        self.arena_max = np.asarray(arena[1], dtype=float)
        self.capacity = int(params.max_filaments)
        self._source = np.array(params.source_position, dtype=float)
        self._bounds = np.array([self.arena_min[0], self.arena_max[0], self.arena_min[1],
                                 self.arena_max[1], self.arena_min[2], self.arena_max[2]],
                                dtype=float)
        self._start = 0
        self._m = 0
        self._allocate(min(2 * self.capacity + 64, 4096))       # grown on demand
        self._release_scratch(8)
        self._release_accumulator = 0.0
        self.released = 0
        self.overwritten = 0
        self._index: Optional[FilamentIndex] = None

    def _allocate(self, rows: int) -> None:
        """(Re)allocate the buffers with ``rows`` rows, keeping the active filaments first."""
        s, m = self._start, self._m
        old = getattr(self, '_buf_pos', None)
        self._rows = int(rows)
        pos, w2, width, birth = np.empty((rows, 3)), np.empty(rows), np.empty(rows), \
            np.empty(rows)
        if old is not None and m:
            pos[:m] = self._buf_pos[s:s + m]
            w2[:m] = self._buf_w2[s:s + m]
            width[:m] = self._buf_width[s:s + m]
            birth[:m] = self._buf_birth[s:s + m]
        self._buf_pos, self._buf_w2, self._buf_width, self._buf_birth = pos, w2, width, birth
        self._start = 0
        # scratch for one step: the random walk draws, the kept mask
        self._noise = np.empty((rows, 3))
        self._keep = np.empty(rows, dtype=np.bool_)

    def _release_scratch(self, n: int) -> None:
        """(Re)allocate the release draws' scratch for ``n`` filaments."""
        self._ages, self._directions = np.empty(n), np.empty((n, 3))
        self._uniforms = np.empty(n)

    def _reserve(self, total: int) -> None:
        """Make room for ``total`` rows from the window start (slide to the front or grow)."""
        if self._start + total <= self._rows:
            return
        if total > self._rows // 2:
            self._allocate(2 * total + 64)
            return
        s, m = self._start, self._m
        # the window moves to the front; it cannot overlap itself (m < total <= rows/2 < s)
        for buf in (self._buf_pos, self._buf_w2, self._buf_width, self._buf_birth):
            buf[:m] = buf[s:s + m]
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
        s, m = self._start, self._m
        return self._buf_pos[s:s + m].copy(), self._buf_width[s:s + m].copy()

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

    def _draw(self, n: int, total: int, dt: float) -> None:
        """Draw the step's random numbers into the scratch (the reference's calls, in order)."""
        if n > self._ages.shape[0]:
            self._release_scratch(2 * n)
        if self._words is not None:
            kernels.draw(self._words, n, total, dt, self._ages, self._directions,
                         self._uniforms, self._noise)
            return
        rng = self.rng
        if n:
            self._ages[:n] = rng.random(n) * dt
            self._directions[:n] = rng.normal(size=(n, 3))
            self._uniforms[:n] = rng.random((n, 1))[:, 0]
        rng.standard_normal(out=self._noise[:total])     # the draws of rng.normal(size=(M, 3))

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
        if not total:
            return
        self._reserve(total)
        s = self._start
        self._draw(n, total, dt)
        bounds = self._bounds
        if n:
            # numpy's power, as the reference (its SIMD loop rounds unlike the C library)
            radius = self.params.source_radius * self._uniforms[:n, None] ** (1.0 / 3.0)
            kernels.release(self._buf_pos, self._buf_w2, self._buf_birth, s + m, n,
                            self._ages, self._directions, radius[:, 0], self._source,
                            self.params.initial_width ** 2, t + dt, bounds[4], bounds[5])
            self.released += n
        if getattr(flow, '__func__', None) is UniformFlow.velocity:
            v = flow.__self__.mean_velocity.reshape(1, 3)       # the same vector everywhere
        else:
            v = np.asarray(flow(self._buf_pos[s:s + total], t), dtype=float)
            if v.shape == (3,):
                v = v.reshape(1, 3)
            elif v.shape != (total, 3):
                v = np.broadcast_to(v, (total, 3))
        # (7.15) advection plus a Wiener random walk scaled by sqrt(dt); (7.16) w^2 += gamma dt
        # (the exact step, see the module doc); recycling and the ring buffer
        self._start, self._m, overwritten = kernels.advance(
            self._buf_pos, self._buf_w2, self._buf_width, self._buf_birth, s, m, n, self._ages,
            self._noise, _c(v), dt, self.params.random_walk_std, self.params.growth_rate,
            bounds, self.capacity, self._keep)
        self.overwritten += overwritten

    # -- sensing -----------------------------------------------------------------------
    def index(self) -> FilamentIndex:
        """Grid hash of the current snapshot (cached until the next step)."""
        if self._index is None:
            pos, width = self.filaments()
            self._index = FilamentIndex(pos, width, self.params.cutoff_widths)
        return self._index

    def concentration(self, points: np.ndarray) -> np.ndarray:
        """Concentration (world units) at points (N, 3) m, (7.17) with squared distance."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        if pts.shape[0] * self._m > FilamentIndex.DENSE_PAIRS:
            sums = self.index().kernel_sum(pts)
        else:                             # few points: on the buffers, as the index would
            sums = np.empty(pts.shape[0])
            kernels.kernel_sum(self._buf_pos, self._buf_width, self._start, self._m, _c(pts),
                               self.params.cutoff_widths, sums)
        return (self.params.concentration_scale * self.params.molecules_per_filament
                * sums)

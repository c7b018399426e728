"""Wind and water-current fields (thesis 7.14 laminar wind; Farrell-style meander; CFD grids).

Every flow answers ``velocity(points (N, 3), t) -> (N, 3)`` in m/s, the direction the flow
blows **to** (map frame), and ``step(t, dt)`` to advance any internal state. The world's
sensors report the direction the flow comes **from**; that conversion belongs to the sensor
models, not here.
"""

from __future__ import annotations

import pathlib
from typing import Optional, Sequence, Union

import numpy as np
from plume_common.guards import vector3

from plume_sim.core import plume_kernels as kernels
from plume_sim.core.currents import make_marine_current


class UniformFlow:
    """Constant laminar flow (7.14: 1 m/s in the wind-tunnel scenarios).

    Parameters
    ----------
    velocity : sequence of 3 float
        m/s, flow velocity (direction it blows to).
    """

    def __init__(self, velocity: Sequence[float]) -> None:
        self.mean_velocity = vector3(velocity, 'flow.velocity')

    def check_mean_velocity(self, velocity: Sequence[float]) -> np.ndarray:
        """Return ``velocity`` (m/s) as an array if it can be the flow; else ValueError."""
        return vector3(velocity, 'flow velocity')

    def set_mean_velocity(self, velocity: Sequence[float]) -> None:
        """Change the flow (m/s, direction it blows to) from now on (a scripted event)."""
        self.mean_velocity = self.check_mean_velocity(velocity)

    def step(self, t: float, dt: float) -> None:
        """Nothing to advance (steady flow)."""

    def velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        """Return the flow velocity (N, 3) m/s at points (N, 3)."""
        n = np.asarray(points).reshape(-1, 3).shape[0]
        out = np.empty((n, 3))
        out[:] = self.mean_velocity
        return out


class FrozenSeries:
    """Ornstein-Uhlenbeck (coloured) noise sampled on a fixed grid, advected with the flow.

    Taylor's frozen-turbulence hypothesis: what the inlet saw at ``t - xi / U`` is what a point
    ``xi`` metres downstream sees at ``t``. One scalar OU process per channel is kept at a
    fixed sample period (independent of the world step), so statistics do not depend on dt.

    Parameters
    ----------
    rng : numpy.random.Generator
        noise stream.
    std : float or sequence
        stationary standard deviation per channel.
    correlation_time : float
        s, OU correlation time.
    history : float
        s, how far back the series is kept (arena length / mean speed, plus margin).
    sample_period : float
        s, internal sample period of the series.
    """

    def __init__(self, rng: np.random.Generator, std: Union[float, Sequence[float]],
                 correlation_time: float, history: float, sample_period: float = 0.1) -> None:
        if correlation_time <= 0:
            raise ValueError(f'correlation_time must be > 0, got {correlation_time!r}')
        if sample_period <= 0:
            raise ValueError(f'sample_period must be > 0, got {sample_period!r}')
        self.rng = rng
        self.std = np.atleast_1d(np.asarray(std, dtype=float))
        self.tau = float(correlation_time)
        self.period = float(sample_period)
        self.n = int(np.ceil(max(history, sample_period) / sample_period)) + 2
        self._phi = np.exp(-self.period / self.tau)
        # Start in the stationary distribution so there is no warm-up transient.
        self._buf = np.zeros((self.n, self.std.size))
        x = self.rng.normal(size=self.std.size) * self.std
        for k in range(self.n):
            self._buf[k] = x
            x = self._phi * x + np.sqrt(1 - self._phi ** 2) * self.std * \
                self.rng.normal(size=self.std.size)
        self._head = self.n - 1          # index of the newest sample
        self._t_head = 0.0               # time of the newest sample

    def advance_to(self, t: float) -> None:
        """Generate samples up to time ``t`` (s)."""
        while self._t_head + self.period <= t + 1e-12:
            x = self._buf[self._head]
            x = self._phi * x + np.sqrt(1 - self._phi ** 2) * self.std * \
                self.rng.normal(size=self.std.size)
            self._head = (self._head + 1) % self.n
            self._buf[self._head] = x
            self._t_head += self.period

    def at_lag(self, lag: np.ndarray) -> np.ndarray:
        """Return the series (N, channels) ``lag`` seconds before the newest sample."""
        # lag clipped to the kept history, linear interpolation between the samples around it
        # (compiled: plume_kernels.frozen_lag)
        lag = np.array(lag, dtype=float, ndmin=1).reshape(-1)
        out = np.empty((lag.shape[0], self._buf.shape[1]))
        kernels.frozen_lag(lag, self._buf, self._head, self.period, out)
        return out


class MeanderingFlow:
    """Meandering wind: uniform mean flow plus a coloured-noise crosswind gust, frozen in flow.

    A cheap stand-in for Farrell et al.'s (2002) coloured-noise wind model: the direction at the
    inlet wanders as an OU process of standard deviation ``direction_std`` (rad) and correlation
    time ``correlation_time`` (s), and the perturbation is carried downstream at the mean speed,
    so the plume meanders coherently instead of just diffusing.

    Parameters
    ----------
    velocity : sequence of 3 float
        m/s, mean velocity (must be non-zero; it sets the advection direction).
    rng : numpy.random.Generator
        noise stream.
    direction_std : float
        rad, standard deviation of the horizontal direction perturbation.
    speed_std : float
        m/s, standard deviation of the along-flow speed perturbation.
    correlation_time : float
        s, OU correlation time of the perturbations.
    inlet : sequence of 3 float
        m, a point on the inlet plane (where the perturbation enters).
    length : float
        m, downstream extent to keep history for.
    """

    def __init__(self, velocity: Sequence[float], rng: np.random.Generator,
                 direction_std: float = 0.15, speed_std: float = 0.05,
                 correlation_time: float = 5.0, inlet: Sequence[float] = (0.0, 0.0, 0.0),
                 length: float = 30.0) -> None:
        self.set_mean_velocity(velocity)
        self.inlet = vector3(inlet, 'flow.inlet')
        self.series = FrozenSeries(rng, [direction_std, speed_std], correlation_time,
                                   history=length / self.speed * 1.2)
        self._t = 0.0

    def check_mean_velocity(self, velocity: Sequence[float]) -> np.ndarray:
        """Return ``velocity`` (m/s) as an array if it can be the mean; else ValueError."""
        mean = vector3(velocity, 'flow.velocity')
        if not float(np.linalg.norm(mean[:2])) > 0:
            raise ValueError('flow.velocity must have a non-zero horizontal part for a '
                             'meandering flow')
        return mean

    def set_mean_velocity(self, velocity: Sequence[float]) -> None:
        """Change the mean flow (m/s, direction it blows to) from now on.

        The perturbation series keeps its history and its inlet plane: after a change it is
        carried along the new direction at the new speed (lags beyond the kept history use
        the oldest sample).
        """
        self.mean_velocity = self.check_mean_velocity(velocity)
        self.speed = float(np.linalg.norm(self.mean_velocity[:2]))
        self.along = np.array([self.mean_velocity[0], self.mean_velocity[1], 0.0]) / self.speed
        self.cross = np.array([-self.along[1], self.along[0], 0.0])

    def step(self, t: float, dt: float) -> None:
        """Advance the inlet perturbation to ``t + dt``."""
        self._t = t + dt
        self.series.advance_to(self._t)

    def velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        """Return the flow velocity (N, 3) m/s at points (N, 3) at the current time."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        downstream = (pts - self.inlet) @ self.along
        pert = self.series.at_lag(np.maximum(downstream, 0.0) / self.speed)
        angle = pert[:, 0]
        speed = self.speed + pert[:, 1]
        # (cos a along + sin a cross) speed, vertical mean_velocity[2] (cos and sin: numpy's)
        v = np.empty((pts.shape[0], 3))
        kernels.meander_velocity(np.cos(angle), np.sin(angle), speed, self.along, self.cross,
                                 float(self.mean_velocity[2]), v)
        return v


CSV_ALIASES = {'x': ('x', 'points:0', 'points_0'), 'y': ('y', 'points:1', 'points_1'),
               'z': ('z', 'points:2', 'points_2'), 'u': ('u', 'u:0', 'velocity:0', 'u_0'),
               'v': ('v', 'u:1', 'velocity:1', 'u_1'), 'w': ('w', 'u:2', 'velocity:2', 'u_2'),
               'salinity': ('salinity', 's', 'salinity_ppt')}


def read_csv_grid(path: Union[str, pathlib.Path], fields: Sequence[str],
                  optional: Sequence[str] = ()) -> dict:
    """Read a CSV point table (header row) on a complete regular grid into axes and arrays.

    Column names are matched case-insensitively, with ParaView "cell centers" aliases
    (``Points:0``, ``U:0``, ...). Returns ``{'x', 'y'[, 'z'], <field>: ndarray on the grid}``.

    Raises
    ------
    ValueError
        naming a missing column or a table that is not a complete grid.
    """
    import csv
    path = pathlib.Path(path)
    with open(path, newline='') as f:
        reader = csv.reader(f)
        header = [h.strip().strip('"').lower() for h in next(reader)]
        rows = [r for r in reader if r]
    data = np.array(rows, dtype=float)

    def column(name):
        for alias in CSV_ALIASES.get(name, (name,)):
            if alias in header:
                return data[:, header.index(alias)]
        return None
    out = {}
    coords = []
    for axis in ('x', 'y', 'z'):
        col = column(axis)
        if col is None and axis != 'z':
            raise ValueError(f'{path}: missing column {axis!r} (header {header})')
        if col is not None:
            coords.append((axis, col))
    index = []
    for axis, col in coords:
        values, inverse = np.unique(np.round(col, 9), return_inverse=True)
        out[axis] = values
        index.append(inverse)
    shape = tuple(out[a].size for a, _ in coords)
    if int(np.prod(shape)) != data.shape[0]:
        raise ValueError(f'{path}: {data.shape[0]} rows do not form a complete '
                         f'{"x".join(map(str, shape))} grid')
    for name in list(fields) + list(optional):
        col = column(name)
        if col is None:
            if name in fields:
                raise ValueError(f'{path}: missing column {name!r} (header {header})')
            continue
        grid = np.full(shape, np.nan)
        grid[tuple(index)] = col
        out[name] = grid
    return out


class GriddedFlow:
    """Steady flow interpolated (trilinear) from a grid, e.g. a CFD export.

    File formats: ``.npz`` with arrays ``x``, ``y`` (and optionally ``z``) holding the grid axes
    in m and ``u``, ``v`` (and optionally ``w``) of shape (len(x), len(y)[, len(z)]) in m/s; or
    ``.csv`` with one row per grid point and columns ``x, y[, z], u, v[, w]`` (ParaView
    ``Points:0..2``, ``U:0..2`` also accepted). Points outside the grid take the nearest grid
    value.

    Parameters
    ----------
    x, y : ndarray
        m, grid axes (strictly increasing).
    u, v : ndarray
        m/s, velocity components on the grid.
    z : ndarray, optional
        m, vertical axis; without it the field is 2D (same at every height).
    w : ndarray, optional
        m/s, vertical component (zero if absent).
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray,
                 z: Optional[np.ndarray] = None, w: Optional[np.ndarray] = None) -> None:
        from scipy.interpolate import RegularGridInterpolator
        axes = [np.asarray(x, float), np.asarray(y, float)]
        if z is not None:
            axes.append(np.asarray(z, float))
        shape = tuple(a.size for a in axes)
        for name, arr in (('u', u), ('v', v)) + ((('w', w),) if w is not None else ()):
            if np.asarray(arr).shape != shape:
                raise ValueError(f'gridded flow: {name} has shape {np.asarray(arr).shape}, '
                                 f'expected {shape} from the axes')
        for i, a in enumerate(axes):
            if a.size < 2 or np.any(np.diff(a) <= 0):
                raise ValueError(f'gridded flow: axis {"xyz"[i]} must be strictly increasing '
                                 'with at least 2 points')
        comps = [np.asarray(u, float), np.asarray(v, float),
                 np.zeros(shape) if w is None else np.asarray(w, float)]
        data = np.stack(comps, axis=-1)
        self._dims = len(axes)
        self._lo = np.array([a[0] for a in axes])
        self._hi = np.array([a[-1] for a in axes])
        self._interp = RegularGridInterpolator(axes, data, bounds_error=False, fill_value=None)
        self.mean_velocity = data.reshape(-1, 3).mean(axis=0)

    @classmethod
    def from_file(cls, path: Union[str, pathlib.Path]) -> 'GriddedFlow':
        """Load a grid from an ``.npz`` or ``.csv`` file (see the class docstring)."""
        path = pathlib.Path(path)
        if not path.exists():
            raise ValueError(f'flow.file: {path} does not exist')
        if path.suffix.lower() == '.csv':
            g = read_csv_grid(path, ('u', 'v'), ('w',))
            return cls(g['x'], g['y'], g['u'], g['v'], g.get('z'), g.get('w'))
        with np.load(path) as data:
            missing = [k for k in ('x', 'y', 'u', 'v') if k not in data]
            if missing:
                raise ValueError(f'flow.file {path}: missing array(s) {missing}')
            return cls(data['x'], data['y'], data['u'], data['v'],
                       data['z'] if 'z' in data else None, data['w'] if 'w' in data else None)

    def step(self, t: float, dt: float) -> None:
        """Nothing to advance (steady field)."""

    def velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        """Return the interpolated velocity (N, 3) m/s at points (N, 3)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)[:, :self._dims]
        return self._interp(np.clip(pts, self._lo, self._hi))


def make_flow(cfg: dict, rng: np.random.Generator, inlet: Sequence[float],
              length: float):
    """Build a flow from a config dict.

    Parameters
    ----------
    cfg : dict
        ``{'model': 'uniform'|'meandering'|'gridded', 'velocity': [vx, vy, vz], ...}``;
        meandering adds ``direction_std``, ``speed_std``, ``correlation_time``; gridded needs
        ``file``; ``marine_current`` is :func:`plume_sim.core.currents.make_marine_current`.
    rng : numpy.random.Generator
        stream for stochastic flows.
    inlet : sequence of 3 float
        m, point on the inlet plane (meandering flow).
    length : float
        m, downstream extent of the arena.
    """
    model = cfg.get('model', 'uniform')
    if model == 'marine_current':         # Part V non-uniform current (plume_sim.core.currents)
        return make_marine_current(cfg, rng)
    known = {'uniform': {'model', 'velocity'},
             'meandering': {'model', 'velocity', 'direction_std', 'speed_std',
                            'correlation_time'},
             'gridded': {'model', 'file'}}
    if model not in known:
        raise ValueError(f"flow.model must be one of {sorted(known)}, got {model!r}")
    unknown = set(cfg) - known[model]
    if unknown:
        raise ValueError(f'flow: unknown field(s) {sorted(unknown)} for model {model!r}')
    if model == 'uniform':
        return UniformFlow(cfg.get('velocity', (-1.0, 0.0, 0.0)))
    if model == 'meandering':
        numbers = {}
        for key, default in (('direction_std', 0.15), ('speed_std', 0.05),
                             ('correlation_time', 5.0)):
            try:
                numbers[key] = float(cfg.get(key, default))
            except (TypeError, ValueError):
                raise ValueError(f'flow.{key} must be a number, got {cfg[key]!r}') from None
        return MeanderingFlow(cfg.get('velocity', (-1.0, 0.0, 0.0)), rng, inlet=inlet,
                              length=length, **numbers)
    if 'file' not in cfg:
        raise ValueError('flow.file is required for the gridded flow model')
    return GriddedFlow.from_file(cfg['file'])

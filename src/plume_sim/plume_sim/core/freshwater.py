"""Near-surface freshwater plume in a saltwater current (Part V, 25.1), without CFD.

The thesis traces a Fluent plume: a 1 cm hose at the surface releasing 1 kg/s of fresh water
(0 ppt) into a 5 cm/s current of 35 ppt sea water, in a 108 m x 40 m x 4 m volume; the plume
measures about 75 m x 25 m x 2 m at S <= 34.98 ppt. We have no CFD, so the default field is an
analytic surface-attached Gaussian plume shaped to those dimensions:

* freshwater fraction on the centre line decays log-linearly from ``source_fraction`` at the
  hose to the 34.98 ppt threshold at ``length`` m downstream. The default 0.03 (1.05 ppt of
  freshness at the hose, 0.6 ppt 10 m down-flow, 0.07 ppt at 50 m) follows 25.1, which calls
  the half-normal sensor noise of sigma 0.1 ppt "the same order of magnitude of the salinity
  differences between the plume and the medium", and a round jet's centre-line dilution
  ``c / c0 = 5.6 D / xi`` (Fischer et al. 1979; D = 1.13 cm: 0.4 ppt at 5 m, 0.04 ppt at
  50 m). The former default 0.5 (17.5 ppt at the hose, 11 ppt 5 m down-flow) was a hundred
  times that: a leader crossing the hose's core read several ppt, and (24.8), whose gain
  k_cw = 0.05 was chosen for tenths of a ppt, threw the formation wide within seconds;
* the crosswind spread grows linearly downstream, with the slope chosen so that the
  34.98 ppt contour is at most ``width`` m wide (the maximum of ``xi^2 (1 - xi / L)`` is at
  ``xi = 2 L / 3``, which fixes the slope);
* the depth spread follows the hose's jet: 1 kg/s through a 1 cm x 1 cm outlet leaves at
  about 10 m/s, and a turbulent round jet's concentration profile widens by ``jet_spread``
  (0.09: a Gaussian standard deviation of 0.09 xi, the 1/e half-width of 0.127 xi of
  Fischer et al. 1979, "Mixing in Inland and Coastal Waters", ch. 9) until its speed has
  decayed to the current's (~10 m from the hose); beyond that the buoyant fresh water stays
  near the surface, so the spread saturates:
  ``sigma_z = 0.05 + s (1 - exp(-jet_spread xi / s))``, with ``s`` solved so that the
  34.98 ppt contour is at most ``depth`` m deep (Fig 25.1's 2 m). ``jet_spread = 0`` keeps
  the former linear law ``sigma_z = 0.05 + slope xi`` (deepest at ``xi = 2 L / 3``), under
  which a 0.5 m-deep AUV read 2 % of the surface freshness 5 m from the hose and 24 % at
  10 m (the jet law: 46 % and 72 %);
* fresh water is buoyant, so the vertical profile is a half Gaussian below the surface;
* "patchy in time": the fraction is modulated by a coloured-noise intermittency factor and the
  centre line meanders crosswind, both carried downstream with the current (frozen flow).

:class:`GriddedSalinity` loads a gridded field (e.g. a CFD export: surface and 0.5 m profiles)
to replace it. Sensor noise (half-normal, sigma 0.1 ppt, saturated at the ambient 35 ppt;
25.1) is :func:`half_normal_salinity_noise`; the world's ``salinity()`` is noise-free truth.
"""

from __future__ import annotations

import math
import pathlib
from typing import Optional, Sequence, Union

import numpy as np

from plume_sim.core.flow import FrozenSeries, read_csv_grid

AMBIENT_SALINITY = 35.0      # ppt, sea water of the lagoon scenario (25.1)
THRESHOLD_SALINITY = 34.98   # ppt, contour used for the plume size in Fig 25.1
#: growth of the depth spread near the hose: a round jet's concentration sigma ~ 0.09 xi
JET_SPREAD = 0.09
SURFACE_SPREAD = 0.05        # m, depth spread at the outlet (the 1 cm hose at the surface)
#: freshwater fraction on the centre line at the hose: 1.05 ppt of freshness (see the docstring)
SOURCE_FRACTION = 0.03


def half_normal_salinity_noise(salinity: np.ndarray, rng: np.random.Generator,
                               sigma: float = 0.1, ambient: float = AMBIENT_SALINITY
                               ) -> np.ndarray:
    """Add half-normal noise and saturate at the ambient salinity (25.1).

    Parameters
    ----------
    salinity : ndarray
        ppt, true salinity.
    rng : numpy.random.Generator
        noise stream.
    sigma : float
        ppt, scale of the half-normal distribution.
    ambient : float
        ppt, saturation value (fresh water can never raise the salinity).
    """
    s = np.asarray(salinity, float)
    return np.minimum(s + np.abs(rng.normal(size=s.shape)) * sigma, ambient)


def _saturated_spread(length: float, decay: float, depth: float, jet_spread: float) -> float:
    """Solve the saturation ``s`` of the jet-like depth spread for a contour ``depth`` m deep.

    The 34.98 ppt contour lies ``sigma_z(xi) sqrt(2 decay (1 - xi / L))`` below the surface;
    its deepest point grows with ``s``, so bisection finds the ``s`` that makes it ``depth``.
    """
    xi = np.linspace(0.0, length, 3001)
    reach = np.sqrt(2.0 * decay * (1.0 - xi / length))

    def deepest(s: float) -> float:
        return float(np.max((SURFACE_SPREAD + s * -np.expm1(-jet_spread * xi / s)) * reach))

    if deepest(1e-6) >= depth:
        raise ValueError(f'salinity.depth {depth!r} is too shallow for the jet spread')
    lo, hi = 1e-6, 1.0
    while deepest(hi) < depth:
        hi *= 2.0
        if hi > 1e6:
            raise ValueError(f'salinity.jet_spread {jet_spread!r} cannot reach depth {depth!r}')
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if deepest(mid) < depth else (lo, mid)
    return 0.5 * (lo + hi)


class _Patchiness:
    """Coloured-noise intermittency and crosswind meander, advected with the current."""

    def __init__(self, rng: np.random.Generator, speed: float, length: float,
                 intermittency_std: float, meander_std: float, correlation_time: float) -> None:
        self.speed = max(float(speed), 1e-3)
        self.enabled = intermittency_std > 0 or meander_std > 0
        self.series = FrozenSeries(rng, [max(intermittency_std, 0.0), max(meander_std, 0.0)],
                                   correlation_time, history=length / self.speed * 1.1,
                                   sample_period=1.0)

    def step(self, t: float, dt: float) -> None:
        self.series.advance_to(t + dt)

    def factors(self, downstream: np.ndarray):
        if not self.enabled:
            return np.ones_like(downstream), np.zeros_like(downstream)
        pert = self.series.at_lag(np.maximum(downstream, 0.0) / self.speed)
        return np.maximum(0.0, 1.0 + pert[:, 0]), pert[:, 1]


class AnalyticFreshwaterPlume:
    """Analytic near-surface freshwater plume (see the module docstring).

    Parameters
    ----------
    source_position : sequence of 3 float
        m, hose outlet (z = 0 is the surface, z < 0 below).
    flow_direction : sequence of 3 float
        direction the current flows to (normalised internally; horizontal).
    current_speed : float
        m/s (0.05 in 25.1).
    rng : numpy.random.Generator
        patchiness stream.
    length, width, depth : float
        m, size of the 34.98 ppt contour (75, 25, 2).
    source_fraction : float
        freshwater fraction on the centre line at the hose.
    ambient : float
        ppt, sea-water salinity.
    intermittency_std : float
        standard deviation of the multiplicative intermittency factor.
    meander_std : float
        m, standard deviation of the centre-line meander at the plume end.
    correlation_time : float
        s, correlation time of the patchiness.
    jet_spread : float
        growth of the depth spread near the hose (d sigma_z / d xi at the outlet); 0 for the
        former linear depth law.
    """

    def __init__(self, source_position: Sequence[float], flow_direction: Sequence[float],
                 current_speed: float, rng: np.random.Generator, length: float = 75.0,
                 width: float = 25.0, depth: float = 2.0,
                 source_fraction: float = SOURCE_FRACTION,
                 ambient: float = AMBIENT_SALINITY, intermittency_std: float = 0.3,
                 meander_std: float = 1.5, correlation_time: float = 60.0,
                 jet_spread: float = JET_SPREAD) -> None:
        for name, value in (('length', length), ('width', width), ('depth', depth),
                            ('current_speed', current_speed)):
            if not value > 0:
                raise ValueError(f'salinity.{name} must be > 0, got {value!r}')
        if not (math.isfinite(jet_spread) and jet_spread >= 0):
            raise ValueError(f'salinity.jet_spread must be >= 0, got {jet_spread!r}')
        threshold = 1.0 - THRESHOLD_SALINITY / ambient
        if not threshold < source_fraction <= 1.0:
            raise ValueError(f'salinity.source_fraction must be in ({threshold:.2e}, 1], got '
                             f'{source_fraction!r}')
        self.source = np.asarray(source_position, float)
        d = np.asarray(flow_direction, float)[:2]
        if np.linalg.norm(d) == 0:
            raise ValueError('salinity: the current must have a horizontal direction')
        d = d / np.linalg.norm(d)
        self.along = np.array([d[0], d[1], 0.0])
        self.cross = np.array([-d[1], d[0], 0.0])
        self.ambient = float(ambient)
        self.length = float(length)
        self.threshold_fraction = threshold
        self.decay = math.log(source_fraction / threshold)       # Lambda
        shape = self.length * math.sqrt(8.0 * self.decay / 27.0)
        self.width_slope = 0.5 * width / shape                    # half-width / (L sqrt(..))
        self.depth_slope = depth / shape
        self.jet_spread = float(jet_spread)
        self.depth_saturation = (_saturated_spread(self.length, self.decay, depth, jet_spread)
                                 if jet_spread > 0 else math.inf)
        self.source_fraction = float(source_fraction)
        self.patches = _Patchiness(rng, current_speed, 1.5 * length, intermittency_std,
                                   meander_std, correlation_time)
        self._meander_scale = 1.0 / self.length

    def step(self, t: float, dt: float) -> None:
        """Advance the patchiness to ``t + dt``."""
        self.patches.step(t, dt)

    def depth_spread(self, downstream: np.ndarray) -> np.ndarray:
        """Return the depth spread sigma_z (m) of the half-Gaussian profile ``downstream`` m."""
        xi = np.maximum(np.asarray(downstream, float), 0.0)
        if self.jet_spread > 0:
            s = self.depth_saturation
            return SURFACE_SPREAD + s * -np.expm1(-self.jet_spread * xi / s)
        return SURFACE_SPREAD + self.depth_slope * xi

    def fraction(self, points: np.ndarray) -> np.ndarray:
        """Freshwater volume fraction (0..1) at points (N, 3) m."""
        pts = np.asarray(points, float).reshape(-1, 3)
        rel = pts - self.source
        xi = rel @ self.along                                     # downstream, m
        eta = rel @ self.cross                                    # crosswind, m
        depth = np.maximum(-pts[:, 2], 0.0)
        intermittency, meander = self.patches.factors(xi)
        xi_pos = np.maximum(xi, 0.0)
        eta = eta - meander * np.clip(xi_pos * self._meander_scale, 0.0, 1.0)
        sigma_y = 0.3 + self.width_slope * xi_pos
        sigma_z = self.depth_spread(xi_pos)
        centre = self.source_fraction * np.exp(-self.decay * xi_pos / self.length)
        upstream = np.exp(-0.5 * (np.minimum(xi, 0.0) / 0.2) ** 2)   # the jet points downstream
        frac = centre * upstream * np.exp(-0.5 * (eta / sigma_y) ** 2) * \
            np.exp(-0.5 * (depth / sigma_z) ** 2) * intermittency
        return np.clip(frac, 0.0, 1.0)

    def salinity(self, points: np.ndarray) -> np.ndarray:
        """Salinity (ppt) at points (N, 3): ambient times one minus the fresh fraction."""
        return self.ambient * (1.0 - self.fraction(points))


class GriddedSalinity:
    """Salinity field interpolated from a grid (e.g. a Fluent/CFD export).

    ``.csv``: one row per grid point, columns ``x, y, z, salinity``. ``.npz`` arrays: ``x``,
    ``y``, ``z`` axes (m; z up, e.g. ``[-0.5, 0.0]`` for the 0.5 m and surface profiles) and
    ``salinity`` of shape (len(x), len(y), len(z)) in ppt. Points outside the grid take the
    nearest grid value. Optional coloured-noise intermittency scales the
    salinity deficit ``ambient - S`` in time, like the analytic model.
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, z: np.ndarray, salinity: np.ndarray,
                 ambient: float = AMBIENT_SALINITY, patches: Optional[_Patchiness] = None,
                 along: Sequence[float] = (-1.0, 0.0, 0.0),
                 origin: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        from scipy.interpolate import RegularGridInterpolator
        axes = [np.asarray(a, float) for a in (x, y, z)]
        shape = tuple(a.size for a in axes)
        if np.asarray(salinity).shape != shape:
            raise ValueError(f'gridded salinity: array has shape {np.asarray(salinity).shape}, '
                             f'expected {shape}')
        for i, a in enumerate(axes):
            if a.size < 2 or np.any(np.diff(a) <= 0):
                raise ValueError(f'gridded salinity: axis {"xyz"[i]} must be strictly '
                                 'increasing with at least 2 points')
        self._lo = np.array([a[0] for a in axes])
        self._hi = np.array([a[-1] for a in axes])
        self._interp = RegularGridInterpolator(axes, np.asarray(salinity, float))
        self.ambient = float(ambient)
        self.patches = patches
        self.along = np.asarray(along, float)
        self.origin = np.asarray(origin, float)

    @classmethod
    def from_file(cls, path: Union[str, pathlib.Path], **kwargs) -> 'GriddedSalinity':
        """Load the grid from ``.npz`` (arrays ``x, y, z, salinity``) or ``.csv`` (columns)."""
        path = pathlib.Path(path)
        if not path.exists():
            raise ValueError(f'salinity.file: {path} does not exist')
        if path.suffix.lower() == '.csv':
            g = read_csv_grid(path, ('salinity',))
            if 'z' not in g:
                raise ValueError(f'salinity.file {path}: needs a z column (two profiles at '
                                 'least, e.g. 0 and -0.5 m)')
            return cls(g['x'], g['y'], g['z'], g['salinity'], **kwargs)
        with np.load(path) as data:
            missing = [k for k in ('x', 'y', 'z', 'salinity') if k not in data]
            if missing:
                raise ValueError(f'salinity.file {path}: missing array(s) {missing}')
            return cls(data['x'], data['y'], data['z'], data['salinity'], **kwargs)

    def step(self, t: float, dt: float) -> None:
        """Advance the patchiness (if any)."""
        if self.patches is not None:
            self.patches.step(t, dt)

    def salinity(self, points: np.ndarray) -> np.ndarray:
        """Salinity (ppt) at points (N, 3)."""
        pts = np.asarray(points, float).reshape(-1, 3)
        s = self._interp(np.clip(pts, self._lo, self._hi))
        if self.patches is not None:
            factor, _ = self.patches.factors((pts - self.origin) @ self.along)
            s = self.ambient - factor * (self.ambient - s)
        return np.clip(s, 0.0, self.ambient)


def make_salinity_field(cfg: Optional[dict], source_position: Sequence[float], flow,
                        rng: np.random.Generator):
    """Build the salinity field of a marine scenario, or None when ``cfg`` is None.

    Parameters
    ----------
    cfg : dict or None
        ``{model: analytic|gridded|uniform, ...}``; analytic takes the
        :class:`AnalyticFreshwaterPlume` keyword arguments, gridded takes ``file`` plus
        ``intermittency_std`` / ``correlation_time``, uniform only ``ambient``.
    source_position : sequence of 3 float
        m, hose position.
    flow : object
        the world's flow (its ``mean_velocity`` sets the plume direction and speed).
    rng : numpy.random.Generator
        patchiness stream.
    """
    if cfg is None:
        return None
    cfg = dict(cfg)
    model = cfg.pop('model', 'analytic')
    mean = np.asarray(flow.mean_velocity, float)
    speed = float(np.linalg.norm(mean[:2]))
    direction = mean if speed > 0 else np.array([-1.0, 0.0, 0.0])
    if model == 'analytic':
        allowed = {'length', 'width', 'depth', 'source_fraction', 'ambient',
                   'intermittency_std', 'meander_std', 'correlation_time', 'jet_spread'}
        unknown = set(cfg) - allowed
        if unknown:
            raise ValueError(f'salinity: unknown field(s) {sorted(unknown)} for the analytic '
                             f'model; allowed: {sorted(allowed)}')
        kwargs = {}
        for key, value in cfg.items():
            try:
                kwargs[key] = float(value)
            except (TypeError, ValueError):
                raise ValueError(f'salinity.{key} must be a number, got {value!r}') from None
        return AnalyticFreshwaterPlume(source_position, direction, max(speed, 0.05), rng,
                                       **kwargs)
    if model == 'gridded':
        allowed = {'file', 'ambient', 'intermittency_std', 'correlation_time'}
        unknown = set(cfg) - allowed
        if unknown:
            raise ValueError(f'salinity: unknown field(s) {sorted(unknown)} for the gridded '
                             f'model; allowed: {sorted(allowed)}')
        if 'file' not in cfg:
            raise ValueError('salinity.file is required for the gridded model')
        std = float(cfg.get('intermittency_std', 0.0))
        patches = None
        if std > 0:
            patches = _Patchiness(rng, max(speed, 0.05), 200.0, std, 0.0,
                                  float(cfg.get('correlation_time', 60.0)))
        return GriddedSalinity.from_file(cfg['file'],
                                         ambient=float(cfg.get('ambient', AMBIENT_SALINITY)),
                                         patches=patches, along=direction / max(
                                             np.linalg.norm(direction), 1e-9),
                                         origin=source_position)
    if model == 'uniform':
        unknown = set(cfg) - {'ambient'}
        if unknown:
            raise ValueError(f'salinity: unknown field(s) {sorted(unknown)} for uniform')
        ambient = float(cfg.get('ambient', AMBIENT_SALINITY))
        return _UniformSalinity(ambient)
    raise ValueError(f"salinity.model must be 'analytic', 'gridded' or 'uniform', got "
                     f'{model!r}')


class _UniformSalinity:
    """Ambient sea water everywhere (lagoon without a plume)."""

    def __init__(self, ambient: float) -> None:
        self.ambient = ambient

    def step(self, t: float, dt: float) -> None:
        """Nothing to advance."""

    def salinity(self, points: np.ndarray) -> np.ndarray:
        """Return the ambient salinity (ppt) at every point."""
        return np.full(np.asarray(points).reshape(-1, 3).shape[0], self.ambient)

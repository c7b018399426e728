"""Non-uniform water current of the Part V freshwater plume (25.1), flow model ``marine_current``.

The thesis gives its robots only the base current, 5 cm/s along the arena, while "the actual
current field generating the plume is, however, non-uniform, due to the effects of the
high-speed freshwater inlet and of turbulence" (25.1). Without the CFD solution we model both
effects on top of the base current:

* the hose jet: 1 kg/s of fresh water through a 1 cm x 1 cm outlet leaves at
  ``outlet_speed`` = 10 m/s in the direction of the current. A turbulent round jet's
  centre-line excess speed decays as ``6.2 U0 D / xi`` with a Gaussian profile of 1/e
  half-width ``0.107 xi`` (Fischer et al. 1979, "Mixing in Inland and Coastal Waters",
  ch. 9); ``D`` is the outlet's equivalent diameter. So the jet adds 0.6 m/s 1 m from the
  hose, 0.14 m/s at 5 m, the current's own 5 cm/s at 14 m and 1.4 cm/s at 50 m;
* turbulence: a 2D divergence-free eddy field (a random stream function of ``eddy_modes``
  Fourier modes of wavelength around ``eddy_length``), rms speed ``eddy_speed``, frozen and
  carried downstream with the base current (Taylor's hypothesis, as the plume's patchiness).
  Its size and strength are assumptions (no measurement in the thesis): 1 cm/s rms, 20 % of
  the base current, in 15 m eddies.

``mean_velocity`` is the base current: what the salinity plume is aligned with, what the end
rule and the world info report, and what the robots are given (``current_direction`` and
``current_speed`` of the tracer parameters); the vehicles drift with the full field.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np
from plume_common.guards import vector3

#: Gaussian 1/e half-width growth of a round jet's velocity profile (Fischer et al. 1979)
JET_WIDTH_GROWTH = 0.107
#: centre-line decay constant of a round jet's excess speed, u_c = K U0 D / xi
JET_DECAY = 6.2


class MarineCurrent:
    """Base current + hose jet + frozen 2D eddies (see the module docstring).

    Parameters
    ----------
    velocity : sequence of 3 float
        m/s, base current (direction it flows to), e.g. ``[-0.05, 0, 0]`` (25.1).
    source : sequence of 3 float
        m, hose outlet (the jet points along the base current).
    rng : numpy.random.Generator
        stream of the eddy phases and directions.
    outlet_speed : float
        m/s, jet speed at the outlet (0: no jet).
    outlet_diameter : float
        m, equivalent diameter of the outlet (a 1 cm x 1 cm square: 0.0113 m).
    eddy_speed : float
        m/s, rms speed of the eddy field (0: none).
    eddy_length : float
        m, mean wavelength of the eddy modes.
    eddy_modes : int
        number of Fourier modes of the stream function.
    """

    def __init__(self, velocity: Sequence[float], source: Sequence[float],
                 rng: np.random.Generator, outlet_speed: float = 10.0,
                 outlet_diameter: float = 0.0113, eddy_speed: float = 0.01,
                 eddy_length: float = 15.0, eddy_modes: int = 8) -> None:
        self.mean_velocity = vector3(velocity, 'flow.velocity')
        self.source = vector3(source, 'flow.source')
        for name, value in (('outlet_speed', outlet_speed), ('eddy_speed', eddy_speed)):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f'flow.{name} must be >= 0, got {value!r}')
        for name, value in (('outlet_diameter', outlet_diameter), ('eddy_length', eddy_length)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'flow.{name} must be > 0, got {value!r}')
        if int(eddy_modes) != eddy_modes or eddy_modes < 1:
            raise ValueError(f'flow.eddy_modes must be a positive integer, got {eddy_modes!r}')
        self.outlet_speed = float(outlet_speed)
        self.outlet_diameter = float(outlet_diameter)
        self.eddy_speed = float(eddy_speed)
        n = int(eddy_modes)
        # wave vectors: random directions, wavelengths 0.7-1.4 x eddy_length
        angle = rng.uniform(0.0, 2.0 * math.pi, n)
        wavelength = eddy_length * rng.uniform(0.7, 1.4, n)
        k = 2.0 * math.pi / wavelength
        self._k = np.column_stack([k * np.cos(angle), k * np.sin(angle)])     # (n, 2) 1/m
        self._phase = rng.uniform(0.0, 2.0 * math.pi, n)
        # stream function psi = sum a_i sin(k_i . (p - U t) + phi_i): u = d psi / dy,
        # v = -d psi / dx, so each mode's speed is a_i |k_i|; equal shares of the variance
        self._amplitude = self.eddy_speed * math.sqrt(2.0 / n) / k             # m^2/s
        # the same field as plain floats, for the one-point queries of the vehicles' substeps
        self._modes = [(float(a), float(kx), float(ky), float(ph)) for a, (kx, ky), ph in
                       zip(self._amplitude, self._k, self._phase)] if self.eddy_speed > 0 else []

    def check_mean_velocity(self, velocity: Sequence[float]) -> np.ndarray:
        """Return ``velocity`` (m/s) as an array if it can be the base current; else ValueError."""
        return vector3(velocity, 'flow velocity')

    def set_mean_velocity(self, velocity: Sequence[float]) -> None:
        """Change the base current (m/s, direction it flows to) from now on (a scripted event)."""
        self.mean_velocity = self.check_mean_velocity(velocity)

    def step(self, t: float, dt: float) -> None:
        """Nothing to advance: the eddies are a function of position and time."""

    def jet_velocity(self, points: np.ndarray) -> np.ndarray:
        """Return the jet's excess velocity (N, 3) m/s at points (N, 3)."""
        pts = np.asarray(points, float).reshape(-1, 3)
        out = np.zeros_like(pts)
        base = self.mean_velocity[:2]
        speed = float(np.linalg.norm(base))
        if self.outlet_speed <= 0 or speed == 0:
            return out
        along = np.r_[base / speed, 0.0]
        rel = pts - self.source
        xi = rel @ along
        radial = np.linalg.norm(rel - xi[:, None] * along, axis=1)
        ahead = xi > 0
        x = np.maximum(xi[ahead], 1e-9)
        centre = np.minimum(self.outlet_speed,
                            JET_DECAY * self.outlet_speed * self.outlet_diameter / x)
        width = np.maximum(JET_WIDTH_GROWTH * x, 0.5 * self.outlet_diameter)
        out[ahead] = (centre * np.exp(-(radial[ahead] / width) ** 2))[:, None] * along
        return out

    def eddy_velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        """Return the eddies' velocity (N, 3) m/s at points (N, 3) and time ``t`` (s)."""
        pts = np.asarray(points, float).reshape(-1, 3)
        out = np.zeros_like(pts)
        if self.eddy_speed <= 0:
            return out
        frozen = pts[:, :2] - self.mean_velocity[:2] * t            # carried with the current
        arg = frozen @ self._k.T + self._phase                       # (N, n)
        c = np.cos(arg) * self._amplitude
        out[:, 0] = c @ self._k[:, 1]                                # d psi / dy
        out[:, 1] = -(c @ self._k[:, 0])                             # -d psi / dx
        return out

    def velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        """Return the current (N, 3) m/s at points (N, 3): base + jet + eddies."""
        pts = np.asarray(points, float).reshape(-1, 3)
        if pts.shape[0] == 1:
            return self._velocity_one(float(pts[0, 0]), float(pts[0, 1]), float(pts[0, 2]),
                                      float(t))
        return self.mean_velocity + self.jet_velocity(pts) + self.eddy_velocity(pts, t)

    def _velocity_one(self, x: float, y: float, z: float, t: float) -> np.ndarray:
        """The field at one point, in plain floats (the same values as the array path)."""
        ux, uy, uz = (float(v) for v in self.mean_velocity)
        vx, vy = ux, uy
        speed = math.hypot(ux, uy)
        if self.outlet_speed > 0 and speed > 0:
            ax, ay = ux / speed, uy / speed
            rx, ry, rz = x - self.source[0], y - self.source[1], z - self.source[2]
            xi = rx * ax + ry * ay
            if xi > 0:
                radial = math.sqrt((rx - xi * ax) ** 2 + (ry - xi * ay) ** 2 + rz ** 2)
                xi = max(xi, 1e-9)
                centre = min(self.outlet_speed,
                             JET_DECAY * self.outlet_speed * self.outlet_diameter / xi)
                width = max(JET_WIDTH_GROWTH * xi, 0.5 * self.outlet_diameter)
                excess = centre * math.exp(-(radial / width) ** 2)
                vx += excess * ax
                vy += excess * ay
        fx, fy = x - ux * t, y - uy * t
        for amplitude, kx, ky, phase in self._modes:
            c = math.cos(fx * kx + fy * ky + phase) * amplitude
            vx += c * ky
            vy -= c * kx
        return np.array([[vx, vy, uz]])


def make_marine_current(cfg: Mapping, rng: np.random.Generator) -> MarineCurrent:
    """Build a :class:`MarineCurrent` from a ``flow`` section (``model: marine_current``).

    Fields: ``velocity`` (base current, m/s), ``source`` (hose, m; required), and the
    optional ``outlet_speed``, ``outlet_diameter``, ``eddy_speed``, ``eddy_length``,
    ``eddy_modes`` of :class:`MarineCurrent`.
    """
    allowed = {'model', 'velocity', 'source', 'outlet_speed', 'outlet_diameter', 'eddy_speed',
               'eddy_length', 'eddy_modes'}
    unknown = set(cfg) - allowed
    if unknown:
        raise ValueError(f"flow: unknown field(s) {sorted(unknown)} for model 'marine_current'")
    if 'source' not in cfg:
        raise ValueError("flow.source (the hose position, m) is required for 'marine_current'")
    numbers = {}
    for key in ('outlet_speed', 'outlet_diameter', 'eddy_speed', 'eddy_length'):
        if key in cfg:
            try:
                numbers[key] = float(cfg[key])
            except (TypeError, ValueError):
                raise ValueError(f'flow.{key} must be a number, got {cfg[key]!r}') from None
    if 'eddy_modes' in cfg:
        numbers['eddy_modes'] = cfg['eddy_modes']
    return MarineCurrent(cfg.get('velocity', (-0.05, 0.0, 0.0)), cfg['source'], rng, **numbers)

"""The simulated world: arena, plume or salinity field, flow, vehicles, channels, clock.

``World.from_config(world_cfg, robots, seed)`` builds it from a scenario config (see
:mod:`plume_sim.core.scenarios`) and the mission's robot list; ``step()`` advances one fixed
time step. Every random stream is derived from ``seed`` and a fixed label (``plume``,
``flow``, ``acoustic``, ...), so adding a robot does not change the plume a seed produces.
"""

from __future__ import annotations

import copy
import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
# the world's streams (flow, plume, salinity, acoustic, radio): child_rng(seed, label)
from plume_common.seeding import stream as child_rng

from plume_sim.core.arena import confine
from plume_sim.core.channels import (AcousticMedium, AcousticParams, RadioLinks, segment_blocked,
                                     segment_blocked_clear)
from plume_sim.core.flow import make_flow
from plume_sim.core.freshwater import make_salinity_field
from plume_sim.core.plume import FilamentPlume, FilamentPlumeParams
from plume_sim.core.vehicles import DifferentialDrive, make_vehicle, PLATFORMS


def _pose_from_start(robot: dict) -> Tuple[float, float, float, float]:
    start = robot.get('start', {})
    if isinstance(start, dict):
        try:
            return (float(start.get('x', 0.0)), float(start.get('y', 0.0)),
                    float(start.get('z', 0.0)), float(start.get('yaw', 0.0)))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"robot {robot.get('name')!r}: malformed start {start!r}") from exc
    values = list(start)
    if len(values) != 4:
        raise ValueError(f"robot {robot.get('name')!r}: start must be {{x, y, z, yaw}} or 4 "
                         f'numbers, got {start!r}')
    return tuple(float(v) for v in values)


class World:
    """Fixed-step world simulation (ROS-free); see the module docstring.

    Parameters
    ----------
    config : dict
        full world config (as returned by :func:`plume_sim.core.scenarios.build`).
    seed : int
        world seed.
    """

    def __init__(self, config: dict, seed: int = 0) -> None:
        from plume_sim.core.scenarios import TOP_LEVEL_KEYS
        self.config = copy.deepcopy(config)
        self.seed = int(seed)
        cfg = self.config
        unknown = set(cfg) - TOP_LEVEL_KEYS
        if unknown:
            raise ValueError(f'world config: unknown key(s) {sorted(unknown)}; known: '
                             f'{sorted(TOP_LEVEL_KEYS)}')
        self.scenario = str(cfg.get('scenario', 'custom'))
        self.dt = float(cfg.get('time_step', 0.032))
        if not self.dt > 0:
            raise ValueError(f'world.time_step must be > 0, got {self.dt!r}')
        self.t = 0.0
        self._steps = 0
        arena = cfg.get('arena')
        if arena is None:
            raise ValueError('world.arena is required: {min: [x, y, z], max: [x, y, z]}')
        lo = np.asarray(arena.get('min'), float).reshape(-1)
        hi = np.asarray(arena.get('max'), float).reshape(-1)
        if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
            raise ValueError(f'world.arena must have min < max, 3 numbers each, got {arena!r}')
        self.arena = (lo, hi)
        source = cfg.get('source', {})
        self.source_position = np.asarray(source.get('position', (lo + hi) / 2), float)
        if self.source_position.shape != (3,):
            raise ValueError('world.source.position must be 3 numbers')
        self.source_radius = float(source.get('radius', 0.02))
        # flow
        flow_cfg = dict(cfg.get('flow', {'model': 'uniform', 'velocity': [-1.0, 0.0, 0.0]}))
        self.flow_model = make_flow(flow_cfg, child_rng(seed, 'flow'),
                                    inlet=self._inlet_point(flow_cfg),
                                    length=float(np.linalg.norm(hi - lo)))
        # plume (filaments) or salinity field
        plume_cfg = dict(cfg.get('plume', {'model': 'filament'}))
        model = plume_cfg.get('model', 'filament')
        self.plume: Optional[FilamentPlume] = None
        if model == 'filament':
            plume_cfg.setdefault('source_position', tuple(self.source_position))
            plume_cfg.setdefault('source_radius', self.source_radius)
            self.plume = FilamentPlume(FilamentPlumeParams.from_dict(plume_cfg), self.arena,
                                       child_rng(seed, 'plume'))
            self._warm_up(self.plume.params.warmup)
        elif model != 'none':
            raise ValueError(f"world.plume.model must be 'filament' or 'none', got {model!r}")
        self.salinity_field = make_salinity_field(cfg.get('salinity'), self.source_position,
                                                  self.flow_model, child_rng(seed, 'salinity'))
        self.odour_from_salinity = bool(cfg.get('odour_from_salinity',
                                                self.salinity_field is not None
                                                and self.plume is None))
        # vehicles and channels
        self.vehicles: Dict[str, object] = {}
        self.acoustic = AcousticMedium(AcousticParams.from_dict(dict(cfg.get('acoustic', {}))),
                                       child_rng(seed, 'acoustic'), self._position3)
        radio = dict(cfg.get('radio', {}))
        unknown = set(radio) - {'loss_probability', 'max_range'}
        if unknown:
            raise ValueError(f'world.radio: unknown field(s) {sorted(unknown)}')
        self.radio = RadioLinks(child_rng(seed, 'radio'), self._position3,
                                float(radio.get('loss_probability', 0.0)),
                                float(radio.get('max_range', float('inf'))))
        self.robot_configs: Dict[str, dict] = {}
        self.silenced: set = set()          # robots silenced by a mission event (silence)
        self.odour_sensor_heights: Dict[str, float] = {}     # m, per robot (add_vehicle)
        self.vehicle_defaults = {k: dict(v) for k, v in dict(cfg.get('vehicles', {})).items()}
        unknown = set(self.vehicle_defaults) - set(PLATFORMS)
        if unknown:
            raise ValueError(f'world.vehicles: unknown platform(s) {sorted(unknown)}')

    def _warm_up(self, duration: float) -> None:
        """Release and transport odour for ``duration`` s before t = 0 (plume.warmup).

        Meant for steady flows (the still-air trials of 19.3): a meandering flow's sample
        series starts at t = 0, so its direction is held during the warm-up.
        """
        if not math.isfinite(duration) or duration < 0.0:
            raise ValueError(f'world.plume.warmup must be >= 0 s, got {duration!r}')
        steps = int(round(duration / self.dt))
        for k in range(steps):
            t = (k - steps) * self.dt
            self.plume.step(t, self.dt, self.flow_model.velocity)
            self.flow_model.step(t, self.dt)

    # -- construction ------------------------------------------------------------------
    @classmethod
    def from_config(cls, world_cfg: dict, robots: Sequence[dict] = (), seed: int = 0
                    ) -> 'World':
        """Build a world from a config dict and the mission's robot list.

        Parameters
        ----------
        world_cfg : dict
            either a full config (with ``arena``) or a mission ``world`` block
            ``{scenario: name, time_step: dt, overrides: {...}}``, which is expanded with
            :func:`plume_sim.core.scenarios.build`.
        robots : sequence of dict
            ``{name, platform, start: {x, y, z, yaw}, modem?: bool, options?: dict}``.
        seed : int
            world seed.
        """
        cfg = dict(world_cfg)
        if 'arena' not in cfg:
            from plume_sim.core.scenarios import build
            if 'scenario' not in cfg:
                raise ValueError('world config needs either arena or scenario')
            overrides = dict(cfg.pop('overrides', None) or {})
            name = cfg.pop('scenario')
            cfg.pop('real_time_factor', None)          # a node parameter, not physics
            unknown = set(cfg) - {'time_step'}
            if unknown:
                raise ValueError(f'world block: unknown key(s) {sorted(unknown)}; expected '
                                 'scenario, time_step, real_time_factor, overrides')
            overrides.update(cfg)
            cfg = build(name, **overrides)
        world = cls(cfg, seed)
        for robot in robots:
            world.add_robot(robot)
        return world

    def _inlet_point(self, flow_cfg: dict) -> np.ndarray:
        lo, hi = self.arena
        try:
            v = np.asarray(flow_cfg.get('velocity', (-1.0, 0.0, 0.0)), float).reshape(3)
        except (TypeError, ValueError):
            raise ValueError(f"flow.velocity must be 3 finite numbers, got "
                             f"{flow_cfg.get('velocity')!r}") from None
        inlet = (lo + hi) / 2
        if abs(v[0]) >= abs(v[1]):
            inlet[0] = hi[0] if v[0] < 0 else lo[0]
        else:
            inlet[1] = hi[1] if v[1] < 0 else lo[1]
        return inlet

    def add_robot(self, robot: dict) -> None:
        """Add a robot from a mission entry ``{name, platform, start, modem?, options?}``."""
        name = robot.get('name')
        if not isinstance(name, str) or not name:
            raise ValueError(f'robot entry needs a non-empty name, got {robot!r}')
        platform = robot.get('platform')
        options = dict(robot.get('options', {}) or {})
        self.add_vehicle(name, platform, _pose_from_start(robot), options=options,
                         modem=robot.get('modem'))
        self.robot_configs[name] = dict(robot)

    def add_vehicle(self, name: str, platform: str, pose: Sequence[float] = (0, 0, 0, 0),
                    options: Optional[dict] = None, modem: Optional[bool] = None) -> None:
        """Add a vehicle; one whose class ``has_modem`` (the marine platforms) gets an acoustic
        modem unless ``modem`` is False (``modem`` True gives any vehicle one).

        Besides the platform's own options (:func:`plume_sim.core.vehicles.make_vehicle`),
        every platform takes ``odour_sensor_height`` (m above the base frame origin, default
        0): where :meth:`odour_concentration` evaluates the plume for this robot.
        """
        if name in self.vehicles:
            raise ValueError(f'robot {name!r} already exists')
        if platform not in PLATFORMS:
            raise ValueError(f'robot {name}: unknown platform {platform!r}; known: '
                             f'{list(PLATFORMS)}')
        merged = {**self.vehicle_defaults.get(platform, {}), **dict(options or {})}
        given = merged.pop('odour_sensor_height', 0.0)
        try:
            height = float(given)
        except (TypeError, ValueError):
            height = math.nan
        if isinstance(given, bool) or not math.isfinite(height):
            raise ValueError(f'robot {name} ({platform}): odour_sensor_height must be a finite '
                             f'number of m, got {given!r}')
        vehicle = make_vehicle(name, platform, pose, merged)
        self.vehicles[name] = vehicle
        self.odour_sensor_heights[name] = height
        if modem if modem is not None else vehicle.has_modem:
            self.acoustic.add_modem(name)

    # -- stepping ----------------------------------------------------------------------
    def step(self) -> None:
        """Advance every model by one fixed step ``dt``."""
        t, dt = self.t, self.dt
        flow = self.flow_model.velocity
        for vehicle in self.vehicles.values():
            vehicle.step(t, dt, flow)
        confine(self.vehicles.values(), self.arena)   # walls for the robots (core.arena)
        if self.plume is not None:
            self.plume.step(t, dt, flow)
        if self.salinity_field is not None:
            self.salinity_field.step(t, dt)
        self.flow_model.step(t, dt)
        self._steps += 1
        self.t = self._steps * dt
        self.acoustic.update(self.t)

    # -- commands ----------------------------------------------------------------------
    def _vehicle(self, name: str):
        try:
            return self.vehicles[name]
        except KeyError:
            raise KeyError(f'unknown robot {name!r}; robots: {sorted(self.vehicles)}') from None

    def command_twist(self, name: str, v: float, omega: float, vz: float = 0.0) -> None:
        """Command a twist (m/s, rad/s, vertical m/s) to robot ``name`` (ignored if silenced)."""
        vehicle = self._vehicle(name)
        if name not in self.silenced:
            vehicle.command_twist(float(v), float(omega), float(vz))

    def stop_vehicle(self, name: str) -> None:
        """Stop robot ``name`` as its base does when commands stop coming.

        Wheeled robots and unicycles get a zero twist; reference-driven vehicles (MEDUSA)
        hold their heading and depth at zero speed.
        """
        vehicle = self._vehicle(name)
        if vehicle.accepts_twist:
            vehicle.command_twist(0.0, 0.0, 0.0)
        else:
            vehicle.command_reference(0.0, float(vehicle.yaw), -float(vehicle.z))

    def command_reference(self, name: str, speed: float, heading: float,
                          depth: float = 0.0) -> None:
        """Command speed (m/s), heading (rad, map), depth (m, down) to ``name`` (not silenced)."""
        vehicle = self._vehicle(name)
        if name not in self.silenced:
            vehicle.command_reference(float(speed), float(heading), float(depth))

    # -- mission events (plume_sim.core.events) ----------------------------------------
    def silence(self, name: str) -> None:
        """Silence robot ``name`` (a mission event): it stops and drops out of every channel.

        The vehicle is commanded to rest (zero twist, or zero speed holding heading and
        depth) and later commands are ignored; its modem and radio are muted; its IR board is
        off (:meth:`line_of_sight` with it is False). Its body stays and still occludes.
        """
        vehicle = self._vehicle(name)
        try:
            vehicle.command_twist(0.0, 0.0, 0.0)
        except ValueError:          # speed/heading vehicles (MEDUSA)
            vehicle.command_reference(0.0, float(vehicle.yaw), max(-float(vehicle.z), 0.0))
        self.silenced.add(name)
        self.radio.mute(name)
        self.acoustic.mute(name)

    def set_mean_flow(self, velocity: Sequence[float]) -> None:
        """Change the mean flow (m/s, direction it blows to) from now on (a mission event)."""
        if not hasattr(self.flow_model, 'set_mean_velocity'):
            raise ValueError(f'a {type(self.flow_model).__name__} cannot be changed by an event')
        self.flow_model.set_mean_velocity(velocity)

    # -- queries -----------------------------------------------------------------------
    def _position3(self, name: str) -> np.ndarray:
        return self._vehicle(name).pose()[:3]

    def pose(self, name: str) -> np.ndarray:
        """Return ``[x, y, z, yaw]`` of robot ``name`` (m, rad)."""
        return self._vehicle(name).pose()

    def velocity(self, name: str) -> np.ndarray:
        """Return ``[vx, vy, vz, yaw_rate]`` (map frame, m/s and rad/s) of robot ``name``."""
        return self._vehicle(name).velocity()

    def body_velocity(self, name: str) -> np.ndarray:
        """Return ``[u, v, w, r]`` (body frame, m/s and rad/s) of robot ``name``."""
        return self._vehicle(name).body_velocity()

    def wheel_increments(self, name: str) -> Tuple[float, float]:
        """Return (left, right) wheel travel (m) since the last call (Kheperas, flyer)."""
        vehicle = self._vehicle(name)
        if not isinstance(vehicle, DifferentialDrive):
            raise ValueError(f'robot {name} ({vehicle.platform}) has no wheel encoders')
        return vehicle.wheel_increments()

    def concentration(self, points: np.ndarray) -> np.ndarray:
        """Odour at points (N, 3) m, world units (0 without a plume).

        With a filament plume this is (7.17); in the freshwater scenario it is the
        freshness ``ambient - salinity`` in ppt (the leaders' odour, 24.1).
        """
        pts = np.asarray(points, float).reshape(-1, 3)
        if self.plume is not None:
            return self.plume.concentration(pts)
        if self.odour_from_salinity:
            return self.salinity_field.ambient - self.salinity_field.salinity(pts)
        return np.zeros(pts.shape[0])

    def odour_sensor_point(self, name: str) -> np.ndarray:
        """Return the position (3,) m, map frame, of robot ``name``'s odour sensor.

        The base frame origin raised by the vehicle's ``odour_sensor_height``: the one place
        that decides where a robot smells (the sim odour driver and the headless runner both
        sample :meth:`odour_concentration`, which evaluates here).
        """
        return np.array(self._odour_sensor_xyz(name))

    def _odour_sensor_xyz(self, name: str) -> Tuple[float, float, float]:
        vehicle = self._vehicle(name)
        # pose[:3] + (0, 0, height), as numpy adds them (x + 0.0 makes a -0.0 a 0.0)
        return (vehicle.x + 0.0, vehicle.y + 0.0, vehicle.z + self.odour_sensor_heights[name])

    def odour_concentration(self, names: Sequence[str]) -> np.ndarray:
        """Return the true odour (N,) at the odour sensors of robots ``names``.

        :meth:`concentration` ((7.17) with a filament plume) at :meth:`odour_sensor_point`.
        """
        points = np.array([self._odour_sensor_xyz(n) for n in names], float).reshape(-1, 3)
        return self.concentration(points)

    def flow(self, points: np.ndarray) -> np.ndarray:
        """Wind/current velocity (N, 3) m/s at points (N, 3), direction it blows to."""
        return self.flow_model.velocity(np.asarray(points, float).reshape(-1, 3), self.t)

    @property
    def mean_flow(self) -> np.ndarray:
        """m/s, mean flow velocity (3,)."""
        return np.asarray(self.flow_model.mean_velocity, float)

    def salinity(self, points: np.ndarray) -> np.ndarray:
        """Return the true salinity (ppt) at points (N, 3); NaN without a marine field."""
        pts = np.asarray(points, float).reshape(-1, 3)
        if self.salinity_field is None:
            return np.full(pts.shape[0], np.nan)
        return self.salinity_field.salinity(pts)

    def line_of_sight(self, a_name: str, b_name: str) -> bool:
        """Return True unless a third robot's body blocks the IR path from a to b.

        False as well when a or b is silenced (its IR board is off).
        """
        va, vb = self._vehicle(a_name), self._vehicle(b_name)
        if a_name in self.silenced or b_name in self.silenced:
            return False
        a, b = self._sight_end(va), self._sight_end(vb)
        return not any(self._blocked_both_ways(a_name, b_name, a, b)[0])

    def lines_of_sight(self, names: Sequence[str]) -> Dict[Tuple[str, str], bool]:
        """Return :meth:`line_of_sight` for every ordered pair of distinct ``names``.

        The same answers as one call per pair, with each pair's geometry computed once for
        both directions.
        """
        for name in names:
            self._vehicle(name)
        out: Dict[Tuple[str, str], bool] = {}
        ends = {name: self._sight_end(self.vehicles[name]) for name in names}
        for i, a_name in enumerate(names):
            for b_name in names[i + 1:]:
                if a_name == b_name:
                    continue
                if a_name in self.silenced or b_name in self.silenced:
                    out[(a_name, b_name)] = out[(b_name, a_name)] = False
                    continue
                ab, ba = self._blocked_both_ways(a_name, b_name, ends[a_name], ends[b_name])
                out[(a_name, b_name)] = not any(ab)
                out[(b_name, a_name)] = not any(ba)
        return out

    @staticmethod
    def _sight_end(vehicle) -> Tuple[float, float, float]:
        # IR boards sit on top of the stack: use the top of each body as the end points
        # (pose[:3] + (0, 0, 0.9 height), as numpy adds them: x + 0.0 makes a -0.0 a 0.0)
        return vehicle.x + 0.0, vehicle.y + 0.0, vehicle.z + 0.9 * vehicle.height

    def _blocked_both_ways(self, a_name: str, b_name: str, a: Tuple[float, float, float],
                           b: Tuple[float, float, float]) -> Tuple[List[bool], List[bool]]:
        """Return (blocked a->b, blocked b->a) per third body that may block the segment."""
        ax, ay, az = a
        bx, by, bz = b
        x_lo, x_hi = min(ax, bx), max(ax, bx)
        y_lo, y_hi = min(ay, by), max(ay, by)
        ab: List[bool] = []
        ba: List[bool] = []
        for name, other in self.vehicles.items():
            if name == a_name or name == b_name:
                continue
            # a body farther than its radius from the segment's x-y box cannot block it (the
            # closest point of the segment is in the box); a hair of margin for rounding
            reach = other.radius * (1.0 + 1e-9) + 1e-12
            if other.x < x_lo - reach or other.x > x_hi + reach or \
                    other.y < y_lo - reach or other.y > y_hi + reach:
                continue
            blocked = segment_blocked_clear(ax, ay, az, bx, by, bz, other.x, other.y, other.z,
                                            other.radius, other.height)
            if blocked is None:             # too close to call in floats: the cylinder test
                centre = other.pose()[:3]
                pa, pb = np.array(a), np.array(b)
                ab.append(segment_blocked(pa, pb, centre, other.radius, other.height))
                ba.append(segment_blocked(pb, pa, centre, other.radius, other.height))
            else:
                ab.append(blocked)
                ba.append(blocked)
            if ab[-1] and ba[-1]:
                break
        return ab, ba

    def filaments(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return (positions (M, 3) m, widths (M,) m) of the plume filaments."""
        if self.plume is None:
            return np.zeros((0, 3)), np.zeros(0)
        return self.plume.filaments()

    @property
    def robot_names(self) -> List[str]:
        """Names of the robots, in insertion order."""
        return list(self.vehicles)

    @property
    def info(self) -> dict:
        """Static description of the world (scenario, seed, arena, source, flow, robots)."""
        plume = self.plume.params if self.plume is not None else None
        return {
            'scenario': self.scenario,
            'seed': self.seed,
            'time_step': self.dt,
            'arena_min': self.arena[0].tolist(),
            'arena_max': self.arena[1].tolist(),
            'source_position': self.source_position.tolist(),
            'source_radius': self.source_radius,
            'mean_flow': self.mean_flow.tolist(),
            'robots': {n: v.platform for n, v in self.vehicles.items()},
            'molecules_per_filament': plume.molecules_per_filament if plume else 0.0,
            'concentration_scale': plume.concentration_scale if plume else 0.0,
            'modems': list(self.acoustic.modems),
        }

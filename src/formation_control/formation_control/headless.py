"""Headless (no DDS) tracer missions on the plume_sim World, for Monte Carlo evaluation.

``run_mission(mission, seed)`` builds the world of a scenario, places the robots by one of the
start recipes of 18.2.1, and steps, in sim time, per robot: the simulated sensors of
``sensor_drivers.core`` (anemometer (7.14), odour board, IR range-and-bearing board, compass)
fed from world truth, the same :class:`~formation_control.core.TracerCore` the node runs, and
the robot-to-robot radio (``world.radio``). It returns the trajectories and the metrics of
18.2.2 (:mod:`formation_control.metrics`).

Mission keys (all optional but ``scenario``)::

    scenario: wind_tunnel          # plume_sim scenario name
    world_overrides: {}            # passed to plume_sim.core.scenarios.build
    params: tracer_tunnel          # tracer parameter file (name or path)
    param_overrides: {}            # tracer parameters overriding the file
    formation: rectangle5_tunnel   # overrides the file's formation_file
    finding_formation: diagonal3   # overrides finding_formation_file
    platform: khepera3             # ground robots; robots with vertical bias use 'flyer'
    flyer_z_limits: [0.15, 0.6]    # m, vertical range of the flying robot
    flyer_axle_length: 0.1054      # m, wheel base of the flyer (a Khepera IV, 20.2)
    start: {recipe: right, x: 0.7, offset: 0.5, spacing: 0.25, yaw_jitter: 0.2}
    duration: 400.0                # s, timeout
    stop_distance: 0.1             # m: the run ends when the centroid is this far downwind
                                   #    of the source (the "final coordinate" of 18.2.2)
    success_tolerance: 0.25        # m, |y_c - y_s| at the final coordinate for success
    sensor_period: 0.1             # s, odour and wind sampling
    sensors: {wind_sigma_axis: 0.1, wind_sigma_direction: 0.0, odour_gain: 1.0,
              odour_noise: 0.0, range_rel_sigma: 0.1, bearing_sigma: 0.15,
              elevation_sigma: 0.0, compass_sigma: 0.02, emitter_bias: {}}
    record_period: 0.5             # s, trajectory sampling
    events: [{t: 30.0, set_mode: windless}, {t: 60.0, silence: k5}]
"""

from __future__ import annotations

import copy
import dataclasses
import math
from typing import Dict, List, Mapping, Optional

import numpy as np
from plume_common.seeding import stream

from formation_control.config import load_formation, load_params
from formation_control.core import MODE_BY_NAME, NeighbourMeasurement, TracerCore
from formation_control.metrics import evaluate_run

MISSION_KEYS = {'scenario', 'world_overrides', 'params', 'param_overrides', 'formation',
                'finding_formation', 'platform', 'flyer_z_limits', 'start', 'duration',
                'stop_distance', 'success_tolerance', 'sensor_period', 'sensors',
                'record_period', 'events', 'name', 'record_status', 'stop_on_arrival',
                'flyer_axle_length'}
SENSOR_DEFAULTS = {'wind_sigma_axis': 0.1, 'wind_sigma_direction': 0.0, 'odour_gain': 1.0,
                   'odour_noise': 0.0, 'odour_rise_90': 0.13, 'odour_decay_10': 0.41,
                   'range_rel_sigma': 0.1, 'bearing_sigma': 0.15, 'elevation_sigma': 0.0,
                   'compass_sigma': 0.02, 'emitter_bias': {}, 'range_max': 3.0}
START_DEFAULTS = {'recipe': 'right', 'x': 0.7, 'offset': 0.5, 'spacing': 0.25,
                  'yaw_jitter': 0.2, 'position_jitter': 0.03, 'scatter_x': 0.8,
                  'scatter_y': 1.0, 'min_separation': 0.22, 'y': None}
RECIPES = ('right', 'left', 'scattered', 'centre')


def start_poses(recipe: str, robot_ids: List[str], crosswind_bias: List[float],
                source_y: float, cfg: Mapping, rng: np.random.Generator) -> Dict[str, tuple]:
    """Start poses (x, y, yaw) of the three start recipes of 18.2.1 (plus ``centre``).

    ``right`` / ``left``: a crosswind line centred ``offset`` m to the right (-y) / left (+y)
    of the source's crosswind coordinate, robots ``spacing`` m apart in formation order of
    decreasing b_cw, facing upwind within ``yaw_jitter``; ``scattered``: uniform in a
    ``scatter_x`` x ``2 scatter_y`` m box around the plume axis, at least ``min_separation``
    m apart, random headings within +-pi/2 of upwind; ``centre``: the line on the axis.
    """
    if recipe not in RECIPES:
        raise ValueError(f'start.recipe: must be one of {RECIPES}, got {recipe!r}')
    n = len(robot_ids)
    x0 = float(cfg['x'])
    centre_y = source_y if cfg.get('y') is None else float(cfg['y'])
    poses = {}
    if recipe in ('right', 'left', 'centre'):
        sign = {'right': -1.0, 'left': 1.0, 'centre': 0.0}[recipe]
        order = sorted(range(n), key=lambda i: -crosswind_bias[i])  # leftmost first
        for rank, i in enumerate(order):
            y = centre_y + sign * cfg['offset'] + (0.5 * (n - 1) - rank) * cfg['spacing']
            poses[robot_ids[i]] = (x0 + rng.normal(0.0, cfg['position_jitter']),
                                   y + rng.normal(0.0, cfg['position_jitter']),
                                   rng.uniform(-cfg['yaw_jitter'], cfg['yaw_jitter']))
        return poses
    placed: List[np.ndarray] = []
    for rid in robot_ids:
        for _ in range(1000):
            p = np.array([x0 + rng.uniform(-0.5, 0.5) * cfg['scatter_x'],
                          centre_y + rng.uniform(-1.0, 1.0) * cfg['scatter_y']])
            if all(np.linalg.norm(p - q) >= cfg['min_separation'] for q in placed):
                break
        placed.append(p)
        poses[rid] = (float(p[0]), float(p[1]), rng.uniform(-math.pi / 2, math.pi / 2))
    return poses


class _RobotAgent:
    """Sensors + tracer core of one robot, stepped by the headless runner."""

    def __init__(self, name: str, core: TracerCore, sensors: Mapping, seed: int,
                 sensor_period: float, control_period: float, flyer: bool) -> None:
        from sensor_drivers.core import (OdourSensorModel, RangeBearingModel,
                                         WindSensorModel)
        self.name = name
        self.core = core
        self.flyer = flyer
        self.period = control_period
        self.wind_model = WindSensorModel(stream(seed, f'wind/{name}'), sensors['wind_sigma_axis'],
                                          sensors['wind_sigma_direction'])
        self.odour_model = OdourSensorModel(stream(seed, f'odour/{name}'), sensor_period,
                                            sensors['odour_rise_90'], sensors['odour_decay_10'],
                                            0.0, sensors['odour_noise'], sensors['odour_gain'])
        self.range_model = RangeBearingModel(stream(seed, f'ir/{name}'),
                                             sensors['range_rel_sigma'],
                                             sensors['bearing_sigma'],
                                             sensors.get('emitter_bias') or {},
                                             sensors['elevation_sigma'], sensors['range_max'])
        self.compass_rng = stream(seed, f'compass/{name}')
        self.compass_sigma = sensors['compass_sigma']
        self.silent = False
        self.output = None


class _SensorComponent:
    """Odour and wind sampling of all robots at ``sensor_period``."""

    def __init__(self, agents: Dict[str, _RobotAgent], period: float) -> None:
        self.agents = agents
        self.period = period

    def step(self, t: float, world) -> None:
        names = [n for n, a in self.agents.items() if not a.silent]
        if not names:
            return
        points = np.array([world.pose(n)[:3] for n in names])
        conc = world.concentration(points)
        flows = world.flow(points)
        for k, name in enumerate(names):
            agent = self.agents[name]
            raw = agent.odour_model.update(float(conc[k]), t)
            agent.core.add_odour(max(raw, 0.0), t)  # baseline 0: value = raw, clipped
            direction, speed = agent.wind_model.sample(flows[k][:2], world.pose(name)[3])
            agent.core.add_wind(direction, speed, t,
                                agent.wind_model.direction_variance(speed))


class _RangeComponent:
    """IR range-and-bearing boards of all robots at the boards' period (17.2.1)."""

    def __init__(self, agents: Dict[str, _RobotAgent], period: float) -> None:
        self.agents = agents
        self.period = period

    def step(self, t: float, world) -> None:
        names = [n for n, a in self.agents.items() if not a.silent]
        poses = {n: world.pose(n) for n in names}
        for observer in names:
            agent = self.agents[observer]
            for other in names:
                if other == observer:
                    continue
                visible = world.line_of_sight(observer, other)
                m = agent.range_model.measure(poses[observer], poses[other], visible, other)
                if m is not None:
                    agent.core.add_range(NeighbourMeasurement(other, m[0], m[1], m[2], t))


class _ControlComponent:
    """Tracer cores of all robots at the control period, plus the radio and the recorder."""

    def __init__(self, agents: Dict[str, _RobotAgent], period: float,
                 record_status: bool) -> None:
        self.agents = agents
        self.period = period
        self.record_status = record_status
        self.status_log: Dict[str, List[dict]] = {n: [] for n in agents}

    def step(self, t: float, world) -> None:
        shares = {}
        for name, agent in self.agents.items():
            if agent.silent:
                world.command_twist(name, 0.0, 0.0, 0.0)
                continue
            core = agent.core
            left, right = world.wheel_increments(name)
            core.add_odometry(left, right, t)
            pose = world.pose(name)
            heading = pose[3] + agent.compass_rng.normal(0.0, agent.compass_sigma)
            core.add_pose(heading=heading, altitude=float(pose[2]) if agent.flyer else None)
            out = core.step(t)
            agent.output = out
            shares[name] = out.share
            world.command_twist(name, out.linear_velocity, out.angular_velocity,
                                out.vertical_velocity)
            if self.record_status:
                self.status_log[name].append({'t': t, 'mode': out.mode,
                                              'crosswind_scale': out.status['crosswind_scale'],
                                              'vertical_scale': out.status['vertical_scale'],
                                              'v': out.linear_velocity,
                                              'omega': out.angular_velocity,
                                              'wind_direction': out.status['wind_direction'],
                                              'odour': out.status['max_filtered_odour']})
        for src, share in shares.items():  # robot-to-robot radio (Wi-Fi), lossy per link
            for dst, agent in self.agents.items():
                if dst != src and not agent.silent and world.radio.transmit(src, dst, t):
                    agent.core.add_share(share, t)


class _Recorder:
    def __init__(self, names: List[str], period: float) -> None:
        self.names = names
        self.period = period
        self.times: List[float] = []
        self.poses: List[np.ndarray] = []

    def step(self, t: float, world) -> None:
        self.times.append(t)
        self.poses.append(np.array([world.pose(n) for n in self.names]))


def _merged(defaults: Mapping, values: Optional[Mapping], where: str) -> dict:
    out = copy.deepcopy(dict(defaults))
    for key, value in (values or {}).items():
        if key not in defaults:
            raise ValueError(f'{where}.{key}: unknown key; known: {sorted(defaults)}')
        out[key] = value
    return out


def run_mission(mission: Mapping, seed: int) -> dict:
    """Run one headless tracer mission and return trajectories and metrics.

    Parameters
    ----------
    mission : mapping
        Mission description (see the module docstring).
    seed : int
        Seed of the world and of every sensor stream.

    Returns
    -------
    dict
        ``times`` (T,) s, ``robots`` ids, ``poses`` (T, R, 4) m/rad, ``centroid`` (T, 3) m,
        ``source`` (3,) m, the metrics of :func:`formation_control.metrics.evaluate_run`
        (``success``, ``alpha``, ``epsilon``, ``time_to_source``, ...), ``modes`` (final
        mode per robot), ``declared_time`` (s or NaN) and, if ``record_status``, the
        per-robot status log.
    """
    from plume_sim.core.headless import HeadlessRunner
    from plume_sim.core.scenarios import build
    from plume_sim.core.world import World

    unknown = set(mission) - MISSION_KEYS
    if unknown:
        raise ValueError(f'mission: unknown key(s) {sorted(unknown)}; known: '
                         f'{sorted(MISSION_KEYS)}')
    if 'scenario' not in mission:
        raise ValueError('mission.scenario: missing (a plume_sim scenario name)')
    world_cfg = build(mission['scenario'], **dict(mission.get('world_overrides') or {}))
    params, extras = load_params(mission.get('params', 'tracer_tunnel'),
                                 overrides=mission.get('param_overrides'))
    formation = load_formation(mission.get('formation') or extras['formation_file'])
    finding_name = mission.get('finding_formation', extras['finding_formation_file'])
    finding = load_formation(finding_name) if finding_name else None
    sensors = _merged(SENSOR_DEFAULTS, mission.get('sensors'), 'mission.sensors')
    start_cfg = _merged(START_DEFAULTS, mission.get('start'), 'mission.start')
    control_period = float(extras['control_period'])
    sensor_period = float(mission.get('sensor_period', control_period))
    source = np.asarray(world_cfg['source']['position'], dtype=float)
    rng = stream(seed, 'start')
    poses = start_poses(start_cfg['recipe'], list(formation.robot_ids),
                        list(formation.crosswind_bias), float(source[1]), start_cfg, rng)
    robots = []
    platform = mission.get('platform', 'khepera3')
    z_limits = list(mission.get('flyer_z_limits', (params.altitude_min, params.altitude_max)))
    for i, rid in enumerate(formation.robot_ids):
        x, y, yaw = poses[rid]
        flyer = formation.vertical_bias[i] > 0.0
        entry = {'name': rid, 'platform': 'flyer' if flyer else platform,
                 'start': {'x': x, 'y': y, 'z': z_limits[0] if flyer else 0.0, 'yaw': yaw}}
        if flyer:
            entry['options'] = {'z_limits': z_limits}
        robots.append(entry)
    world = World.from_config(world_cfg, robots, seed)
    finding_ok = finding if finding is not None and all(
        r in finding.robot_ids for r in formation.robot_ids) else None
    agents = {}
    flyer_axle = float(mission.get('flyer_axle_length', 0.1054))
    for i, rid in enumerate(formation.robot_ids):
        robot_params = params
        if formation.vertical_bias[i] > 0.0:  # the flyer is a Khepera IV (wheel base 0.1054 m)
            robot_params = dataclasses.replace(params, axle_length=flyer_axle)
        core = TracerCore(robot_params, rid, formation, finding_ok)
        agents[rid] = _RobotAgent(rid, core, sensors, seed, sensor_period, control_period,
                                  formation.vertical_bias[i] > 0.0)
    runner = HeadlessRunner(world)
    runner.add(_SensorComponent(agents, sensor_period))
    runner.add(_RangeComponent(agents, params.range_period))
    control = _ControlComponent(agents, control_period, bool(mission.get('record_status')))
    runner.add(control)
    recorder = _Recorder(list(formation.robot_ids), float(mission.get('record_period', 0.5)))
    runner.add(recorder)

    stop_distance = float(mission.get('stop_distance', 0.1))
    end_x = float(source[0]) - stop_distance
    events = sorted(mission.get('events') or [], key=lambda e: float(e['t']))
    pending = list(events)
    declared_time = [math.nan]
    arena_hi = np.asarray(world_cfg['arena']['max'], dtype=float)

    def stop(w) -> bool:
        while pending and w.t >= float(pending[0]['t']):
            event = pending.pop(0)
            _apply_event(event, agents)
        alive = [n for n, a in agents.items() if not a.silent]
        centroid_x = np.mean([w.pose(n)[0] for n in alive])
        outputs = [agents[n].output for n in alive if agents[n].output is not None]
        if outputs and all(o.mode in (4, 5) for o in outputs):
            if math.isnan(declared_time[0]):
                declared_time[0] = w.t
            return True
        if centroid_x >= arena_hi[0]:  # left the arena upwind (the world has no walls)
            return True
        return bool(mission.get('stop_on_arrival', True)) and centroid_x >= end_x

    duration = float(mission.get('duration', 400.0))
    runner.run(duration, stop=stop)
    recorder.step(world.t, world)
    times = np.asarray(recorder.times)
    all_poses = np.asarray(recorder.poses)
    alive_idx = [i for i, r in enumerate(formation.robot_ids) if not agents[r].silent]
    centroid = all_poses[:, alive_idx, :3].mean(axis=1)
    metrics = evaluate_run(times, centroid, source, end_x=end_x, timeout=duration,
                           success_tolerance=float(mission.get('success_tolerance', 0.25)))
    result = {
        'name': mission.get('name', ''),
        'seed': seed,
        'times': times,
        'robots': list(formation.robot_ids),
        'poses': all_poses,
        'centroid': centroid,
        'source': source,
        'arena': (np.asarray(world_cfg['arena']['min']), np.asarray(world_cfg['arena']['max'])),
        'modes': {r: (a.output.mode if a.output is not None else 0) for r, a in agents.items()},
        'crosswind_scale': {r: a.core.crosswind_scale for r, a in agents.items()},
        'declared_time': declared_time[0],
        'end_time': float(world.t),
    }
    result.update(metrics)
    if mission.get('record_status'):
        result['status'] = control.status_log
    return result


def _apply_event(event: Mapping, agents: Dict[str, _RobotAgent]) -> None:
    """Apply a timed mission event: ``set_mode`` (all robots) or ``silence`` (one robot)."""
    if 'set_mode' in event:
        mode = event['set_mode']
        mode = MODE_BY_NAME[mode] if isinstance(mode, str) else int(mode)
        for agent in agents.values():
            ok, message = agent.core.set_mode(mode)
            if not ok:
                raise ValueError(f'mission.events: set_mode {event["set_mode"]!r} rejected: '
                                 f'{message}')
    elif 'silence' in event:
        name = str(event['silence'])
        if name not in agents:
            raise ValueError(f'mission.events: silence: unknown robot {name!r}')
        agents[name].silent = True
    else:
        raise ValueError(f'mission.events: unknown event {dict(event)!r}')

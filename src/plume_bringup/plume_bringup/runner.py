"""``plume-run``: a mission file run headless (no DDS), on the graph's own parts.

``run_mission(mission, seed, overrides)`` runs the same mission file that ``plume-launch``
starts in the ROS graph, in one process and faster: it builds the world from the world set-up
the launcher writes for the world node (:func:`plume_bringup.world_setup.world_setup`: world
block, robots and start poses, seed, events), each robot's simulated sensor rigs
(``sensor_drivers.core.rigs``, the objects the sim driver nodes wrap) from the parameter
values its driver nodes would get, its controller core (tracer, marine leader, follower,
lawnmower leader, baseline) from the values its controller node would get, the modems
(``SimModemCore``) on the world's acoustic medium, the robot-to-robot radio, the mission's
events and its end rule (:mod:`plume_bringup.end_rule`).

The data flow and the rates are the graph's: the world publishes ground truth (pose, flow,
salinity) and wheel increments at its ``odometry_period`` / ``wheel_encoder_period``
(0.1 s), each sensor rig samples at its driver's ``rate`` from the latest truth, each
controller steps at its ``control_period`` on the inputs received so far, and a command acts
from the next world step. Random streams are the graph's: the world's seed is the mission seed,
each rig draws from ``driver_stream(robot_seed, robot, driver node name)``.

The result carries the same fields as the graph's summary and ``analysis.json``: ``alpha_pct``,
``eps_m``, ``success``, ``time_to_source_s``, ``reason`` ...; follower missions the δ/ε
statistics per follower.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import math
import pathlib
import sys
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from plume_bringup.analyze import follower_entry, mission_silence_times, tracer_metrics
from plume_bringup.end_rule import EndRule
from plume_bringup.events import apply_event, check_world_events, EventSchedule
from plume_bringup.robot_config import (make_controller, node_values, robot_parameter_sources,
                                        TRACER_ROLES)
from plume_bringup.launcher import json_default
from plume_bringup.mission import (apply_overrides, load_mission, Mission, MissionError,
                                   parse_override, RobotSpec)
from plume_bringup.nodes_registry import drivers_of
from plume_bringup.params import read_document
from plume_bringup.starts import resolve_start
from plume_bringup.sweep import summary_rows, write_rows
from plume_bringup.world_setup import world_setup
from plume_common.seeding import driver_stream, robot_seed
from plume_sim.core.headless import HeadlessRunner
from plume_sim.core.schedule import Schedule
from plume_sim.core.setup import build_world
from plume_sim.core.world import World
from plume_sim.node_parameters import WORLD_NODE_PARAMETERS
from sensor_drivers.core.modem import decode_reply_fields, SimModemCore
from sensor_drivers.core.rigs import DRIVER_NODE_NAMES, make_modem, make_rig, PARAMS_TYPES

#: the world node's publishing periods (its declared defaults), s
WORLD_ODOMETRY_PERIOD = float(WORLD_NODE_PARAMETERS['odometry_period'])
WORLD_WHEEL_PERIOD = float(WORLD_NODE_PARAMETERS['wheel_encoder_period'])
#: s without a command after which the world stops a robot (the world node's default)
COMMAND_TIMEOUT = float(WORLD_NODE_PARAMETERS['command_timeout'])
MODEM_POLL_PERIOD = 0.5        #: s, the sim modem node's poll timer


# ----------------------------------------------------------------------------- parameters
#: parameter files already parsed in this process, by (path, mtime, size): a sweep worker
#: parses each file once, not once per node of every robot of every run
_DOCUMENTS: Dict[tuple, Dict[str, Any]] = {}


def _parameter_documents(sources: Sequence[Any]) -> List[Any]:
    """Return ``sources`` with each file replaced by its parsed document (cached per process).

    The values are those :func:`plume_bringup.params.read_document` gives (the same reader,
    the same errors); a file that cannot be stat'ed is left for it to report.
    """
    out: List[Any] = []
    for source in sources:
        if isinstance(source, Mapping):
            out.append(source)
            continue
        path = pathlib.Path(source)
        try:
            stat = path.stat()
        except OSError:
            out.append(source)
            continue
        key = (str(path.resolve()), stat.st_mtime_ns, stat.st_size)
        if key not in _DOCUMENTS:
            _DOCUMENTS[key] = read_document(path)
        out.append(_DOCUMENTS[key])
    return out


# ----------------------------------------------------------------------------- robots
@dataclasses.dataclass
class Inputs:
    """Latest ground truth of one robot as the world node last published it."""

    pose: np.ndarray
    flow: np.ndarray
    salinity: float = math.nan
    concentration: float = 0.0


class RobotStack:
    """One robot: its sensor rigs and its controller, as its robot host runs them."""

    def __init__(self, mission: Mission, robot: RobotSpec, index: int, seed: int) -> None:
        self.spec = robot
        self.name = robot.name
        self.index = index
        self.silent = False
        self._documents = _parameter_documents(robot_parameter_sources(mission, robot, seed))
        shared = node_values(self.sources, robot, '_any_node_')
        self.seed = int(shared.get('seed', robot_seed(seed, index)))
        self.rigs: Dict[str, Any] = {}
        self.modem: Optional[SimModemCore] = None
        drivers = drivers_of(robot)
        for sensor, flavour in sorted(drivers.items()):
            if flavour != 'sim':
                raise MissionError(f'{mission.path}: robot {robot.name}: driver {sensor}='
                                   f'{flavour} cannot run headless (sim drivers only)')
            if sensor == 'base':
                continue
            node = DRIVER_NODE_NAMES[sensor]
            values = node_values(self.sources, robot, node)
            # the node takes what it declares from every matching section (a robot-wide `/**`
            # value included) and ignores the rest; so does the rig
            fields = {f.name for f in dataclasses.fields(PARAMS_TYPES[sensor])}
            rig_values = {k: v for k, v in values.items() if k in fields}
            if sensor == 'modem':
                try:
                    self.modem = make_modem(robot.name, rig_values)
                except ValueError as error:
                    raise MissionError(f'{mission.path}: robot {robot.name}: {error}') from None
                continue
            try:
                self.rigs[sensor] = make_rig(sensor, rig_values,
                                             driver_stream(self.seed, robot.name, node))
            except ValueError as error:
                raise MissionError(f'{mission.path}: robot {robot.name}: {error}') from None
        self.controller = make_controller(mission, robot, self.sources)

    @property
    def sources(self) -> List[Any]:
        """The robot's parameter documents, in order (fresh objects, as re-reading the files)."""
        return copy.deepcopy(self._documents)


# ----------------------------------------------------------------------------- the run
class _Periodic:
    """A HeadlessRunner component calling ``fn(t, world)`` every ``period`` s."""

    def __init__(self, period: float, fn) -> None:
        self.period = float(period)
        self.fn = fn

    def step(self, t: float, world) -> None:
        self.fn(t, world)


class HeadlessMission:
    """A mission assembled for a headless run; :meth:`run` steps it to its end."""

    def __init__(self, mission: Mission, seed: int) -> None:
        self.mission = mission
        self.seed = int(seed)
        # the world node's own set-up (world.yaml in a graph run), built the same way
        self.world = build_world(world_setup(mission, self.seed))
        self.stacks = [RobotStack(mission, r, i, self.seed) for i, r in enumerate(mission.robots)]
        self.by_name = {s.name: s for s in self.stacks}
        self.inputs: Dict[str, Inputs] = {}
        self.track: List[tuple] = []             # (t, name, x, y, z, yaw) at odometry period
        self.reason = ''
        self.log: List[str] = []                 # applied events, one line each
        self._outbox: List[tuple] = []           # radio shares sent in the current tick
        self._last_command_t: Dict[str, float] = {}
        tracers = [s.name for s in self.stacks
                   if s.spec.role in (*TRACER_ROLES, 'baseline')]
        self.end_rule = EndRule(mission.end, mission.duration, self.world.source_position,
                                self.world.mean_flow, tracers, arena=self.world.arena)
        self.events = _event_schedule(mission)
        # the world node checks its world events at start-up: so does a headless run
        check_world_events(self.world, list(getattr(mission, 'events', None) or []))
        self.runner = HeadlessRunner(self.world)
        self.visible: Dict[tuple, bool] = {}
        # the world node's schedules; t = 0 is published below, as the node does at start-up
        self._odometry = Schedule(WORLD_ODOMETRY_PERIOD, start=WORLD_ODOMETRY_PERIOD)
        self._wheels = Schedule(WORLD_WHEEL_PERIOD, start=WORLD_WHEEL_PERIOD)
        self._publish_truth(0.0, self.world)
        self._publish_odour(self.world)
        self.runner.add(_Periodic(self.world.dt, self._world_outputs))
        # the nodes' timers (created at t = 0) first fire one period later
        for stack in self.stacks:
            for sensor, rig in stack.rigs.items():
                self.runner.add(_Periodic(rig.period, self._sampler(stack, sensor, rig)),
                                first=rig.period)
            if stack.modem is not None:
                self.runner.add(_Periodic(MODEM_POLL_PERIOD,
                                          lambda t, w, s=stack: self._modem_poll(s, t)),
                                first=MODEM_POLL_PERIOD)
            if stack.controller is not None:
                self.runner.add(_Periodic(stack.controller.period,
                                          lambda t, w, s=stack: self._control(s, t)),
                                first=stack.controller.period)

    # -- the world node's outputs ----------------------------------------------------------
    def _publish_truth(self, t: float, world: World) -> None:
        names = [s.name for s in self.stacks]
        poses = [world.pose(n) for n in names]
        points = np.array([pose[:3] for pose in poses]).reshape(-1, 3)
        flows = world.flow(points)
        salinity = world.salinity(points).tolist()
        for i, name in enumerate(names):
            pose = poses[i]
            previous = self.inputs.get(name)
            self.inputs[name] = Inputs(pose=np.array(pose, dtype=float), flow=flows[i],
                                       salinity=float(salinity[i]),
                                       concentration=previous.concentration if previous else 0.0)
            self.track.append((t, name, *pose.tolist()))
        # line of sight with the same world state as the poses (ground_truth/line_of_sight)
        self.visible = world.lines_of_sight(names)
        for name in names:
            pose = self.inputs[name].pose
            stack = self.by_name[name]
            if stack.controller is not None and hasattr(stack.controller, 'on_navigation') \
                    and world.vehicles[name].has_navigation and not stack.silent:
                stack.controller.on_navigation(pose[:3], float(pose[3]),
                                               float(world.body_velocity(name)[0]), t)

    def _publish_odour(self, world: World) -> None:
        names = [s.name for s in self.stacks]
        for name, value in zip(names, world.odour_concentration(names)):
            self.inputs[name].concentration = float(value)

    def _world_outputs(self, t: float, world: World) -> None:
        # the world node stops a robot whose commands stopped coming (before its next step)
        for name, t_command in list(self._last_command_t.items()):
            if t - t_command > COMMAND_TIMEOUT:
                world.stop_vehicle(name)
                del self._last_command_t[name]
        self._deliver_shares(t)
        self._publish_odour(world)          # ground_truth/odour: every step
        if self._odometry.due(t):
            self._publish_truth(t, world)
            self._check_end(t)
        if self._wheels.due(t):
            for stack in self.stacks:
                if world.vehicles[stack.name].has_wheel_encoders:
                    left, right = world.wheel_increments(stack.name)
                    if stack.controller is not None and not stack.silent and \
                            hasattr(stack.controller, 'on_wheels'):
                        stack.controller.on_wheels(left, right, t)
        for frame in world.acoustic.deliver(t):
            stack = self.by_name.get(frame.get('receiver_id'))
            if stack is None or stack.modem is None or stack.silent:
                continue
            frame = dict(frame)
            for event in stack.modem.receive(frame):
                self._modem_event(stack, event, frame, t)
        for event in self.events.due(t) if self.events is not None else ():
            self._apply_event(event, t)

    # -- sensor rigs, as the sim driver nodes ------------------------------------------------
    def _sampler(self, stack: RobotStack, sensor: str, rig):
        def sample(t: float, world: World) -> None:
            if stack.silent:
                return
            truth = self.inputs[stack.name]
            controller = stack.controller
            if sensor == 'wind':
                reading = rig.sample(truth.flow, float(truth.pose[3]), t)
                _call(controller, 'on_wind', reading, t)
            elif sensor == 'odour':
                reading = rig.sample(truth.concentration, t)
                # simulated readings are always used (OdourReading.TECHNOLOGY_SIMULATED)
                _call(controller, 'on_odour', reading.value, True, t)
            elif sensor == 'salinity':
                reading = rig.sample(truth.salinity, t)
                _call(controller, 'on_salinity', reading.salinity, t)
            elif sensor == 'gps_compass':
                reading = rig.sample(truth.pose, t)
                _call(controller, 'on_fix', reading.latitude, reading.longitude, t)
                _call(controller, 'on_compass', reading.heading, t)
            elif sensor == 'range_bearing':
                neighbours = {s.name: (s.index, self.inputs[s.name].pose) for s in self.stacks
                              if s is not stack and not s.silent}
                visible = {n: self.visible.get((stack.name, n), True) for n in neighbours}
                readings = rig.sample(truth.pose, neighbours, visible, t)
                _call(controller, 'on_ranges', readings, t)
        return sample

    # -- modems ------------------------------------------------------------------------------
    def _modem_event(self, stack: RobotStack, event, frame: Mapping, t: float) -> None:
        controller = stack.controller
        if event.kind == 'rx':
            _call(controller, 'on_modem_rx', frame['kind'], frame['source_id'], event.payload,
                  event.t)
        elif event.kind == 'range':
            fields = decode_reply_fields(event.payload) if event.payload else {}
            _call(controller, 'on_range', event.text, float(event.range), event.t,
                  fields.get('heading'), fields.get('crosswind_scale'),
                  fields.get('vertical_scale'))

    def _modem_poll(self, stack: RobotStack, t: float) -> None:
        stack.modem.poll(t)

    # -- controllers, as the controller nodes' timers ----------------------------------------
    def _control(self, stack: RobotStack, t: float) -> None:
        world = self.world
        if stack.silent:
            return
        command = stack.controller.step(t) or {}
        if 'twist' in command:
            world.command_twist(stack.name, *command['twist'])
            self._last_command_t[stack.name] = t
        if 'reference' in command:
            world.command_reference(stack.name, *command['reference'])
            self._last_command_t[stack.name] = t
        if 'modem_tx' in command and stack.modem is not None:
            destination, kind, payload = command['modem_tx']
            frame = stack.modem.transmit(destination, kind, payload, t)
            world.acoustic.send({k: frame[k] for k in ('source_id', 'destination_id', 'kind',
                                                       'payload')}, t)
        if 'share' in command:
            self._outbox.append((stack, command['share'], t))

    def _deliver_shares(self, t: float) -> None:
        """Deliver the radio shares of the last tick (before any controller's next tick).

        In the graph every controller of a tick computes before it hears the others' shares of
        that tick (they run at once, in separate processes); so here no controller sees a share
        of the same tick, whatever the order the stacks are stepped in.
        """
        outbox, self._outbox = self._outbox, []
        if not outbox:
            return
        receivers = [other for other in self.stacks
                     if not other.silent and other.controller is not None and
                     hasattr(other.controller, 'on_share')]
        transmit = self.world.radio.transmit
        for stack, share, t_sent in outbox:
            for other in receivers:
                if other is not stack and transmit(stack.name, other.name, t_sent):
                    other.controller.on_share(share, t)

    # -- events and end --------------------------------------------------------------------
    def _apply_event(self, event, t: float) -> None:
        self.log.append(apply_event(event, self, t))

    def _check_end(self, t: float) -> None:
        if self.reason:
            return
        positions = {s.name: self.inputs[s.name].pose[:3] for s in self.stacks if not s.silent}
        declared = {s.name: bool(getattr(s.controller, 'declared', False))
                    for s in self.stacks if not s.silent}
        reason = self.end_rule.update(t, positions, declared)
        if reason:
            self.reason = reason

    def run(self) -> Dict[str, Any]:
        """Run to the mission's end; return the summary (see :func:`run_mission`)."""
        self.runner.run(self.mission.duration + 1e-6, stop=lambda w: bool(self.reason))
        if not self.reason:                # the end rule's last word, at the final time
            self._publish_truth(self.world.t, self.world)
            self._check_end(self.world.t)
        if not self.reason:
            self.reason = f'timeout ({self.mission.duration:.0f} s sim time)'
        return self.summary()

    def summary(self) -> Dict[str, Any]:
        """Return the mission's result with the graph's summary and analysis fields."""
        mission = self.mission
        result: Dict[str, Any] = {'mission': mission.name, 'seed': self.seed,
                                  'scenario': self.world.scenario, 'reason': self.reason,
                                  'sim_time': float(self.world.t),
                                  'robots': [s.name for s in self.stacks]}
        # a robot silenced by an event is out of the centroid, as it is out of the end rule's
        tracers = [s.name for s in self.stacks
                   if s.spec.role in (*TRACER_ROLES, 'baseline') and not s.silent]
        tracks = self.tracks()
        if tracers:
            result.update(tracer_metrics(tracks, tracers, self.world.source_position,
                                         mission.end, mission.duration,
                                         self.world.config.get('tracking'), self.seed))
            result['modes'] = {s.name: getattr(s.controller, 'mode', None)
                               for s in self.stacks if s.name in tracers}
            result['source_declared'] = any(getattr(s.controller, 'declared', False)
                                            for s in self.stacks)
        quiet = mission_silence_times(mission)
        for stack in self.stacks:
            log = getattr(stack.controller, 'status_log', None)
            if stack.spec.role == 'follower' and log:
                result.setdefault('followers', {})[stack.name] = follower_entry(
                    self.by_name, stack.name, tracks, np.asarray(log, dtype=float),
                    quiet.get(stack.name, math.inf))
        if quiet and tracers:
            result.update(drop_delays(
                quiet, {s.name: (_loss_log(s.controller), s.controller.period)
                        for s in self.stacks if s.name in tracers and s.controller is not None}))
        return result

    def tracks(self) -> Dict[str, np.ndarray]:
        """Return per robot the (t, x, y, z, yaw) ground truth at the odometry period."""
        out: Dict[str, List[tuple]] = {}
        for t, name, *pose in self.track:
            out.setdefault(name, []).append((t, *pose))
        return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def drop_delays(silenced: Mapping[str, float],
                team: Mapping[str, tuple]) -> Dict[str, Any]:
    """Return how many control cycles the team took to drop each silenced robot.

    ``silenced``: robot -> silence time (s); ``team``: the robots still running -> (their
    tracer's ``loss_log`` of (t, dropped robot), or None when it does not run the robot-loss
    rule (``loss_cycles`` 0, the thesis); their control period, s). A robot dropped at the
    k-th control cycle at or after the silence counts k (t_drop - t_silence = (k - 1)
    periods); one never dropped counts infinity. ``drop_cycles_max`` is the largest over the
    (silenced robot, team mate) pairs that were dropped, ``dropped_all`` whether every pair
    was (both None when no team mate runs the rule), ``drop_cycles`` the pairs themselves.
    """
    pairs: Dict[str, float] = {}
    for lost, t_silence in sorted(silenced.items()):
        for name, (log, period) in sorted(team.items()):
            if log is None or name == lost:
                continue
            times = [t for t, rid in log if rid == lost and t >= t_silence - 1e-9]
            pairs[f'{name}:{lost}'] = (math.floor((times[0] - t_silence) / period + 1e-6) + 1
                                       if times else math.inf)
    dropped = [v for v in pairs.values() if math.isfinite(v)]
    return {'drop_cycles': pairs,
            'drop_cycles_max': max(dropped) if dropped else None,
            'dropped_all': len(dropped) == len(pairs) if pairs else None}


def _loss_log(controller) -> Optional[list]:
    """A tracer's log of dropped team mates, or None if it does not run the loss rule."""
    core = getattr(controller, 'core', None)
    if core is None or getattr(core.params, 'loss_cycles', 0) <= 0:
        return None
    return core.loss_log


def _call(controller, method: str, *args) -> None:
    handler = getattr(controller, method, None) if controller is not None else None
    if handler is not None:
        handler(*args)


def _event_schedule(mission: Mission) -> Optional[EventSchedule]:
    events = list(getattr(mission, 'events', None) or [])
    return EventSchedule(events) if events else None


def run_mission(mission, seed: Optional[int] = None,
                overrides: Optional[Mapping[str, Any]] = None,
                keep: bool = False, observe=None) -> Dict[str, Any]:
    """Run a mission headless and return its summary.

    Parameters
    ----------
    mission : str, pathlib.Path, mapping or Mission
        A mission file (path or name in ``config/missions``), a document ``{mission: ...}``,
        or a loaded :class:`~plume_bringup.mission.Mission`.
    seed : int, optional
        World and sensor seed (default: the mission's ``seed``).
    overrides : mapping, optional
        Dotted-key overrides of the mission (``plume_bringup.mission.apply_overrides``).
    keep : bool
        Also return the :class:`HeadlessMission` under ``'_run'`` (tracks, controllers).
    observe : callable, optional
        Called with the assembled :class:`HeadlessMission` before it runs (e.g. to add a
        recorder component to its ``runner``; :mod:`plume_bringup.sweep` does).

    Returns
    -------
    dict
        ``reason``, ``sim_time`` (s), for tracer missions ``alpha_pct`` (%), ``eps_m`` (m),
        ``success``, ``time_to_source_s`` ...; ``followers`` with δ/ε statistics.
    """
    if not isinstance(mission, Mission):
        mission = load_mission(mission, check_ports=False, overrides=overrides)
    elif overrides:                        # on top of what the Mission already carries
        mission = load_mission(apply_overrides({'mission': mission.raw}, overrides),
                               check_ports=False)
    seed = mission.seed if seed is None else int(seed)
    run = HeadlessMission(resolve_start(mission, seed), seed)
    if observe is not None:
        observe(run)
    result = run.run()
    if keep:
        result['_run'] = run
    return result


def parse_seeds(text: str) -> List[int]:
    """Parse ``3``, ``0-29`` or ``1,4,7-9`` into a list of seeds."""
    seeds: List[int] = []
    for part in str(text).split(','):
        part = part.strip()
        if '-' in part:
            lo, hi = part.split('-', 1)
            seeds.extend(range(int(lo), int(hi) + 1))
        elif part:
            seeds.append(int(part))
    return seeds


def result_lines(result: Mapping[str, Any]) -> List[str]:
    """Return the machine-readable last lines (as ``make demo`` prints them)."""
    lines = []
    if 'alpha_pct' in result:
        lines.append(f'alpha: {_fmt(result.get("alpha_pct"), 3)}')
        lines.append(f'eps_m: {_fmt(result.get("eps_m"), 4)}')
    for name, stats in sorted((result.get('followers') or {}).items()):
        lines.append(f'{name}_delta_p95_m: {_fmt(stats.get("delta_abs_p95_m"), 3)}')
        lines.append(f'{name}_eps_mean_m: {_fmt(stats.get("eps_mean_m"), 3)}')
    return lines


def _fmt(value, digits: int) -> str:
    try:
        return f'{float(value):.{digits}f}'
    except (TypeError, ValueError):
        return 'nan'


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``plume-run``."""
    parser = argparse.ArgumentParser(prog='plume-run', description=__doc__.split('\n\n')[0])
    parser.add_argument('mission', help='mission YAML (path, or name in config/missions)')
    parser.add_argument('--headless', action='store_true',
                        help='run without DDS in this process (the only mode of plume-run; '
                             'plume-launch runs the ROS graph)')
    parser.add_argument('--seed', type=int, help='override mission.seed')
    parser.add_argument('--seeds', help='run several seeds: 0-29 or 1,3,5')
    parser.add_argument('--set', action='append', default=[], metavar='KEY.PATH=VALUE',
                        help='override a mission field, e.g. world.overrides.wind_speed=0.5')
    parser.add_argument('--json', help='write the result(s) as JSON to this file')
    parser.add_argument('--csv', help='with --seeds: write one row per run to this CSV')
    args = parser.parse_args(argv)
    try:
        overrides = dict(parse_override(s) for s in args.set)
        mission = load_mission(args.mission, check_ports=False, overrides=overrides)
        seeds = parse_seeds(args.seeds) if args.seeds else \
            [mission.seed if args.seed is None else args.seed]
        results = []
        for seed in seeds:
            result = run_mission(mission, seed)
            results.append(result)
            print(f'plume-run: {mission.name} seed {seed}: {result["reason"]} after '
                  f'{result["sim_time"]:.1f} s sim time', flush=True)
    except (MissionError, ValueError) as error:
        print(f'plume-run: error: {error}', file=sys.stderr)
        return 2
    if len(results) > 1:
        if args.csv:
            write_rows(pathlib.Path(args.csv), results)
        for line in summary_rows(results):
            print(line)
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(results if len(results) > 1
                                                      else results[0], indent=2,
                                                      default=json_default))
    for line in result_lines(results[-1] if len(results) == 1 else _mean(results)):
        print(line)
    return 0


def _mean(results: Sequence[Mapping[str, Any]]) -> Dict[str, Any]:
    keys = ('alpha_pct', 'eps_m')
    out = {k: float(np.nanmean([float(r[k]) for r in results if k in r]))
           for k in keys if any(k in r for r in results)}
    return out


if __name__ == '__main__':
    sys.exit(main())

"""``plume-launch``: run a mission in the ROS graph, or one robot's nodes on a vehicle.

Given a mission file it starts, each as its own child process (own process group, killed with
the launcher even if the launcher itself is killed: ``PR_SET_PDEATHSIG``):

* the world (``plume_sim.world_node``) — simulation only, not with ``--robot``; it reads only
  the resolved world set-up ``<run_dir>/world.yaml`` (:mod:`plume_bringup.world_setup`, the
  one the headless runner builds its world from);
* the recorder (``plume_bringup.recorder``) — unless ``--no-record``;
* with ``--foxglove [PORT]``, the live bridge (``plume_bringup.foxglove_bridge``, bound to
  ``--foxglove-host``, default 127.0.0.1);
* one *robot host* per robot (``plume_bringup.robot_host``) running that robot's driver and
  controller nodes in one executor under the robot's namespace, with ``use_sim_time``, the
  mission's parameter files and a generated per-robot parameter file.

While running it prints progress (sim time, real-time factor, formation centroid's distance to
the source, tracer modes) and ends when the mission ends (source declared, timeout in sim time,
centroid past the source), on Ctrl-C/SIGTERM, or when a child dies (its log tail is printed and
the exit code is 3). A robot host that dies after its controller was heard is instead reported
and dropped, and the others go on (``mission.on_robot_exit: continue``, the default; ``abort``
keeps the old rule); when every robot is lost the mission ends with exit 3. DDS defaults to
loopback (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) unless ``--discovery-range SUBNET`` is
given for a real fleet.
"""

from __future__ import annotations

import argparse
import ctypes
import datetime
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time
from typing import Dict, List, Optional

import yaml
from plume_common.seeding import robot_seed
from plume_sim.core.scenarios import build

from plume_bringup.mission import (Mission, MissionError, RobotSpec, load_mission,
                                   parse_override)
from plume_bringup.nodes_registry import drivers_of, nodes_for_robot
from plume_bringup.param_schema import robot_parameter_names
from plume_bringup.params import node_parameters
from plume_bringup.starts import resolve_start
from plume_bringup.world_setup import write_world_setup

EXIT_OK = 0
EXIT_CONFIG = 2
EXIT_CHILD_DIED = 3
EXIT_INTERRUPTED = 130


def _pdeathsig():
    """Child pre-exec hook: new session, and SIGINT when the launcher dies (no orphans)."""
    os.setsid()
    try:
        libc = ctypes.CDLL('libc.so.6', use_errno=True)
        libc.prctl(1, signal.SIGINT)  # PR_SET_PDEATHSIG = 1
    except OSError:
        pass


class Child:
    """A started child process with its log file."""

    def __init__(self, name: str, args: List[str], env: Dict[str, str], log_dir: pathlib.Path):
        self.name = name
        self.args = args
        self.log_path = log_dir / f'{name}.log'
        self._log = open(self.log_path, 'wb')
        self.proc = subprocess.Popen([sys.executable, *args], env=env, stdout=self._log,
                                     stderr=subprocess.STDOUT, preexec_fn=_pdeathsig)

    def alive(self) -> bool:
        """Return True while the process runs."""
        return self.proc.poll() is None

    def tail(self, lines: int = 25) -> str:
        """Return the last ``lines`` lines of the child's log."""
        self._log.flush()
        try:
            text = self.log_path.read_text(errors='replace').splitlines()
        except OSError:
            return ''
        return '\n'.join(text[-lines:])

    def interrupt(self) -> None:
        """Send SIGINT to the child's process group."""
        if self.alive():
            try:
                os.killpg(self.proc.pid, signal.SIGINT)
            except ProcessLookupError:
                pass

    def wait(self, timeout: float) -> Optional[int]:
        """Wait up to ``timeout`` s; then SIGKILL the group. Return the exit code."""
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            return self.proc.wait(timeout=5.0)
        finally:
            self._log.close()


#: raw VOC counts per world odour unit of an emulated odour board (and its serial driver):
#: the board's 16-bit counts then span 0-32767 units (tunnel peaks ~12 000, resolution 0.5)
EMULATED_COUNTS_PER_UNIT = 2.0


def robot_parameters(mission: Mission, robot: RobotSpec, seed: int,
                     device_dir: pathlib.Path) -> Dict:
    """Return the generated ROS parameter file content for one robot.

    Values shared by all the robot's nodes go under ``/**``; a per-robot ``params`` entry
    whose value is a mapping is scoped to the node of that name (``/**/<node>``), e.g.
    ``params: {leader: {leader_index: 1}}``. A modem driver is the acoustic master on a
    follower and a slave (responder) on leaders, unless the mission says otherwise. An
    ``emulated`` driver gets its pseudo-terminal (and, for wind, the board's calibration file)
    under ``device_dir``.
    """
    shared = {
        'robot_id': robot.name,
        'seed': robot_seed(seed, mission.robots.index(robot)),
        'team': [r.name for r in mission.robots],
    }
    if mission.formation is not None:
        shared['formation_file'] = str(mission.formation)
    for sensor, settings in robot.hardware.items():
        for key, value in settings.items():
            shared[f'{sensor}_{key}'] = value
    # only what a node of this robot declares (ROS would drop the rest): e.g. no
    # formation_file for a follower, no odour_port for a simulated odour driver
    declared = robot_parameter_names(robot)
    shared = {key: value for key, value in shared.items() if key in declared}
    scoped: Dict[str, Dict] = {}
    if 'modem' in drivers_of(robot):
        scoped['modem_driver'] = {'role': 'master' if robot.role == 'follower' else 'slave'}
    for sensor, flavour in sorted(drivers_of(robot).items()):
        if flavour == 'emulated':
            _emulated_parameters(mission, robot, sensor, pathlib.Path(device_dir), shared, scoped)
    for key, value in robot.params.items():
        if isinstance(value, dict):
            scoped.setdefault(key, {}).update(value)
        else:
            shared[key] = value
    document = {'/**': {'ros__parameters': shared}}
    for node, values in scoped.items():
        document[f'/**/{node}'] = {'ros__parameters': values}
    return document


#: parameters of the simulated driver that the emulated board takes over (same meaning)
EMULATED_BOARD_KEYS = {'odour': ('rate', 'rise_90', 'decay_10'),
                       'wind': ('rate', 'sigma_axis', 'sigma_direction')}


def _sim_driver_settings(mission: Mission, robot: RobotSpec, sensor: str) -> Dict:
    """Return the settings the robot's simulated ``<sensor>_driver`` would get.

    Resolved as rcl resolves them for that node (:func:`plume_bringup.params.node_parameters`
    over the mission's parameter files and the robot's own ``params``), keeping the keys the
    emulated board takes over.
    """
    scoped = {key: value for key, value in robot.params.items() if isinstance(value, dict)}
    robot_document = {f'/**/{node}': {'ros__parameters': dict(values)}
                      for node, values in scoped.items()}
    values = node_parameters([*mission.params, robot_document], f'/{robot.name}',
                             f'{sensor}_driver')
    return {k: v for k, v in values.items() if k in EMULATED_BOARD_KEYS[sensor]}


def _emulated_parameters(mission: Mission, robot: RobotSpec, sensor: str,
                         device_dir: pathlib.Path, shared: Dict, scoped: Dict) -> None:
    """Wire an ``emulated`` sensor: board on a pty under ``device_dir``, serial driver on it.

    The board takes over the simulated driver's noise and response settings.
    """
    base = device_dir / f'{robot.name}_{sensor}'
    for key in ('i2c_bus', 'baud', 'port', 'calibration_file'):   # no hardware here
        shared.pop(f'{sensor}_{key}', None)
    shared[f'{sensor}_port'] = f'{base}.pty'
    board = dict(_sim_driver_settings(mission, robot, sensor), link_path=f'{base}.pty')
    if sensor == 'odour':
        # the emulated board has no air baseline and the world's units: the driver
        # publishes counts / counts_per_unit, so both sides use the same scale
        board['counts_per_unit'] = EMULATED_COUNTS_PER_UNIT
        scoped['odour_driver'] = {'counts_per_unit': EMULATED_COUNTS_PER_UNIT,
                                  'baseline_window': 0.0}
    else:
        shared[f'{sensor}_calibration_file'] = f'{base}.cal'
        board['calibration_output'] = f'{base}.cal'
    scoped[f'emulated_{sensor}_board'] = board


#: controller node name of each role (the node whose ``control_period`` paces the world)
CONTROLLER_NODES = {'tracer': 'tracer', 'marine_leader': 'tracer', 'follower': 'follower',
                    'leader': 'leader', 'baseline': 'baseline'}


def parameter_sources(mission: Mission, robot: RobotSpec, seed: int,
                      device_dir: pathlib.Path) -> List:
    """Return the parameter documents a robot's nodes start with, in ``--params-file`` order:
    the mission's files, then the generated per-robot document.
    """
    return [*mission.params, robot_parameters(mission, robot, seed, device_dir)]


def controller_period(mission: Mission, robot: RobotSpec, seed: int) -> Optional[float]:
    """Return the control period (s) the robot's controller node is configured with.

    None for robots without a controller. The default 0.1 s is every controller node's
    declared default.
    """
    node = CONTROLLER_NODES.get(robot.role)
    if node is None:
        return None
    values = node_parameters(parameter_sources(mission, robot, seed, pathlib.Path('devices')),
                             f'/{robot.name}', node)
    return float(values.get('control_period', 0.1))


def resolved_raw(mission: Mission) -> Dict:
    """Return the mission's document body with its files as absolute paths (for a copy)."""
    raw = dict(mission.raw)
    if mission.formation is not None:
        raw['formation'] = str(mission.formation)
    if mission.params:
        raw['params'] = [str(p) for p in mission.params]
    return raw


def graph_radio_problem(mission: Mission) -> str:
    """Return why the ROS graph cannot run this mission's radio model ('' if it can).

    In the graph the robot-to-robot radio is the shared ``/formation/share`` topic, which
    delivers every share: radio loss, range and outages exist only headless (``plume-run``,
    where shares go through the world's radio). A mission that asks for them would run a
    different experiment in the graph, so the launcher refuses it.
    """
    world = dict(mission.world)
    overrides = dict(world.get('overrides') or {})
    radio = dict(build(world['scenario'], **overrides).get('radio') or {})
    if float(radio.get('loss_probability', 0.0)) > 0.0 or \
            float(radio.get('max_range', float('inf'))) != float('inf'):
        return f'world radio {radio} (loss or range)'
    for event in getattr(mission, 'events', None) or []:
        if event.action == 'radio_loss_probability' or \
                (event.action == 'outage' and event.params.get('outage') == 'radio'):
            return f'{event.where} ({event.action})'
    return ''


def build_environment(args) -> Dict[str, str]:
    """Return the children's environment: DDS range and domain, unbuffered Python."""
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = args.discovery_range or env.get(
        'ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if args.domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(args.domain_id)
    elif not env.get('ROS_DOMAIN_ID'):
        from plume_bringup.domains import reserve_domain
        env['ROS_DOMAIN_ID'] = str(reserve_domain())   # free on this machine, held until exit
    env['PYTHONUNBUFFERED'] = '1'
    env['RCUTILS_COLORIZED_OUTPUT'] = '0'
    return env


def run_environment(env: Dict[str, str], run_dir: pathlib.Path) -> Dict[str, str]:
    """Return ``env`` with the nodes' rcl log files kept in the run (``logs/ros``)."""
    env = dict(env)
    env['ROS_LOG_DIR'] = str(run_dir / 'logs' / 'ros')
    return env


def parse_driver_overrides(values: List[str]) -> Dict[str, str]:
    """Parse ``--driver SENSOR=FLAVOUR`` options."""
    overrides = {}
    for value in values or []:
        if '=' not in value:
            raise MissionError(f'--driver {value}: expected SENSOR=sim|serial|emulated')
        sensor, flavour = value.split('=', 1)
        overrides[sensor.strip()] = flavour.strip()
    return overrides


def make_run_dir(base: pathlib.Path, mission: Mission, seed: int) -> pathlib.Path:
    """Create and return ``<base>/<mission>_<UTC time>_s<seed>`` (unique)."""
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime('%Y%m%dT%H%M%S')
    run = base / f'{mission.name}_{stamp}_s{seed}'
    suffix = 1
    while run.exists():
        run = base / f'{mission.name}_{stamp}_s{seed}_{suffix}'
        suffix += 1
    (run / 'logs').mkdir(parents=True)
    (run / 'params').mkdir()
    (run / 'devices').mkdir()
    return run


#: topics recorded and forwarded at most once per period (s): the world's 10 Hz filament
#: snapshots (~45 kB each)
THROTTLE_TOPICS = ('/world/filaments:1.0',)


def write_node_parameters(path: pathlib.Path, values: Dict[str, object]) -> pathlib.Path:
    """Write ``values`` as a ROS parameter file for any node (``/**``) and return ``path``."""
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}, sort_keys=False))
    return path


def start_children(mission: Mission, args, env: Dict[str, str], run_dir: pathlib.Path,
                   seed: int, robots: List[RobotSpec]) -> List[Child]:
    """Start world, recorder and robot hosts; return them in start order."""
    children: List[Child] = []
    logs = run_dir / 'logs'
    rtf = args.real_time_factor if args.real_time_factor is not None else float(
        mission.world.get('real_time_factor', 0.0))
    recording = mission.record.get('enabled', True) and not args.no_record
    # The world holds at t = 0 until every sim-time node subscribes to /clock: one per robot
    # node, two for the recorder (its clock and the recorded topic), two for the monitor.
    # Robots whose nodes run on another machine (--remote) count too: the world starts when
    # they have joined; so does the monitor of each remote robot's launcher (two; a remote
    # launcher should run with --no-record, the recorder here records its topics), and the
    # bridge (its clock and its discovery's subscription).
    simulated = sim_time(args)
    remote = len(mission.robots) - len(robots) if not args.robot else 0
    clock_subscribers = sum(len(nodes_for_robot(r)) for r in
                            (mission.robots if not args.robot else robots)) + 2 + \
        (2 if recording else 0) + 2 * remote + (2 if args.foxglove is not None else 0)
    if not args.robot:
        periods = [f'{r.name}:{controller_period(mission, r, seed)}' for r in mission.robots
                   if controller_period(mission, r, seed) is not None]
        # Values reach the nodes through parameter files written with yaml.safe_dump, never as
        # `-p name:=value` strings: rcl parses those as YAML, so a path holding ' #' or ': '
        # would be cut or retyped.
        world_params = write_node_parameters(run_dir / 'params' / 'world.yaml', {
            'world_file': str(run_dir / 'world.yaml'), 'seed': int(seed),
            'control_periods': periods or [''],
            'time_step': float(mission.world.get('time_step', 0.032)),
            'real_time_factor': float(rtf),
            'start_clock_subscribers': int(clock_subscribers)})
        children.append(Child('world', [
            '-m', 'plume_sim.world_node', '--ros-args', '--params-file', str(world_params)],
            env, logs))
    if recording:
        recorder_params = write_node_parameters(run_dir / 'params' / 'recorder.yaml', {
            'bag_path': str(run_dir / 'bag'),
            'segment_duration': float(mission.record['segment_duration']),
            'storage': str(mission.record['storage']),
            'throttle_topics': list(THROTTLE_TOPICS),
            'use_sim_time': simulated})
        children.append(Child('recorder', [
            '-m', 'plume_bringup.recorder', '--ros-args', '--params-file',
            str(recorder_params)], env, logs))
    if args.foxglove is not None:
        bridge_params = write_node_parameters(run_dir / 'params' / 'foxglove_bridge.yaml', {
            'host': str(args.foxglove_host), 'port': int(args.foxglove),
            'throttle_topics': list(THROTTLE_TOPICS), 'use_sim_time': simulated})
        children.append(Child('foxglove', [
            '-m', 'plume_bringup.foxglove_bridge', '--ros-args', '--params-file',
            str(bridge_params)], env, logs))
    for robot in robots:
        param_file = run_dir / 'params' / f'{robot.name}.yaml'
        param_file.write_text(yaml.safe_dump(robot_parameters(mission, robot, seed,
                                                              run_dir / 'devices')))
        node_specs = nodes_for_robot(robot)
        ros_args = ['--ros-args', '-r', f'__ns:=/{robot.name}',
                    '-p', f'use_sim_time:={"true" if simulated else "false"}']
        for shared in mission.params:
            ros_args += ['--params-file', str(shared)]
        ros_args += ['--params-file', str(param_file)]
        children.append(Child(f'robot_{robot.name}', [
            '-m', 'plume_bringup.robot_host', '--nodes', ','.join(node_specs), *ros_args],
            env, logs))
    return children


def sim_time(args) -> bool:
    """True when the started nodes run on the world's /clock (not on a vehicle's own clock)."""
    return not args.robot or bool(args.sim_time)


def stop_children(children: List[Child], timeout: float = 15.0) -> Dict[str, Optional[int]]:
    """Stop robots and world first, the observers (recorder, bridge) last: the bag sees the end."""
    codes = {}
    observers = ('recorder', 'foxglove')
    for group in ([c for c in children if c.name not in observers],
                  [c for c in children if c.name in observers]):
        for child in group:
            child.interrupt()
        for child in group:
            codes[child.name] = child.wait(timeout)
    return codes


def main(argv=None) -> int:
    """Entry point of ``plume-launch``."""
    parser = argparse.ArgumentParser(prog='plume-launch', description=__doc__.split('\n\n')[0])
    parser.add_argument('mission', help='mission YAML (path, or name in config/missions)')
    parser.add_argument('--robot', help='start only this robot\'s nodes (on a vehicle)')
    parser.add_argument('--driver', action='append', default=[], metavar='SENSOR=FLAVOUR',
                        help='override a driver flavour for the started robots '
                             '(sim|serial|emulated)')
    parser.add_argument('--seed', type=int, help='override mission.seed')
    parser.add_argument('--duration', type=float, help='s, override mission.duration')
    parser.add_argument('--set', action='append', default=[], metavar='KEY.PATH=VALUE',
                        help='override a mission field, e.g. world.overrides.wind_speed=0.5 '
                             '(as plume-run)')
    parser.add_argument('--real-time-factor', type=float,
                        help='world speed: 1 = real time, 0 = as fast as possible')
    parser.add_argument('--bag-dir', default='bags', help='folder for run directories')
    parser.add_argument('--remote', action='append', default=[], metavar='NAME',
                        help='a robot of the mission whose nodes run on another machine '
                             '(plume-launch MISSION --robot NAME --sim-time there); the world '
                             'simulates its vehicle and waits for it (repeatable)')
    parser.add_argument('--sim-time', action='store_true',
                        help='with --robot: run on the world\'s /clock, for a robot that '
                             'joins a simulated mission from another machine')
    parser.add_argument('--no-record', action='store_true', help='do not start the recorder')
    parser.add_argument('--foxglove', nargs='?', type=int, const=8765, default=None,
                        metavar='PORT', help='start the live Foxglove bridge on PORT '
                                             '(default 8765; docs/live.md)')
    parser.add_argument('--foxglove-host', default='127.0.0.1',
                        help='address the bridge binds to (default 127.0.0.1: this machine '
                             'only)')
    parser.add_argument('--domain-id', type=int, help='ROS_DOMAIN_ID for the children')
    parser.add_argument('--discovery-range', choices=['LOCALHOST', 'SUBNET', 'SYSTEM_DEFAULT'],
                        help='ROS_AUTOMATIC_DISCOVERY_RANGE (default LOCALHOST)')
    parser.add_argument('--progress-period', type=float, default=2.0,
                        help='s (wall), progress line period; 0 disables')
    parser.add_argument('--startup-timeout', type=float, default=60.0,
                        help='s (wall), time allowed until /clock ticks')
    parser.add_argument('--json', help='write the summary as JSON to this file')
    args = parser.parse_args(argv)

    try:
        overrides = parse_driver_overrides(args.driver)
        mission = load_mission(args.mission, check_ports=False,
                               overrides=dict(parse_override(s) for s in args.set))
        mission = resolve_start(mission, mission.seed if args.seed is None else args.seed)
        robots = [mission.robot(args.robot)] if args.robot else list(mission.robots)
        for name in args.remote:
            if args.robot:
                raise MissionError('--remote is for the machine that runs the world; '
                                   'it cannot be combined with --robot')
            remote = mission.robot(name)
            robots = [r for r in robots if r is not remote]
        if args.sim_time and not args.robot:
            raise MissionError('--sim-time is for --robot (the world node runs on sim time '
                               'anyway)')
        for robot in robots:
            robot.drivers.update(overrides)
        # Re-validate with the overrides applied (ports are opened only for started robots).
        from plume_bringup.mission import _check_port, flavour_problem
        for robot in robots:
            for sensor, flavour in robot.drivers.items():
                problem = flavour_problem(sensor, flavour)
                if problem:
                    raise MissionError(f'robot {robot.name}: driver {sensor}={flavour}: '
                                       f'{problem}')
                if flavour == 'emulated' and args.robot:
                    raise MissionError(f'--driver {sensor}=emulated needs the simulated world; '
                                       'it cannot run with --robot (use serial on hardware)')
                if flavour == 'serial':
                    index = mission.robots.index(robot)
                    _check_port(mission.path, f'mission.robots[{index}].hardware.{sensor}.port',
                                robot.hardware.get(sensor, {}).get('port'))
            nodes_for_robot(robot)
        problem = graph_radio_problem(mission)
        if problem:
            raise MissionError(f'{mission.path}: {problem}: the ROS graph\'s radio is the '
                               'shared /formation/share topic (every share arrives); radio '
                               'loss, range and outages run headless only (plume-run)')
    except MissionError as error:
        print(f'plume-launch: error: {error}', file=sys.stderr)
        return EXIT_CONFIG
    seed = mission.seed if args.seed is None else args.seed
    duration = mission.duration if args.duration is None else args.duration
    env = build_environment(args)
    run_dir = make_run_dir(pathlib.Path(args.bag_dir), mission, seed)
    env = run_environment(env, run_dir)
    # the mission as run (overrides applied): the analysis and a re-run read it; the world node
    # reads the world set-up (world block, robots with their start poses, seed, events)
    (run_dir / 'mission.yaml').write_text(yaml.safe_dump({'mission': resolved_raw(mission)},
                                                         sort_keys=False))
    write_world_setup(run_dir / 'world.yaml', mission, seed)
    print(f'plume-launch: mission {mission.name} seed {seed} -> {run_dir} '
          f'(ROS_DOMAIN_ID={env["ROS_DOMAIN_ID"]}, '
          f'discovery {env["ROS_AUTOMATIC_DISCOVERY_RANGE"]})', flush=True)

    interrupted = {'flag': False}

    def _on_signal(signum, frame):
        interrupted['flag'] = True

    previous = {s: signal.signal(s, _on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    children = start_children(mission, args, env, run_dir, seed, robots)
    from plume_bringup.monitor import MissionMonitor
    # the world's side watches every robot, those running elsewhere (--remote) included
    monitor = MissionMonitor(mission, robots if args.robot else list(mission.robots), env,
                             duration,
                             simulated=sim_time(args))
    reason, code = 'running', EXIT_OK
    silenced = set()          # children stopped by a silence event (not a failure)
    wall_start = time.monotonic()
    last_progress = wall_start
    try:
        while True:
            monitor.spin_once(0.1)
            # the graph side of the mission's events: set_mode requests, and a silenced
            # robot's nodes stopped (the world silences its vehicle; plume_bringup.monitor)
            for name in monitor.apply_events():
                silenced.add(f'robot_{name}')
                for child in children:
                    if child.name == f'robot_{name}':
                        child.interrupt()
            dead = [c for c in children if not c.alive() and c.name not in silenced]
            for child in [c for c in dead if c.name == 'foxglove']:
                # the live view is optional: its failure (e.g. the port is taken) is reported
                print(f'plume-launch: warning: the Foxglove bridge exited with '
                      f'{child.proc.returncode}; the mission goes on. Last lines of '
                      f'{child.log_path}:\n{child.tail()}', file=sys.stderr, flush=True)
                silenced.add(child.name)
                dead.remove(child)
            for child in [c for c in dead if c.name.startswith('robot_')]:
                name = child.name[len('robot_'):]
                # only a robot seen working is lost; a host that dies before its controller
                # was heard (a configuration error, a crash at start-up) ends the mission
                if mission.on_robot_exit != 'continue' or args.robot or \
                        name not in monitor.heard:
                    break
                # a fleet carries on without a lost robot: its neighbours drop its stale
                # edges (17.2.3) and the end rule forgets it (mission.on_robot_exit)
                print(f'plume-launch: warning: robot {name} exited with '
                      f'{child.proc.returncode} at t_sim={monitor.sim_time:.1f} s; the mission '
                      f'goes on without it (on_robot_exit: continue). Last lines of '
                      f'{child.log_path}:\n{child.tail()}', file=sys.stderr, flush=True)
                monitor.robot_lost(name, child.proc.returncode)
                silenced.add(child.name)
                dead.remove(child)
            if not dead and monitor.lost and \
                    {r.name for r in robots} <= {lost['robot'] for lost in monitor.lost}:
                reason, code = 'every robot lost', EXIT_CHILD_DIED
                break
            if dead:
                child = dead[0]
                reason, code = f'child {child.name} exited with {child.proc.returncode}', \
                    EXIT_CHILD_DIED
                print(f'plume-launch: {reason}; last lines of {child.log_path}:\n'
                      f'{child.tail()}', file=sys.stderr, flush=True)
                break
            if interrupted['flag']:
                reason, code = 'interrupted', EXIT_INTERRUPTED
                break
            if not monitor.started and time.monotonic() - wall_start > args.startup_timeout \
                    and not args.robot:
                reason, code = f'no /clock within {args.startup_timeout} s', EXIT_CHILD_DIED
                break
            end = monitor.end_reason()
            if end:
                reason = end
                break
            now = time.monotonic()
            if args.progress_period > 0 and now - last_progress >= args.progress_period:
                last_progress = now
                print(monitor.progress_line(now - wall_start), flush=True)
    finally:
        codes = stop_children(children)
        summary = monitor.summary(reason, time.monotonic() - wall_start)
        monitor.close()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    summary['run_dir'] = str(run_dir)
    summary['bag'] = str(run_dir / 'bag')
    summary['exit_codes'] = codes
    # the recorder's loss counts (its recorder_stats.json, written when it closed the bag)
    from plume_bringup.bagfiles import loss_summary, read_stats
    summary['recorder'] = loss_summary(read_stats(run_dir / 'bag'))
    (run_dir / 'summary.json').write_text(json.dumps(summary, indent=2, default=json_default))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(summary, indent=2, default=json_default))
    print(f'plume-launch: finished ({reason}) after {summary["sim_time"]:.1f} s sim time, '
          f'{summary["wall_time"]:.1f} s wall (RTF {summary["real_time_factor"]:.1f})')
    for key in ('centroid_distance_to_source', 'final_crosswind_error', 'modes'):
        if key in summary:
            print(f'  {key}: {summary[key]}')
    print(f'  bag: {run_dir / "bag"}')
    lost = {f"robot_{entry['robot']}" for entry in monitor.lost}
    bad = {k: v for k, v in codes.items()
           if v not in (0, None, -2, 130, -signal.SIGINT) and k not in lost}
    if bad and code == EXIT_OK:
        print(f'plume-launch: children exited with errors: {bad}', file=sys.stderr)
    return code


def json_default(value):
    """JSON encoder fallback of the summaries: NaN/inf as null, arrays as lists, else str."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, 'tolist'):
        return value.tolist()
    return str(value)


if __name__ == '__main__':
    sys.exit(main())

"""Headless follower missions: two lawnmower leaders and the range-based follower, no DDS.

``run_mission(mission, seed)`` builds a :class:`plume_sim.core.world.World` (scenario
``lagoon``: still water, 330 m x 180 m), two leaders running :class:`~range_follower.leader.
LeaderCore` and a follower running :class:`~range_follower.core.follower.FollowerCore`, steps
them with :class:`plume_sim.core.headless.HeadlessRunner` and returns metrics and, on request,
the time series for the plots.

Scenarios (``mission['scenario']``):

``simplified`` (12.1)
    Unicycle kinematics (11.3-11.4) for all vehicles, continuous noiseless ranges taken from
    the poses every control step, heading estimated from range rates (11.37-11.38);
    K_p^s = 1, K_i^s = 0.1, K_p^h = 1.
``full`` (12.2)
    MEDUSA dynamics for all vehicles, acoustic ranging through ``world.acoustic`` (sigma
    0.2 m, 0.5 s transponder latency, alternating requests every 2 s, optional loss and
    multipath outliers), piggybacked headings; K_p^s = 0.2, K_i^s = 0.005, K_p^h = 0.1.
``sideways`` (13.1)
    As ``full`` but the leaders travel in line (B 13 m behind A) and the follower keeps
    station 10 m to their right with the along/cross-track laws (13.1-13.4).

The acoustic exchange is computed here the way the modem driver does it: the range is
``c (t_reply_rx - t_request_tx - latency - air_times) / 2`` from the request's send stamp and
the reply's receive stamp (plume_sim.core.channels docstring).

Metrics are computed from ground truth after ``convergence_time``: delta = z_B - z_A and
epsilon = (z_A + z_B)/2 - d on the true slant ranges. A sample is "in a turn" from the moment
the leaders' centre-path parameter enters a turn until it has left it by ``d_x + turn_margin``
metres (the follower trails by d_x, so it leaves the turn that much later); everything else is
"straight". "In formation" means |epsilon| <= ``formation_eps_tolerance``, |delta| <=
``formation_delta_tolerance`` and the follower on the following side of the leaders.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Dict, List, Optional

import numpy as np
from plume_common.payload import decode_reply, decode_request, PayloadError

from range_follower.core.follower import FollowerCore, FollowerParams
from range_follower.leader import LawnmowerPath, LeaderCore, LeaderParams

KIND_RANGE_REQUEST = 0
KIND_RANGE_REPLY = 1

SCENARIOS = ('simplified', 'full', 'sideways')

FOLLOWER = 'follower'
LEADERS = ('leader_a', 'leader_b')

_SCENARIO_FOLLOWER = {
    'simplified': dict(kp_speed=1.0, ki_speed=0.1, kp_heading=1.0, heading_source='range_rates',
                       continuous_ranges=True, outlier_gate=False, range_sigma=0.01,
                       range_process_noise=1.0, speed_max=1.5),
    'full': dict(kp_speed=0.2, ki_speed=0.005, kp_heading=0.1),
    'sideways': dict(formation='along_cross', kp_speed=0.2, ki_speed=0.005, kp_heading=0.05,
                     ki_heading=0.0005, nominal_speed=0.5, side=-1, desired_cross=-10.0),
}

DEFAULT_MISSION: Dict[str, Any] = {
    'scenario': 'full',
    'duration': 620.0,            # s (the thesis ran 600 s; the path takes ~612 s)
    'time_step': 0.1,             # s, world step
    'control_period': 0.1,        # s, leader and follower control period
    'leader_separation': 13.0,    # m, d
    'leader_speed': 0.5,          # m/s, v_f
    'path': {'start': [300.0, 160.0], 'heading': math.pi, 'leg_length': 60.0, 'legs': 3,
             'turn_radius': 20.0, 'first_turn': 'left'},
    # follower start relative to the leaders' midpoint, in the formation frame (m, rad):
    # 'back' metres behind, 'left' metres to the left, yaw relative to the path heading
    'follower_start': {'back': 6.0, 'left': 2.0, 'yaw': 0.0},
    'loss_rate': 0.0,             # per-reception acoustic loss probability
    'outlier_probability': 0.0,   # per-reception multipath probability
    'outlier_min': 2.0,           # m, extra multipath path length (world default)
    'outlier_max': 20.0,
    'outlier_burst': None,        # {'start': s, 'end': s}: every reception is multipath
    'range_noise_std': 0.2,       # m
    'reply_latency': 0.5,         # s
    'follower': {},               # FollowerParams overrides
    'convergence_time': 150.0,    # s, metrics ignore the start
    'turn_margin': 10.0,          # m, see module docstring
    'formation_eps_tolerance': 3.0,    # m
    'formation_delta_tolerance': 4.0,  # m
    'record': False,              # return time series
    'record_period': 0.5,         # s
}


def _merge(mission: Dict[str, Any]) -> Dict[str, Any]:
    unknown = sorted(set(mission) - set(DEFAULT_MISSION))
    if unknown:
        raise ValueError(f'{unknown[0]}: unknown mission key; known: {sorted(DEFAULT_MISSION)}')
    merged = copy.deepcopy(DEFAULT_MISSION)
    for key, value in mission.items():
        if isinstance(merged.get(key), dict) and isinstance(value, dict):
            merged[key] = {**merged[key], **value}
        else:
            merged[key] = value
    if merged['scenario'] not in SCENARIOS:
        raise ValueError(f"scenario: must be one of {SCENARIOS}, got {merged['scenario']!r}")
    for key in ('duration', 'time_step', 'control_period', 'leader_separation', 'leader_speed',
                'record_period'):
        if not isinstance(merged[key], (int, float)) or not merged[key] > 0:
            raise ValueError(f'{key}: must be a number > 0, got {merged[key]!r}')
    for key in ('loss_rate', 'outlier_probability'):
        if not 0.0 <= merged[key] <= 1.0:
            raise ValueError(f'{key}: must be in [0, 1], got {merged[key]!r}')
    burst = merged['outlier_burst']
    if burst is not None and (not isinstance(burst, dict) or set(burst) != {'start', 'end'}
                              or not burst['end'] > burst['start']):
        raise ValueError("outlier_burst: must be None or {'start': t0, 'end': t1 > t0}")
    return merged


class _Mission:
    """Components stepped by the headless runner (one object, one period)."""

    def __init__(self, cfg: Dict[str, Any], world: Any, path: LawnmowerPath,
                 leaders: List[LeaderCore], follower: FollowerCore) -> None:
        self.cfg = cfg
        self.period = cfg['control_period']
        self.world = world
        self.path = path
        self.leaders = leaders
        self.follower = follower
        self.continuous = follower.params.continuous_ranges
        self.request_sent: Dict[str, float] = {}
        self.samples: List[Dict[str, float]] = []
        self.events: List[Dict[str, Any]] = []
        self.relayed_odour: Dict[str, float] = {}
        self._next_record = 0.0
        self._burst_saved: Optional[float] = None

    # ---------------------------------------------------------------- helpers
    def _apply_burst(self, t: float) -> None:
        burst = self.cfg['outlier_burst']
        if burst is None:
            return
        params = self.world.acoustic.params
        inside = burst['start'] <= t < burst['end']
        if inside and self._burst_saved is None:
            self._burst_saved = params.outlier_probability
            params.outlier_probability = 1.0
        elif not inside and self._burst_saved is not None:
            params.outlier_probability = self._burst_saved
            self._burst_saved = None

    def _true_ranges(self) -> List[float]:
        x = self.world.pose(FOLLOWER)[:3]
        return [float(np.linalg.norm(self.world.pose(name)[:3] - x)) for name in LEADERS]

    def _acoustic(self, t: float) -> None:
        world = self.world
        acoustic = world.acoustic
        request = self.follower.poll_request(t)
        if request is not None:
            leader, block = request
            acoustic.send({'source_id': FOLLOWER, 'destination_id': leader,
                           'kind': KIND_RANGE_REQUEST, 'payload': block}, t)
            self.request_sent[leader] = t
            self.events.append({'t': t, 'event': 'request', 'leader': leader})
        for frame in acoustic.deliver(t):
            receiver = frame['receiver_id']
            if receiver in LEADERS and frame['kind'] == KIND_RANGE_REQUEST:
                try:   # both leaders listen to every request (24.1)
                    decoded = decode_request(frame['payload'])
                except PayloadError:
                    continue
                if decoded.max_filtered_odour is not None:
                    self.relayed_odour[receiver] = decoded.max_filtered_odour
            elif (receiver == FOLLOWER and frame['kind'] == KIND_RANGE_REPLY
                  and frame['source_id'] in self.request_sent):
                leader = frame['source_id']
                sent = self.request_sent.pop(leader)
                p = acoustic.params
                air = acoustic.duration(b'\0' * 4) + acoustic.duration(frame['payload'])
                measured = p.sound_speed * (frame['receive_stamp'] - sent - p.reply_latency
                                            - air) / 2.0
                decision = self.follower.on_range(leader, measured, t,
                                                  payload=frame['payload'])
                try:
                    heading = decode_reply(frame['payload']).heading
                except PayloadError:
                    heading = math.nan
                self.events.append({'t': t, 'event': 'range', 'leader': leader,
                                    'range': measured, 'decision': decision.value,
                                    'heading': heading})

    # ---------------------------------------------------------------- step
    def step(self, t: float, world: Any) -> None:
        """Run leaders, ranging and the follower at time ``t`` (s)."""
        self._apply_burst(t)
        states = [leader.coordination_state for leader in self.leaders]
        for i, (name, leader) in enumerate(zip(LEADERS, self.leaders)):
            pose = world.pose(name)
            speed, heading = leader.step(pose[:2], states[1 - i])
            world.command_reference(name, speed, heading, 0.0)
            if not self.continuous:
                # the reply carries the compass heading (11.2.3)
                world.acoustic.arm_reply(name, leader.reply_payload(float(pose[3])))
        own = world.pose(FOLLOWER)
        if self.continuous:
            # (12.1) continuous, instant, noiseless ranges; heading from range rates
            for name, z in zip(LEADERS, self._true_ranges()):
                self.follower.on_range(name, z, t)
        else:
            self._acoustic(t)
        own_speed = float(world.body_velocity(FOLLOWER)[0])
        command = self.follower.step(t, own_heading=float(own[3]), own_speed=own_speed)
        world.command_reference(FOLLOWER, command.speed, command.heading, command.depth)
        self._record(t, command)

    def _record(self, t: float, command: Any) -> None:
        if t + 1e-9 < self._next_record:
            return
        self._next_record += self.cfg['record_period']
        world = self.world
        z_a, z_b = self._true_ranges()
        pa, pb, pf = (world.pose(n) for n in (*LEADERS, FOLLOWER))
        status = self.follower.status()
        s_mean = 0.5 * sum(leader.coordination_state for leader in self.leaders)
        sample = {
            't': t, 'z_a': z_a, 'z_b': z_b,
            'x_a': pa[0], 'y_a': pa[1], 'yaw_a': pa[3], 'x_b': pb[0], 'y_b': pb[1],
            'yaw_b': pb[3], 'x_f': pf[0], 'y_f': pf[1], 'yaw_f': pf[3],
            'speed_f': float(world.body_velocity(FOLLOWER)[0]), 's': s_mean,
            'range_a_hat': status['range_a'], 'range_b_hat': status['range_b'],
            'formation_heading_hat': status['formation_heading'],
            'commanded_speed': command.speed, 'commanded_heading': command.heading,
            'eps_hat': status['common_mode_error'], 'delta_hat':
            status['differential_mode_error'],
        }
        sample.update(_true_errors(self.cfg, self.follower.params, pa, pb, pf, z_a, z_b))
        self.samples.append(sample)


def _true_errors(cfg: Dict[str, Any], params: FollowerParams, pa: np.ndarray,
                 pb: np.ndarray, pf: np.ndarray, z_a: float, z_b: float) -> Dict[str, float]:
    """Ground-truth errors of the follower and whether it is on the following side."""
    if params.formation == 'along_cross':
        forward = (pa[:2] - pb[:2]) / max(np.linalg.norm(pa[:2] - pb[:2]), 1e-9)
        left = np.array([-forward[1], forward[0]])
        rel = pf[:2] - pa[:2]
        along, cross = float(rel @ forward), float(rel @ left)
        return {'eps': -(along - params.desired_along), 'delta': -(cross - params.desired_cross),
                'following': float(cross * params.side > 0.0)}
    baseline = pb[:2] - pa[:2]                   # A (right) -> B (left)
    forward = np.array([baseline[1], -baseline[0]])   # baseline rotated -90 deg
    following = float((pf[:2] - 0.5 * (pa[:2] + pb[:2])) @ forward < 0.0)
    return {'eps': 0.5 * (z_a + z_b) - params.desired_range, 'delta': z_b - z_a,
            'following': following}


def _metrics(cfg: Dict[str, Any], path: LawnmowerPath, follower: FollowerCore,
             samples: List[Dict[str, float]]) -> Dict[str, Any]:
    t = np.array([s['t'] for s in samples])
    eps = np.array([s['eps'] for s in samples])
    delta = np.array([s['delta'] for s in samples])
    following = np.array([s['following'] for s in samples]) > 0.5
    s_path = np.array([s['s'] for s in samples])
    trail = follower.params.upflow_offset + cfg['turn_margin']
    turns = [(seg.s0, seg.s0 + seg.length) for seg in path.segments if seg.curvature != 0.0]
    in_turn = np.zeros(len(t), dtype=bool)
    for s0, s1 in turns:
        in_turn |= (s_path >= s0) & (s_path <= s1 + trail)
    after = t >= cfg['convergence_time']
    straight = after & ~in_turn
    turn = after & in_turn
    in_formation = (after & following & (np.abs(eps) <= cfg['formation_eps_tolerance'])
                    & (np.abs(delta) <= cfg['formation_delta_tolerance']))
    status = follower.status()
    sched = follower.scheduler
    requests = sched.sequence
    return {
        'delta_straight_p95_m': float(np.percentile(np.abs(delta[straight]), 95))
        if straight.any() else math.nan,
        'delta_turn_max_m': float(np.max(np.abs(delta[turn]))) if turn.any() else math.nan,
        'eps_mean_m': float(np.mean(eps[after])) if after.any() else math.nan,
        'eps_sd_m': float(np.std(eps[after])) if after.any() else math.nan,
        'in_formation_fraction': float(np.sum(in_formation) / max(np.sum(after), 1)),
        'following_throughout': bool(np.all(following[t >= min(60.0, t[-1])])),
        'requests': requests,
        'replies_missing': status['replies_missing'],
        'exchange_loss_fraction': status['replies_missing'] / requests if requests else 0.0,
        'ranges_received': status['ranges_received'],
        'outliers_rejected': status['outliers_rejected'],
    }


def build_world(cfg: Dict[str, Any], seed: int) -> Any:
    """Return the World of a merged mission config, vehicles at their start poses."""
    from plume_sim.core.scenarios import build
    from plume_sim.core.world import World
    world_cfg = build('lagoon', time_step=cfg['time_step'], acoustic={
        'loss_probability': cfg['loss_rate'],
        'outlier_probability': cfg['outlier_probability'],
        'outlier_min': cfg['outlier_min'], 'outlier_max': cfg['outlier_max'],
        'range_noise_std': cfg['range_noise_std'], 'reply_latency': cfg['reply_latency']})
    return World.from_config(world_cfg, [], seed)


def run_mission(mission: Dict[str, Any], seed: int = 0) -> Dict[str, Any]:
    """Run one follower mission headless and return its metrics.

    Parameters
    ----------
    mission : dict
        Keys of :data:`DEFAULT_MISSION` (unknown keys raise ValueError naming them).
    seed : int
        World seed (acoustic noise, loss and outlier streams).

    Returns
    -------
    dict
        The metrics (see the module docstring), ``'mission'`` (merged config) and, with
        ``record``, ``'samples'`` (list of dicts at ``record_period``) and ``'events'``.
    """
    from plume_sim.core.headless import HeadlessRunner
    cfg = _merge(mission)
    scenario = cfg['scenario']
    d = cfg['leader_separation']
    follower_overrides = {**_SCENARIO_FOLLOWER[scenario], 'leader_separation': d,
                          'desired_range': d, 'leader_ids': LEADERS, **cfg['follower']}
    follower = FollowerCore(FollowerParams.from_dict(follower_overrides))
    path = LawnmowerPath(**cfg['path'])
    platform = 'unicycle' if scenario == 'simplified' else 'medusa'
    if scenario == 'sideways':
        offsets = [(0.0, 0.0), (0.0, -d)]            # in line: B d metres behind A
    else:
        offsets = [(-0.5 * d, 0.0), (0.5 * d, 0.0)]  # side by side: A right, B left
    leaders = [LeaderCore(path, LeaderParams(lateral_offset=o, along_offset=a,
                                             speed=cfg['leader_speed'], address=i))
               for i, (o, a) in enumerate(offsets)]
    world = build_world(cfg, seed)
    medusa_options = {'drift_with_current': False} if platform == 'medusa' else {}
    for name, leader in zip(LEADERS, leaders):
        x, y, yaw = leader.start_pose()
        world.add_vehicle(name, platform, (x, y, 0.0, yaw), options=medusa_options)
    start = cfg['follower_start']
    centre, psi, _ = path.pose(0.0)
    forward = np.array([math.cos(psi), math.sin(psi)])
    left = np.array([-forward[1], forward[0]])
    reference = centre + (offsets[1][1] * 0.5 * forward if scenario == 'sideways' else 0.0)
    fx, fy = reference - start['back'] * forward + start['left'] * left
    world.add_vehicle(FOLLOWER, platform, (fx, fy, 0.0, psi + start['yaw']),
                      options=medusa_options)
    mission_component = _Mission(cfg, world, path, leaders, follower)
    runner = HeadlessRunner(world)
    runner.add(mission_component)
    runner.run(cfg['duration'])
    result = _metrics(cfg, path, follower, mission_component.samples)
    result['mission'] = cfg
    result['seed'] = seed
    if cfg['record']:
        result['samples'] = mission_component.samples
        result['events'] = mission_component.events
        result['path'] = path
    return result

"""Part V headless mission: two tracer leaders and this follower on the freshwater plume (25).

The leaders run :class:`formation_control.core.TracerCore` in its marine leader mode (24.2,
parameters ``config/params/tracer_marine.yaml``, formation ``marine_triangle``: vehicle 1 is
the AUV ``auv``, leader_a at -d/2 and leader_b at +d/2 cross-flow, d = 10 m). They get their
own GPS position and compass heading, their salinity through the 25.1 half-normal probe model,
each other's share over the radio, and the follower's max-filtered freshness from the ranging
requests they overhear (24.1). Each leader arms its transponder reply with its heading and its
current s_cw (26.1) in the 4-byte payload.

S_max (24.1) is set to the ambient 35 ppt rather than the thesis's generic 50 ppt: with 50,
every vehicle reads a freshness of ~15 outside the plume, and (24.8)
ds_cw/dt = k_cw((c_l + c_r) - c_c) then grows s_cw at ~0.75 /s to the (24.16) bound before the
plume is reached, which puts the leaders 2d apart and the follower's desired range out of
reach (measured: eps ~ 35 m). The same S_max is used for the follower's relayed odour.

The follower is the Part III controller unchanged (24.3), gains of 12.2, at depth D = 0.5 m
(the thesis's AUV profile), desired range d = 10 m; the leaders clip s_cw to (24.16).
All three vehicles use the MEDUSA model; the current (5 cm/s towards -x, so up-flow is +x,
``current_direction`` = 0) drifts them.

``run_mission(mission, seed)`` returns the trajectories and: whether the follower stayed
behind the leaders' baseline at every sample (``following_fraction``), epsilon/delta
statistics, the final distance of the leaders' midpoint to the source, and the time at which
the formation got within ``arrival_radius`` of the source.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Dict, List

import numpy as np
from plume_common.payload import decode_request, encode_reply, PayloadError
from plume_common.seeding import stream

from range_follower.core.follower import FollowerCore, FollowerParams

LEADERS = ('leader_a', 'leader_b')
FOLLOWER = 'auv'
KIND_RANGE_REQUEST = 0
KIND_RANGE_REPLY = 1

DEFAULT_MISSION: Dict[str, Any] = {
    'duration': 500.0,          # s
    'time_step': 0.1,           # s
    'leader_period': 0.5,       # s, tracer control period (tracer_marine.yaml)
    'follower_period': 0.1,     # s
    'start_x': 12.0,            # m, leaders' midpoint (the hose is at x = 100 m)
    'start_offset': 0.0,        # m, cross-flow offset of the start from the plume axis
    'follower_back': 8.66,      # m, follower start behind the leaders' midpoint
    'follower_depth': 0.5,      # m, D
    'base_distance': 10.0,      # m, d
    'salinity_sigma': 0.1,      # ppt, half-normal probe noise (25.1)
    'salinity_bound': 35.0,     # ppt, S_max of (24.1) for leaders and follower, see below
    'loss_rate': 0.0,           # acoustic per-reception loss
    'arrival_radius': 5.0,      # m, leaders' midpoint to source
    'tracer_overrides': {},     # TracerParams overrides
    'follower': {},             # FollowerParams overrides
    'record_period': 1.0,       # s
}


def _merge(mission: Dict[str, Any]) -> Dict[str, Any]:
    unknown = sorted(set(mission) - set(DEFAULT_MISSION))
    if unknown:
        raise ValueError(f'{unknown[0]}: unknown Part V mission key')
    cfg = copy.deepcopy(DEFAULT_MISSION)
    cfg.update(copy.deepcopy(mission))
    return cfg


def run_mission(mission: Dict[str, Any], seed: int = 0) -> Dict[str, Any]:
    """Run one Part V mission headless (see the module docstring).

    Parameters
    ----------
    mission : dict
        Keys of :data:`DEFAULT_MISSION`.
    seed : int
        World and sensor seed.

    Returns
    -------
    dict
        Metrics, ``samples`` (list of dicts) and ``source`` (m).
    """
    from formation_control.config import load_formation, load_params
    from formation_control.core import TracerCore
    from plume_sim.core.headless import HeadlessRunner
    from plume_sim.core.scenarios import build
    from plume_sim.core.world import World
    from sensor_drivers.core.sim_models import SalinityProbeModel

    cfg = _merge(mission)
    d, depth = cfg['base_distance'], cfg['follower_depth']
    world_cfg = build('freshwater_plume', time_step=cfg['time_step'], acoustic={
        'loss_probability': cfg['loss_rate'], 'outlier_probability': 0.0})
    world = World.from_config(world_cfg, [], seed)
    source = world.source_position
    y0 = float(source[1]) + cfg['start_offset']
    x0 = cfg['start_x']
    # leader_a at -d/2 cross-flow (right of the up-flow direction +x), leader_b at +d/2
    world.add_vehicle('leader_a', 'medusa', (x0, y0 - d / 2, 0.0, 0.0))
    world.add_vehicle('leader_b', 'medusa', (x0, y0 + d / 2, 0.0, 0.0))
    world.add_vehicle(FOLLOWER, 'medusa', (x0 - cfg['follower_back'], y0, -depth, 0.0))
    formation = load_formation('marine_triangle')
    overrides = {'base_distance': d, 'follower_depth': depth, 'current_direction': 0.0,
                 'salinity_bound': cfg['salinity_bound'],
                 'control_period': cfg['leader_period'], **cfg['tracer_overrides']}
    params, _ = load_params('tracer_marine', overrides=overrides)
    tracers = {name: TracerCore(copy.deepcopy(params), name, formation) for name in LEADERS}
    probes = {name: SalinityProbeModel(stream(seed, f'probe_{name}'),
                                       sigma=cfg['salinity_sigma'])
              for name in (*LEADERS, FOLLOWER)}
    follower = FollowerCore(FollowerParams.from_dict({
        'leader_ids': LEADERS, 'leader_separation': d, 'desired_range': d, 'depth': depth,
        **cfg['follower']}))

    samples: List[Dict[str, float]] = []
    state = {'shares': {}, 'request_sent': {}, 'next_record': 0.0, 'arrived': math.nan}

    class Leaders:
        period = cfg['leader_period']

        def step(self, t: float, w: Any) -> None:
            for name, tracer in tracers.items():
                pose = w.pose(name)
                tracer.add_pose(pose[:2], float(pose[3]))
                salinity, _ = probes[name].sample(float(w.salinity(pose[None, :3])[0]), t)
                tracer.add_salinity(salinity, t)
                for other, share in state['shares'].items():
                    if other != name:
                        tracer.add_share(share, t)
            outputs = {name: tracer.step(t) for name, tracer in tracers.items()}
            for name, out in outputs.items():
                share = dict(out.share)
                share['robot_id'] = name
                state['shares'][name] = share
                w.command_reference(name, float(out.speed), float(out.heading), 0.0)
                heading = float(w.pose(name)[3])
                s_cw = min(max(tracers[name].crosswind_scale, 0.0), 4.0)
                w.acoustic.arm_reply(name, encode_reply(LEADERS.index(name), heading, s_cw))

    class Follower:
        period = cfg['follower_period']

        def step(self, t: float, w: Any) -> None:
            pose = w.pose(FOLLOWER)
            salinity, _ = probes[FOLLOWER].sample(float(w.salinity(pose[None, :3])[0]), t)
            follower.on_odour(params.salinity_bound - salinity, t)     # (24.1)
            request = follower.poll_request(t)
            if request is not None:
                w.acoustic.send({'source_id': FOLLOWER, 'destination_id': request[0],
                                 'kind': KIND_RANGE_REQUEST, 'payload': request[1]}, t)
                state['request_sent'][request[0]] = t
            for frame in w.acoustic.deliver(t):
                receiver = frame['receiver_id']
                if receiver in LEADERS and frame['kind'] == KIND_RANGE_REQUEST:
                    try:      # both leaders listen to every request (24.1)
                        relayed = decode_request(frame['payload']).max_filtered_odour
                    except PayloadError:
                        continue
                    if relayed is not None:
                        tracers[receiver].add_follower_odour(relayed, t)
                elif (receiver == FOLLOWER and frame['kind'] == KIND_RANGE_REPLY
                      and frame['source_id'] in state['request_sent']):
                    sent = state['request_sent'].pop(frame['source_id'])
                    p = w.acoustic.params
                    air = w.acoustic.duration(b'\0' * 4) + w.acoustic.duration(frame['payload'])
                    measured = p.sound_speed * (frame['receive_stamp'] - sent - p.reply_latency
                                                - air) / 2.0
                    follower.on_range(frame['source_id'], measured, t, payload=frame['payload'])
            command = follower.step(t, own_heading=float(pose[3]),
                                    own_speed=float(w.body_velocity(FOLLOWER)[0]))
            w.command_reference(FOLLOWER, command.speed, command.heading, command.depth)
            self._record(t, w)

        def _record(self, t: float, w: Any) -> None:
            if t + 1e-9 < state['next_record']:
                return
            state['next_record'] += cfg['record_period']
            pa, pb, pf = (w.pose(n) for n in (*LEADERS, FOLLOWER))
            z_a = float(np.linalg.norm(pa[:3] - pf[:3]))
            z_b = float(np.linalg.norm(pb[:3] - pf[:3]))
            mid = 0.5 * (pa[:2] + pb[:2])
            baseline = pb[:2] - pa[:2]
            forward = np.array([baseline[1], -baseline[0]])
            status = follower.status()
            if not math.isfinite(status['desired_range']):
                status['desired_range'] = d
            sample = {'t': t, 'x_a': pa[0], 'y_a': pa[1], 'x_b': pb[0], 'y_b': pb[1],
                      'x_f': pf[0], 'y_f': pf[1], 'depth_f': -pf[2], 'z_a': z_a, 'z_b': z_b,
                      'eps': 0.5 * (z_a + z_b) - status['desired_range'],
                      'delta': z_b - z_a,
                      'following': float((pf[:2] - mid) @ forward < 0.0),
                      'crosswind_scale': tracers['leader_a'].crosswind_scale,
                      'odour_f': status['max_filtered_odour'],
                      'odour_a': tracers['leader_a'].max_filter.value(t),
                      'odour_b': tracers['leader_b'].max_filter.value(t),
                      'source_distance': float(np.linalg.norm(mid - source[:2]))}
            samples.append(sample)
            if math.isnan(state['arrived']) and sample['source_distance'] < cfg['arrival_radius']:
                state['arrived'] = t

    runner = HeadlessRunner(world)
    runner.add(Leaders())
    runner.add(Follower())
    runner.run(cfg['duration'], stop=lambda w: not math.isnan(state['arrived']))
    following = np.array([s['following'] for s in samples]) > 0.5
    eps = np.array([s['eps'] for s in samples])
    delta = np.array([s['delta'] for s in samples])
    settled = np.array([s['t'] for s in samples]) >= 60.0
    status = follower.status()
    xs = np.linspace(world.arena[0][0], world.arena[1][0], 109)
    ys = np.linspace(world.arena[0][1], world.arena[1][1], 41)
    grid = np.array([[x, y, 0.0] for y in ys for x in xs])
    field = world.salinity(grid).reshape(len(ys), len(xs))
    return {
        'field': {'x': xs.tolist(), 'y': ys.tolist(), 'salinity': field.tolist()},
        'start_offset': cfg['start_offset'],
        'following_fraction': float(np.mean(following)),
        'arrival_time': state['arrived'],
        'final_source_distance': samples[-1]['source_distance'],
        'eps_mean_m': float(np.mean(eps[settled])) if settled.any() else math.nan,
        'eps_sd_m': float(np.std(eps[settled])) if settled.any() else math.nan,
        'delta_abs_p95_m': float(np.percentile(np.abs(delta[settled]), 95))
        if settled.any() else math.nan,
        'replies_missing': status['replies_missing'],
        'ranges_received': status['ranges_received'],
        'samples': samples,
        'source': source.tolist(),
        'seed': seed,
    }

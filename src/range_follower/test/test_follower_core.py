"""FollowerCore (ch. 11, 24.3, 26), scale/depth (26.1-26.2, 24.16) and along/cross-track (13)."""

import math

import numpy as np
import pytest
from plume_common import payload as pl

from range_follower.core.along_cross import (AlongCrossTrackController, along_cross_errors,
                                             trilaterate_inline)
from range_follower.core.filters import GateDecision
from range_follower.core.follower import FollowerCore, FollowerParams
from range_follower.core.scale import (crosswind_scale_bound, default_upflow_offset,
                                       desired_range)


def _core(**overrides):
    return FollowerCore(FollowerParams(**overrides))


# ------------------------------------------------------------------ parameters
@pytest.mark.parametrize('overrides, field', [
    (dict(kp_speed=0.0), 'kp_speed'),
    (dict(ki_speed=-1.0), 'ki_speed'),
    (dict(formation='square'), 'formation'),
    (dict(heading_source='gps'), 'heading_source'),
    (dict(ranging_policy='random'), 'ranging_policy'),
    (dict(leader_ids=('a', 'a')), 'leader_ids'),
    (dict(speed_min=2.0, speed_max=1.0), 'speed_min'),
    (dict(gamma_limit=2.0), 'gamma_limit'),
    (dict(side=0), 'side'),
    (dict(depth=20.0), 'depth'),            # deeper than the 13 m formation allows
    (dict(reply_timeout=5.0), 'reply_timeout'),
    (dict(range_sigma='0.2'), 'range_sigma'),
])
def test_bad_parameter_names_the_field(overrides, field):
    with pytest.raises(ValueError, match=field):
        FollowerParams(**overrides)


def test_from_dict_rejects_unknown_keys():
    with pytest.raises(ValueError, match='kp_sped'):
        FollowerParams.from_dict({'kp_sped': 1.0})
    assert FollowerParams.from_dict({'kp_speed': 1.0}).kp_speed == 1.0


# ------------------------------------------------------------------ control by hand
def test_not_ready_holds_heading_and_stops():
    core = _core()
    command = core.step(0.0, own_heading=1.0)
    assert (command.speed, command.heading, command.ready) == (0.0, 1.0, False)
    core.on_range('leader_a', 13.0, 0.0, heading=0.0)
    assert not core.step(0.1, own_heading=1.0).ready       # leader B still unknown


def test_step_by_hand():
    core = _core(kp_speed=0.2, ki_speed=0.005, kp_heading=0.1)
    core.on_range('leader_a', 13.0, 0.0, payload=pl.encode_reply(0, 0.5))
    core.on_range('leader_b', 15.0, 0.0, payload=pl.encode_reply(1, 0.5))
    command = core.step(0.0)
    # epsilon = 14 - 13 = 1, delta = 15 - 13 = 2; xi = 0 on the first step
    assert command.ready
    assert command.speed == pytest.approx(0.2 * 1.0)
    psi_f = pl.decode_heading(pl.encode_heading(0.5))
    assert command.heading == pytest.approx(psi_f + 0.5 * math.pi * 0.2, abs=1e-6)
    command = core.step(1.0)                               # filters hold (zero rate)
    assert command.speed == pytest.approx(0.2 + 0.005 * 1.0, abs=1e-6)
    status = core.status()
    assert status['common_mode_error'] == pytest.approx(1.0, abs=1e-6)
    assert status['differential_mode_error'] == pytest.approx(2.0, abs=1e-6)
    assert status['ranges_received'] == 2


def test_corrupted_payload_keeps_the_range_but_not_the_heading():
    core = _core()
    block = bytearray(pl.encode_reply(0, 1.0))
    block[1] ^= 0x10
    decision = core.on_range('leader_a', 13.0, 0.0, payload=bytes(block))
    assert decision is GateDecision.INITIALISED
    assert not core.heading_filter.initialised


def test_gate_rejection_is_counted_and_not_filtered():
    core = _core(relative_speed_bound=1.0)
    core.on_range(0, 13.0, 0.0, heading=0.0)
    assert core.on_range(0, 60.0, 2.0, heading=0.0) is GateDecision.DISCARDED
    assert core.on_range(0, -1.0, 3.0) is GateDecision.DISCARDED   # non-physical
    assert core.outliers_rejected == 2
    assert core.range_filters[0].estimate()[0] == pytest.approx(13.0)


def test_unknown_leader_raises():
    with pytest.raises(ValueError, match='leader'):
        _core().on_range('leader_c', 13.0, 0.0)


def test_requests_carry_the_max_filtered_odour_and_alternate():
    core = _core()
    core.on_odour(2.0, 0.0)
    core.on_odour(5.0, 0.5)
    leader, block = core.poll_request(1.0)
    decoded = pl.decode_request(block)
    assert leader == 'leader_a' and decoded.leader_address == 0
    assert decoded.max_filtered_odour == pytest.approx(5.0)
    assert decoded.depth is None                       # surface follower
    assert core.poll_request(3.0)[0] == 'leader_b'
    core.on_odour(1.0, 6.0)                            # 5.0 left the 4 s window
    decoded = pl.decode_request(core.poll_request(7.0)[1])
    assert decoded.max_filtered_odour == pytest.approx(1.0)
    assert core.status()['replies_missing'] == 2       # nobody answered


def test_requests_carry_no_odour_before_the_first_sample_or_after_the_window():
    core = _core()
    assert pl.decode_request(core.poll_request(1.0)[1]).max_filtered_odour is None
    assert math.isnan(core.status()['max_filtered_odour'])
    core.on_odour(3.0, 2.0)
    assert pl.decode_request(core.poll_request(3.0)[1]).max_filtered_odour == 3.0
    # the sample of t = 2 leaves the 4 s window at t = 6: no odour, not a relayed 0
    assert pl.decode_request(core.poll_request(7.0)[1]).max_filtered_odour is None


# ------------------------------------------------------------------ 26.1, 26.2, 24.16
def test_scale_formulas_by_hand():
    assert default_upflow_offset(13.0) == pytest.approx(13.0 * math.sqrt(3) / 2)
    # d_x = 10, d = 12, s_cw = 1.5, D = 2, s_v = 2: sqrt(100 + 81 + 16) = sqrt(197)
    assert desired_range(10.0, 12.0, 1.5, 2.0, 2.0) == pytest.approx(math.sqrt(197.0))
    assert desired_range(10.0, 12.0, 1.5, 2.0) == pytest.approx(math.sqrt(185.0))
    assert crosswind_scale_bound(13.0, 0.0) == pytest.approx(2.0)
    assert crosswind_scale_bound(10.0, 6.0) == pytest.approx(1.6)
    assert crosswind_scale_bound(5.0, 6.0) == 0.0


def test_scale_adjustment_and_variable_depth_from_the_reply():
    core = _core(depth=2.0, scale_adjustment=True, variable_depth=True)
    d_x = math.sqrt(0.75 * 13.0 ** 2 - 4.0)
    assert core.current_desired_range() == pytest.approx(13.0)    # s_cw = s_v = 1
    block = pl.encode_reply(0, 0.0, crosswind_scale=1.5, vertical_scale=2.0)
    core.on_range('leader_a', 13.0, 0.0, payload=block)
    s_cw, s_v = core.crosswind_scale, core.vertical_scale
    assert core.current_desired_range() == pytest.approx(
        math.sqrt(d_x ** 2 + (s_cw * 6.5) ** 2 + (s_v * 2.0) ** 2))
    assert core.depth_reference() == pytest.approx(2.0 * s_v)
    core.on_range('leader_b', 13.0, 0.0, heading=0.0)
    assert core.step(0.0).depth == pytest.approx(2.0 * s_v)


def test_bound_24_16_flagged_without_scale_adjustment():
    core = _core(depth=5.0)
    bound = crosswind_scale_bound(13.0, 5.0)
    core.on_range(0, 13.0, 0.0, crosswind_scale=bound - 0.05)
    assert not core.status()['crosswind_scale_bound_violated']
    core.on_range(0, 13.0, 2.0, crosswind_scale=bound + 0.05)
    assert core.status()['crosswind_scale_bound_violated']


# ------------------------------------------------------------------ 13.1-13.4
def test_trilateration_by_hand():
    # A at (0, 0), B at (-8, 0); follower at (-4, -3): z_A = z_B = 5
    along, cross = trilaterate_inline(5.0, 5.0, 8.0, side=-1)
    assert (along, cross) == pytest.approx((-4.0, -3.0))
    # follower at (0, -6): z_A = 6, z_B = 10
    assert trilaterate_inline(6.0, 10.0, 8.0, side=-1) == pytest.approx((0.0, -6.0))


def test_along_cross_errors_and_law_signs():
    # follower 3 m behind and 2 m right of p_d = (-4, -10)
    along, cross = -7.0, -12.0
    z_a, z_b = math.hypot(along, cross), math.hypot(along + 8.0, cross)
    p_eps, p_delta = along_cross_errors(z_a, z_b, 8.0, -1, -4.0, -10.0)
    assert (p_eps, p_delta) == pytest.approx((3.0, 2.0))
    law = AlongCrossTrackController(0.2, 0.0, 0.1, 0.0, nominal_speed=0.5,
                                    speed_max=2.0, heading_correction_limit=0.5)
    speed, heading = law.step(p_eps, p_delta, formation_heading=1.0, dt=0.1)
    assert speed == pytest.approx(0.5 + 0.6)                # (13.3): behind -> faster
    assert heading == pytest.approx(1.0 + 0.2)              # (13.4): right -> turn left
    speed, heading = law.step(-20.0, -20.0, formation_heading=1.0, dt=0.1)
    assert speed == 0.0 and heading == pytest.approx(0.5)   # both saturated


# ------------------------------------------------------------------ closed loop
def _simulate(params, duration, rng=None, sparse=False, dt=0.1, start=(-8.0, 3.0)):
    """Leaders on a straight line along +x at 0.5 m/s, unicycle follower (11.3-11.4)."""
    core = FollowerCore(params)
    d = params.leader_separation
    leaders = np.array([[0.0, -d / 2], [0.0, d / 2]])          # A right (-y), B left
    follower = np.array(start, dtype=float)
    psi, v = 0.0, 0.0
    errors = []
    t = 0.0
    pending = []
    while t < duration:
        ranges = np.linalg.norm(leaders - follower, axis=1)
        if sparse:
            request = core.poll_request(t)
            if request is not None:
                index = params.leader_ids.index(request[0])
                pending.append((t + 0.5, index, ranges[index] + rng.normal(0, 0.2)))
            for item in [p for p in pending if p[0] <= t + 1e-9]:
                core.on_range(item[1], item[2], t, payload=pl.encode_reply(item[1], 0.0))
                pending.remove(item)
        else:
            for i in range(2):
                core.on_range(i, float(ranges[i]), t)
        command = core.step(t, own_heading=psi, own_speed=v)
        v, psi = command.speed, command.heading
        follower += v * np.array([math.cos(psi), math.sin(psi)]) * dt
        leaders[:, 0] += 0.5 * dt
        errors.append((t, ranges.mean() - d, ranges[1] - ranges[0]))
        t += dt
    return np.array(errors), core


def test_continuous_ranges_and_range_rate_heading_converge():
    """Simplified case (11.1, 11.37-11.38): epsilon and delta go to zero."""
    params = FollowerParams(kp_speed=1.0, ki_speed=0.1, kp_heading=1.0,
                            heading_source='range_rates', continuous_ranges=True,
                            estimator='thesis',
                            outlier_gate=False, range_sigma=0.01, range_process_noise=1.0,
                            speed_max=1.5)
    errors, core = _simulate(params, 150.0)
    late = errors[errors[:, 0] > 100.0]
    assert np.max(np.abs(late[:, 1])) < 0.05
    assert np.max(np.abs(late[:, 2])) < 0.05
    assert core.speed_law.leader_speed_estimate == pytest.approx(0.5, abs=0.02)
    assert core.status()['formation_heading'] == pytest.approx(0.0, abs=0.02)


@pytest.mark.parametrize('estimator, compensation', [('thesis', False), ('thesis', True),
                                                     ('robust', False)])
def test_sparse_noisy_ranges_converge(rng, estimator, compensation):
    """Practical layer (11.2): 2 s alternating ranges, sigma 0.2 m, 0.5 s latency."""
    params = FollowerParams(estimator=estimator, own_motion_compensation=compensation)
    errors, core = _simulate(params, 400.0, rng=rng, sparse=True)
    late = errors[errors[:, 0] > 250.0]
    assert abs(np.mean(late[:, 1])) < 0.3
    assert np.percentile(np.abs(late[:, 2]), 95) < 1.0
    assert core.status()['replies_missing'] == 0

"""Robust range estimator (innovation gate, re-acquisition) and the silent-leader behaviour."""

import math

import numpy as np
import pytest
from plume_common import payload as pl

from range_follower.core.filters import (GateDecision, OutlierGate, RangeKalmanFilter,
                                         RobustRangeEstimator)
from range_follower.core.follower import (FollowerCore, FollowerParams, LINK_BOTH, LINK_NONE,
                                          LINK_ONE)


def _estimator(**kw):
    kf = RangeKalmanFilter(0.2, 0.001, initial_rate_sigma=1.5)      # robust defaults
    return RobustRangeEstimator(kf, OutlierGate(1.5), **kw)


def _settle(est, rng, until=40.0, value=13.0, period=4.0):
    t = 0.0
    while t < until:
        est.offer(value + rng.normal(0.0, 0.2), t)
        t += period
    return t


@pytest.mark.parametrize('overrides, field', [
    (dict(estimator='kalman'), 'estimator'),
    (dict(leader_timeout=1.0), 'leader_timeout'),
    (dict(leader_timeout=-1.0), 'leader_timeout'),
    (dict(reinit_consistent=1), 'reinit_consistent'),
    (dict(innovation_gate_sigmas=0.0), 'innovation_gate_sigmas'),
    (dict(reinit_gap=0.0), 'reinit_gap'),
    (dict(surface_when_lost='yes'), 'surface_when_lost'),
])
def test_bad_link_parameters_name_the_field(overrides, field):
    with pytest.raises(ValueError, match=field):
        FollowerParams(**overrides)


def test_innovation_gate_rejects_a_short_outlier_the_thesis_gate_lets_through(rng):
    """A 3 m multipath outlier 4 s after the last range: inside v_sup dt = 6 m (11.42)."""
    est = _estimator()
    t = _settle(est, rng)
    thesis = OutlierGate(1.5)
    thesis.reset(13.0, t - 4.0)
    assert thesis.test(16.0, t).accepted
    assert est.gate_width(t) < 1.5
    assert est.offer(16.0, t) is GateDecision.DISCARDED
    assert est.kf.estimate(t)[0] == pytest.approx(13.0, abs=0.6)
    assert est.offer(13.1, t + 4.0).accepted             # the next good range is taken


def test_range_is_reacquired_after_a_long_gap(rng):
    """Silent for 60 s, back 5 m further: three consistent ranges re-initialise the filter."""
    est = _estimator(reinit_gap=20.0)
    t = _settle(est, rng) + 60.0
    decisions = [est.offer(18.0 + rng.normal(0.0, 0.1), t + 4.0 * k) for k in range(4)]
    assert decisions[:3] == [GateDecision.DISCARDED] * 3
    assert decisions[3] is GateDecision.REINITIALISED and est.reinitialisations == 1
    assert est.kf.estimate()[0] == pytest.approx(18.0, abs=0.3)
    assert est.offer(18.0, t + 16.0).accepted


def test_a_locked_out_filter_reacquires_a_step_in_range(rng):
    """No gap, but the range stepped by 4 m: the gate rejects, the consistent ranges win."""
    est = _estimator()
    t = _settle(est, rng)
    out = [est.offer(17.0, t + 4.0 * k) for k in range(4)]
    assert out[-1] is GateDecision.REINITIALISED
    assert est.kf.estimate()[0] == pytest.approx(17.0, abs=1e-6)


def test_an_outlier_burst_does_not_reinitialise(rng):
    """30 s of receptions 10-40 m longer (independent): never consistent, the filter holds."""
    for seed in range(20):
        local = np.random.default_rng(seed)
        est = _estimator()
        t = _settle(est, local)
        before = est.kf.estimate(t + 32.0)[0]
        for k in range(8):
            assert not est.offer(13.0 + local.uniform(10.0, 40.0), t + 4.0 * k).accepted
        assert est.reinitialisations == 0
        assert est.kf.estimate(t + 32.0)[0] == pytest.approx(before, abs=1e-9)


# ------------------------------------------------------------------ closed loop
def _simulate(params, duration, seed=0, silent=lambda t, i: False, outliers=0.0, dt=0.1):
    """Leaders along +x at 0.5 m/s, unicycle follower, 2 s alternating ranges, 0.5 s latency.

    ``silent(t, i)`` mutes leader i's replies; ``outliers`` is the probability that a range is
    1-10 m too long. Returns rows (t, x, y, range_a, range_b, delta) and the core.
    """
    rng = np.random.default_rng(seed)
    core = FollowerCore(params)
    d = params.leader_separation
    leaders = np.array([[0.0, -d / 2], [0.0, d / 2]])
    follower = np.array([-d * math.sqrt(3) / 2, 0.0])
    psi, v, t = 0.0, 0.0, 0.0
    pending, rows = [], []
    while t < duration:
        ranges = np.linalg.norm(leaders - follower, axis=1)
        request = core.poll_request(t)
        if request is not None:
            i = params.leader_ids.index(request[0])
            z = ranges[i] + rng.normal(0.0, 0.2)
            if rng.random() < outliers:
                z += rng.uniform(1.0, 10.0)
            if not silent(t, i):
                pending.append((t + 0.5, i, z))
        for item in [p for p in pending if p[0] <= t + 1e-9]:
            core.on_range(item[1], item[2], t, payload=pl.encode_reply(item[1], 0.0))
            pending.remove(item)
        command = core.step(t, own_heading=psi, own_speed=v)
        v, psi = command.speed, command.heading
        follower += v * np.array([math.cos(psi), math.sin(psi)]) * dt
        leaders[:, 0] += 0.5 * dt
        rows.append((t, *follower, *ranges, ranges[1] - ranges[0]))
        t += dt
    return np.array(rows), core


def test_robust_estimator_holds_formation_through_outliers():
    """20 % of ranges 1-10 m long: the robust default keeps |delta| small, the thesis not."""
    late = {}
    for estimator in ('robust', 'thesis'):
        rows, _ = _simulate(FollowerParams(estimator=estimator), 400.0, seed=3, outliers=0.2)
        late[estimator] = np.percentile(np.abs(rows[rows[:, 0] > 150.0, 5]), 95)
    assert late['robust'] < 1.0
    assert late['robust'] < 0.5 * late['thesis']


def test_one_silent_leader_holds_on_the_other_and_recovers():
    """Leader B silent 150-300 s: dead reckoning keeps the offset, then both leaders again."""
    params = FollowerParams()

    def silent(t, i):
        return i == 1 and 150.0 <= t < 300.0

    rows, core = _simulate(params, 450.0, silent=silent)
    window = rows[(rows[:, 0] > 150.0) & (rows[:, 0] < 300.0)]
    # dead reckoning on the leader speed estimate drifts slowly (< 2 m in 110 s here)
    assert np.max(np.abs(window[:, 3] - params.desired_range)) < 3.0
    assert np.max(np.abs(window[:, 5])) < 3.0                          # never diverging
    late = rows[rows[:, 0] > 380.0]
    assert np.percentile(np.abs(late[:, 5]), 95) < 1.0                 # recovered
    assert core.link_state == LINK_BOTH


def test_link_state_follows_the_silences():
    """The state is one_leader while one leader is silent, no_leader when both are."""
    params = FollowerParams(leader_timeout=10.0)
    seen = {}
    for label, silent in (('one', lambda t, i: i == 0 and t >= 100.0),
                          ('none', lambda t, i: t >= 100.0)):
        _, core = _simulate(params, 140.0, silent=silent)
        seen[label] = core.link_state
    assert seen == {'one': LINK_ONE, 'none': LINK_NONE}


def test_both_leaders_silent_stops_and_surfaces():
    """Both silent from 150 s: after leader_timeout the follower stops and stays, surfaced."""
    params = FollowerParams(depth=2.0, surface_when_lost=True)
    rows, core = _simulate(params, 300.0, silent=lambda t, i: t >= 150.0)
    assert core.link_state == LINK_NONE
    command = core.step(300.0, own_heading=0.0, own_speed=0.0)
    assert command.speed == 0.0 and command.depth == 0.0 and command.ready
    stopped = rows[rows[:, 0] > 195.0]                # leader_timeout 40 s
    assert np.ptp(stopped[:, 1]) < 1e-9 and np.ptp(stopped[:, 2]) < 1e-9


def test_thesis_estimator_without_timeout_is_the_thesis_layer():
    """estimator thesis + leader_timeout 0: no compensation, no link states."""
    core = FollowerCore(FollowerParams(estimator='thesis', leader_timeout=0.0))
    assert not core.compensate
    core.on_range(0, 13.0, 0.0, heading=0.0)
    core.on_range(1, 13.0, 0.0, heading=0.0)
    core.step(0.0, own_heading=0.0)
    core.step(1000.0, own_heading=0.0)
    assert core.link_state == LINK_BOTH


# ------------------------------------------------------------------ turns
def _simulate_turn(params, seed=0, silent=lambda t, i: False, turn_terms=True, radius=20.0,
                   dt=0.1):
    """Leaders 100 s along +x at 0.5 m/s, a left U-turn of ``radius`` m, then along -x.

    The formation turns rigidly about the turn centre (the leaders' midpoint on the centre
    path, A on the right at v_f + omega d/2, B at v_f - omega d/2); unicycle follower, 2 s
    alternating ranges with the 0.5 s latency, the formation heading piggybacked. Returns
    rows (t, delta true, in turn) and the core.
    """
    rng = np.random.default_rng(seed)
    core = FollowerCore(params)
    core.turn_terms = turn_terms and core.turn_terms
    d, v_f = params.leader_separation, 0.5
    arc = math.pi * radius

    def centre(s):
        if s <= 50.0:
            return np.array([s, 0.0]), 0.0
        if s <= 50.0 + arc:
            a = (s - 50.0) / radius
            return np.array([50.0 + radius * math.sin(a), radius * (1 - math.cos(a))]), a
        return np.array([50.0 - (s - 50.0 - arc), 2.0 * radius]), math.pi

    def leaders(s):
        c, psi_f = centre(s)
        right = np.array([math.sin(psi_f), -math.cos(psi_f)])
        return np.array([c + 0.5 * d * right, c - 0.5 * d * right]), psi_f

    follower = np.array([-d * math.sqrt(3) / 2, 0.0])
    psi, v, t = 0.0, 0.0, 0.0
    pending, rows = [], []
    while t < 400.0:
        s = v_f * t
        pos, psi_f = leaders(s)
        ranges = np.linalg.norm(pos - follower, axis=1)
        request = core.poll_request(t)
        if request is not None:
            i = params.leader_ids.index(request[0])
            if not silent(t, i):
                pending.append((t + 0.5, i, ranges[i] + rng.normal(0.0, 0.2), psi_f))
        for item in [p for p in pending if p[0] <= t + 1e-9]:
            core.on_range(item[1], item[2], t, payload=pl.encode_reply(item[1], item[3]))
            pending.remove(item)
        command = core.step(t, own_heading=psi, own_speed=v)
        v, psi = command.speed, command.heading
        follower = follower + v * np.array([math.cos(psi), math.sin(psi)]) * dt
        in_turn = 50.0 < s <= 50.0 + arc + 10.0
        rows.append((t, ranges[1] - ranges[0], in_turn))
        t += dt
    return np.array(rows), core


def test_turn_terms_keep_delta_small_in_a_turn():
    """(11.20) alone needs delta ~ -3 m to turn with the formation; the feed-forward not."""
    turn_max = {}
    for terms in (True, False):
        rows, core = _simulate_turn(FollowerParams(), turn_terms=terms)
        assert core.turn_terms is terms
        turn = rows[(rows[:, 2] > 0) & (rows[:, 0] > 60.0)]
        turn_max[terms] = np.max(np.abs(turn[:, 1]))
    assert turn_max[False] > 3.0
    assert turn_max[True] < 2.0


def test_turn_terms_predict_a_leader_silent_in_a_turn():
    """Leader B silent for 40 s in the turn: with the turn terms the follower stays close."""
    turn_max = {}

    def silent(t, i):
        return i == 1 and 150.0 <= t < 190.0

    for terms in (True, False):
        rows, _ = _simulate_turn(FollowerParams(), silent=silent, turn_terms=terms)
        turn = rows[(rows[:, 2] > 0) & (rows[:, 0] > 60.0)]
        turn_max[terms] = np.max(np.abs(turn[:, 1]))
    assert turn_max[True] < 2.5
    assert turn_max[True] < turn_max[False] - 1.0


def test_a_range_shorter_than_predicted_is_not_gated_by_the_covariance(rng):
    """After a 40 s gap the prediction is 5 m too long: a multipath range is never shorter."""
    est = _estimator()
    t = _settle(est, rng) + 40.0
    assert est.gate_width(t) == est.gate_max                  # the cap binds after the gap
    assert est.gate_width(t, -5.0) == math.inf                # not on the short side
    predicted = est.kf.estimate(t)[0]
    longer = _estimator()
    _settle(longer, np.random.default_rng(1))
    assert longer.offer(longer.kf.estimate(t)[0] + 5.0, t) is GateDecision.DISCARDED
    assert est.offer(predicted - 5.0, t) is GateDecision.ACCEPTED
    assert est.kf.estimate(t)[0] == pytest.approx(predicted - 5.0, abs=0.5)


def test_thesis_estimator_has_no_turn_terms():
    """estimator thesis (also with own-motion compensation): (11.5) and (11.20) as printed."""
    for extra in ({}, {'own_motion_compensation': True}):
        core = FollowerCore(FollowerParams(estimator='thesis', **extra))
        assert not core.turn_terms
    assert FollowerCore(FollowerParams()).turn_terms
    assert not FollowerCore(FollowerParams(heading_source='range_rates')).turn_terms

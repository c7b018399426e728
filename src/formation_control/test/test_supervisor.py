"""Mission supervisor (core.supervisor), derived formations and robot-loss re-forming."""

import math

import numpy as np
import pytest

from formation_control.config import load_formation
from formation_control.core import (MODE_FINDING, MODE_PARKED, MODE_SOURCE_DECLARED,
                                    MODE_STOPPED, MODE_TRACING, NeighbourMeasurement, Share,
                                    TracerCore, TracerParams)
from formation_control.core.supervisor import (PHASE_DECLARED, PHASE_FINDING, PHASE_HELD,
                                               PHASE_PARKED, PHASE_REACQUIRE, PHASE_TRACING,
                                               Supervisor, SupervisorSettings, wall_ahead,
                                               ZigZag)

SETTINGS = SupervisorSettings(finding_threshold=50.0, search_delay=5.0, lost_threshold=20.0,
                              lost_time=3.0, sweep_leg_time=2.0)


def _run(sup, t0, t1, peak, balance=math.nan, dt=0.1, **kw):
    directive = None
    for k in range(int(round((t1 - t0) / dt))):
        directive = sup.update(t0 + k * dt, peak, balance, **kw)
    return directive


def test_parked_enters_finding_after_search_delay_without_contact():
    sup = Supervisor(SETTINGS)
    assert _run(sup, 0.0, 4.9, 10.0).phase == PHASE_PARKED
    directive = _run(sup, 4.9, 5.2, 10.0)
    assert directive.phase == PHASE_FINDING and directive.mode == MODE_FINDING
    assert directive.finding_arrangement and directive.motion == (0.0, 1.0)
    assert sup.transitions[0][1:] == (PHASE_PARKED, PHASE_FINDING)


def test_contact_goes_to_tracing_from_parked_and_finding():
    sup = Supervisor(SETTINGS)
    assert sup.update(0.0, 60.0).phase == PHASE_TRACING
    sup = Supervisor(SETTINGS)
    _run(sup, 0.0, 6.0, -math.inf)
    assert sup.phase == PHASE_FINDING
    directive = sup.update(6.0, 51.0)
    assert directive.phase == PHASE_TRACING and directive.mode == MODE_TRACING
    assert directive.motion == (0.0, 0.0)


def test_search_keeps_going_until_the_plume_is_under_the_centre():
    sup = Supervisor(SETTINGS)
    _run(sup, 0.0, 5.5, 0.0)
    assert sup.phase == PHASE_FINDING               # first leg to the left (+cw)
    assert sup.update(5.5, 200.0, balance=150.0).phase == PHASE_FINDING   # plume still left
    assert sup.update(5.6, 300.0, balance=-20.0).phase == PHASE_TRACING   # passed the centre


def test_contact_at_start_centres_first_and_resumes_the_search_when_lost():
    sup = Supervisor(SETTINGS)
    directive = sup.update(0.0, 80.0, balance=-40.0)   # parked, the plume on the right
    assert directive.phase == PHASE_FINDING and directive.motion == (0.0, -1.0)
    assert sup.update(0.1, 80.0, balance=-10.0).motion == (0.0, -1.0)
    directive = sup.update(0.2, 10.0, balance=-5.0)    # contact lost: back to the zig-zag
    assert directive.phase == PHASE_FINDING and directive.motion == (0.0, -1.0)
    assert sup.update(0.3, 90.0, balance=30.0).motion == (0.0, 1.0)
    assert sup.update(0.4, 90.0, balance=-1.0).phase == PHASE_TRACING


def test_loss_needs_lost_time_below_threshold_then_reacquires_towards_last_side():
    sup = Supervisor(SETTINGS)
    sup.update(0.0, 100.0)                          # contact, no side to centre on: trace
    assert sup.phase == PHASE_TRACING
    _run(sup, 0.1, 2.0, 100.0, balance=-30.0)       # plume seen on the right
    _run(sup, 2.0, 4.5, 10.0)                       # 2.5 s below: not yet lost
    assert sup.phase == PHASE_TRACING
    _run(sup, 4.5, 4.8, 30.0)                       # back above: timer restarts
    _run(sup, 4.8, 7.7, 10.0)
    assert sup.phase == PHASE_TRACING
    directive = _run(sup, 7.7, 8.0, 10.0)
    assert directive.phase == PHASE_REACQUIRE and directive.mode == MODE_FINDING
    assert directive.motion == (0.0, -1.0)          # towards the right, where it was
    assert not directive.finding_arrangement        # sweeps with the tracing formation
    assert sup.update(8.1, 60.0).phase == PHASE_TRACING


def test_hysteresis_between_lost_and_contact_thresholds():
    sup = Supervisor(SETTINGS)
    sup.update(0.0, 100.0)
    _run(sup, 0.1, 20.0, 30.0)                      # between 20 and 50: still tracing
    assert sup.phase == PHASE_TRACING
    with pytest.raises(ValueError, match='lost_threshold'):
        Supervisor(SupervisorSettings(finding_threshold=10.0, lost_threshold=20.0))


def test_zigzag_expands_to_both_sides():
    zz = ZigZag(0.0, 1.0, 1.0)
    position, extremes, previous = 0.0, [], 1.0
    for k in range(200):
        direction = zz.update(k * 0.1)
        if direction != previous:
            extremes.append(round(position, 6))
            previous = direction
        position += 0.1 * direction
    assert extremes[:5] == pytest.approx([1.0, -1.0, 2.0, -2.0, 3.0])


def test_backtrack_then_sweep():
    settings = SupervisorSettings(lost_time=1.0, reacquire='backtrack', backtrack_time=3.0,
                                  sweep_leg_time=2.0)
    sup = Supervisor(settings)
    sup.update(0.0, 100.0, balance=5.0)
    directive = _run(sup, 0.1, 1.3, 0.0)
    assert directive.phase == PHASE_REACQUIRE and directive.motion == (-1.0, 0.0)
    assert _run(sup, 1.3, 4.0, 0.0).motion == (-1.0, 0.0)
    assert _run(sup, 4.0, 4.5, 0.0).motion == (0.0, 1.0)     # then the sweep, left first


def test_search_respects_the_arena():
    arena = (0.0, 0.0, 14.5, 3.5)
    assert wall_ahead([(5.0, 3.3)], math.pi / 2, arena, 0.3)
    assert not wall_ahead([(5.0, 3.3)], -math.pi / 2, arena, 0.3)
    assert not wall_ahead([(5.0, 1.0)], math.pi / 2, arena, 0.3)
    settings = SupervisorSettings(search_delay=0.0, sweep_leg_time=100.0, arena=arena)
    sup = Supervisor(settings)
    # upwind is +x in the map (wind from +x): +cw (left) is +y
    first = sup.update(0.0, 0.0, positions=[(2.0, 1.0)], upwind_map=0.0)
    assert first.motion == (0.0, 1.0)
    turned = sup.update(0.1, 0.0, positions=[(2.0, 3.3), (2.5, 2.8)], upwind_map=0.0)
    assert turned.motion == (0.0, -1.0)               # a robot at the left wall: reverse
    assert sup.update(0.2, 0.0, positions=[(2.0, 0.2)], upwind_map=0.0).motion == (0.0, 1.0)
    # a team across the arena, at both walls: no crosswind leg, and no reversal every cycle
    sup = Supervisor(settings)
    sup.update(0.0, 0.0, positions=[(2.0, 1.0)], upwind_map=0.0)
    across = [(2.0, 3.3), (2.0, 0.2)]
    motions = [sup.update(0.1 * k, 0.0, positions=across, upwind_map=0.0).motion
               for k in range(1, 12)]
    assert set(motions) == {(0.0, 0.0)}
    assert sup.update(1.3, 0.0, positions=[(2.0, 1.0)], upwind_map=0.0).motion == (0.0, 1.0)
    # an upwind search component stops at the upwind wall
    sup = Supervisor(SupervisorSettings(search_delay=0.0, search_upwind=0.5, arena=arena))
    assert sup.update(0.0, 0.0, positions=[(14.4, 1.0)], upwind_map=0.0).motion == (0.0, 1.0)


def test_declare_and_operator_requests():
    sup = Supervisor(SETTINGS)
    sup.update(0.0, 100.0)
    sup.declare(1.0)
    directive = sup.update(1.1, 100.0)
    assert directive.phase == PHASE_DECLARED and directive.mode == MODE_SOURCE_DECLARED
    sup.request(2.0, MODE_STOPPED)
    assert sup.update(2.1, 0.0).phase == PHASE_HELD
    sup.request(3.0, MODE_PARKED)
    assert sup.update(3.1, 0.0).phase == PHASE_PARKED
    assert _run(sup, 3.2, 8.3, 0.0).phase == PHASE_FINDING
    names = [b for _, _, b in sup.transitions]
    assert names == [PHASE_FINDING, PHASE_TRACING, PHASE_DECLARED, PHASE_HELD, PHASE_PARKED,
                     PHASE_FINDING]


# ---------------------------------------------------------------- derived formations
@pytest.mark.parametrize('name', ['line3', 'rectangle5_tunnel', 'inverted_v5'])
def test_diagonal_for_any_formation_size(name):
    formation = load_formation(name)
    diagonal = formation.diagonal()
    n = len(formation.robot_ids)
    assert diagonal.robot_ids == formation.robot_ids
    assert sorted(diagonal.upwind_bias) == pytest.approx(np.linspace(-1.0, 1.0, n))
    assert diagonal.upwind_bias == diagonal.crosswind_bias
    assert diagonal.is_connected() and len(diagonal.edges) == n - 1
    # the rightmost robot of the formation is the back of the diagonal
    right = min(range(n), key=lambda i: (formation.crosswind_bias[i], formation.upwind_bias[i]))
    assert diagonal.crosswind_bias[right] == -1.0


def test_diagonal3_is_what_the_line_of_three_derives():
    derived = load_formation('line3').diagonal()
    file = load_formation('diagonal3')
    # line3: k1 left, k3 right; the file's k1 is back-right: the same shape, mirrored ids
    assert sorted(zip(derived.upwind_bias, derived.crosswind_bias)) == sorted(
        zip(file.upwind_bias, file.crosswind_bias))


def test_without_recentres_and_repairs():
    line = load_formation('line3')                    # k1 left (+0.5), k2 centre, k3 right
    two = line.without(['k3'])
    assert two.robot_ids == ('k1', 'k2')
    assert max(two.crosswind_bias) == -min(two.crosswind_bias) > 0.0   # one each side
    assert two.classes()['left'] and two.classes()['right']
    assert two.is_connected()
    rect = load_formation('rectangle5_tunnel')
    four = rect.without(['k5'])
    assert four.crosswind_bias == rect.crosswind_bias[:4]     # extent unchanged: kept
    assert ('k1', 'k5') not in four.edges and four.is_connected()
    # losing the centre of a star-like graph: the rest is re-linked
    no_centre = rect.without(['k3'])
    assert no_centre.is_connected()
    # ... and the corner nearest the middle (ties: by id) takes the centre slot, so the
    # crosswind scaling keeps a c_c; the others keep their biases
    classes = no_centre.classes()
    assert classes['centre'] == ['k1'] and classes['left'] == ['k2'], classes
    assert sorted(classes['right']) == ['k4', 'k5']
    assert no_centre.upwind_bias == (0.0, 0.5, 0.5, 0.0)
    broken = line.without(['k2'])                     # the chain k1-k2-k3 falls apart
    assert broken.is_connected() and broken.edges == frozenset({('k1', 'k3')})
    assert rect.without([]) is rect
    with pytest.raises(ValueError):
        line.without(['k1', 'k2', 'k3'])


# ---------------------------------------------------------------- robot loss in the tracer
def _loss_core(robot='k3', **kw):
    params = TracerParams(loss_cycles=2, range_period=0.2, stale_cycles=3, **kw)
    return TracerCore(params, robot, load_formation('rectangle5_tunnel'))


def test_silent_robot_dropped_within_three_cycles_and_biases_recomputed():
    core = _loss_core()
    core.add_wind(0.0, 1.0, 0.0)
    others = ['k1', 'k2', 'k4', 'k5']
    silent_from = 30
    dropped_at = None
    for k in range(60):
        t = 0.1 * k
        for rid in others:
            if rid == 'k5' and k >= silent_from:
                continue                               # silenced: no share, no range
            core.add_share(Share(robot_id=rid, max_filtered_odour=100.0), t)
            if k % 2 == 0:                             # IR board at 5 Hz
                core.add_range(NeighbourMeasurement(rid, 0.5, 0.3, 0.0, t))
        core.add_odour(100.0, t)
        out = core.step(t + 0.05)
        if k >= silent_from and dropped_at is None and 'k5' not in out.status.active_neighbours:
            dropped_at = k - silent_from + 1
        if k < silent_from:
            assert 'k5' in out.status.active_neighbours
    assert dropped_at is not None and dropped_at <= 3
    assert core.lost == frozenset({'k5'})
    reformed = core.reformed(core.formation)
    assert reformed.robot_ids == ('k1', 'k2', 'k3', 'k4')
    assert reformed.is_connected()
    assert set(core.class_means(6.0, reformed)) >= {'left', 'right'}
    # heard again: back in the formation
    core.add_share(Share(robot_id='k5', max_filtered_odour=100.0), 6.0)
    core.add_range(NeighbourMeasurement('k5', 0.5, -0.3, 0.0, 6.0))
    assert 'k5' in core.step(6.05).status.active_neighbours and not core.lost


def test_line_without_its_centre_holds_the_crosswind_scale_and_logs_the_drop():
    """k1 of a line of three loses the centre k2: no c_c is left, so s_cw is held."""
    params = TracerParams(loss_cycles=2, range_period=0.2, stale_cycles=3,
                          initial_mode='tracing', park_until_odour=False)
    core = TracerCore(params, 'k1', load_formation('line3'))
    core.add_wind(0.0, 1.0, 0.0)
    scales = []
    for k in range(40):
        t = 0.1 * k
        for rid in ('k2', 'k3'):
            if rid == 'k2' and k >= 10:
                continue                               # k2 silenced from cycle 10
            core.add_share(Share(robot_id=rid, max_filtered_odour=500.0), t)
            core.add_range(NeighbourMeasurement(rid, 0.5, -0.3, 0.0, t))
        core.add_odour(500.0, t)
        out = core.step(t + 0.05)
        assert out.status.mode == MODE_TRACING
        scales.append(out.status.crosswind_scale)
    assert core.lost == frozenset({'k2'})
    assert [rid for _, rid in core.loss_log] == ['k2']
    assert core.loss_log[0][0] == pytest.approx(1.15)     # 2nd cycle unheard (loss_cycles 2)
    assert not core.reformed(core.formation).classes()['centre']
    # c_l + c_r = 1000 against c_c = 500 widened s_cw while k2 ran (17.14); then held
    assert scales[9] > scales[0]
    assert scales[-1] == scales[13]


def test_loss_detection_off_keeps_the_thesis_graph():
    core = _loss_core(robot='k3')
    core.params = TracerParams(loss_cycles=0, range_period=0.2, stale_cycles=3)
    core.add_range(NeighbourMeasurement('k5', 0.5, -0.3, 0.0, 0.0))
    for k in range(5):
        out = core.step(0.1 * k)
    assert 'k5' in out.status.active_neighbours     # stale only after 3 x 0.2 s (17.2.3)
    assert core.step(0.6).status.active_neighbours == () and not core.lost


# ---------------------------------------------------------------- supervisor in the tracer
def test_tracer_supervisor_finds_without_finding_file_and_sweeps():
    params = TracerParams(supervisor='on', search_delay=1.0, sweep_leg_time=1.0)
    core = TracerCore(params, 'k3', load_formation('rectangle5_tunnel'))
    core.add_wind(0.0, 1.0, 0.0)                     # facing upwind
    modes, omegas = [], []
    for k in range(40):
        out = core.step(0.1 * k)
        modes.append(out.mode)
        omegas.append(out.angular_velocity)
    assert modes[0] == MODE_PARKED and modes[-1] == MODE_FINDING
    assert max(omegas) > 0.0                          # turns left for the first leg
    core.add_odour(200.0, 4.0)
    assert core.step(4.0).mode == MODE_TRACING


def test_supervisor_off_is_the_thesis_mode_machine():
    formation = load_formation('rectangle5_tunnel')
    core = TracerCore(TracerParams(), 'k3', formation)
    for k in range(100):
        out = core.step(0.1 * k)
    assert out.mode == MODE_PARKED and core.supervisor is None
    with pytest.raises(ValueError):
        TracerCore(TracerParams(initial_mode='finding'), 'k3', formation)
    with pytest.raises(ValueError, match='supervisor'):
        TracerParams(supervisor='maybe').validate()


def test_supervisor_parameter_is_a_quoted_string():
    from formation_control.config import params_from_mapping
    assert params_from_mapping({'supervisor': 'on'})[0].supervisor == 'on'
    with pytest.raises(ValueError, match='supervisor: expected a string'):
        params_from_mapping({'supervisor': True})       # YAML's bare on: write 'on'

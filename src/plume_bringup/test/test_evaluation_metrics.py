"""Statistics of the evaluation against hand-computed values."""

import math
import pathlib

import numpy as np
import pytest

from plume_bringup.evaluation import metrics as em


@pytest.mark.parametrize('k, n, low, high', [
    (0, 10, 0.0, 0.27753),        # upper = z^2 / (n + z^2)
    (5, 10, 0.23659, 0.76341),
    (10, 10, 0.72247, 1.0),
])
def test_wilson_interval_known_values(k, n, low, high):
    assert em.wilson_interval(k, n) == pytest.approx((low, high), abs=2e-5)


@pytest.mark.parametrize('k, n', [(1, 7), (81, 263), (99, 100), (30, 100)])
def test_wilson_bounds_solve_the_score_equation(k, n):
    # the bounds are the roots p of (k/n - p)^2 = z^2 p (1 - p) / n
    z = 1.959963984540054
    for p in em.wilson_interval(k, n):
        assert (k / n - p) ** 2 == pytest.approx(z * z * p * (1 - p) / n, rel=1e-9)


def test_wilson_interval_edges():
    for n in (1, 10, 45, 100):
        assert em.wilson_interval(n, n)[1] == 1.0 and em.wilson_interval(0, n)[0] == 0.0
    assert em.wilson_interval(0, 0) == (0.0, 1.0)
    lo, hi = em.wilson_interval(50, 100)
    assert lo < 0.5 < hi and hi - 0.5 == pytest.approx(0.5 - lo)
    with pytest.raises(ValueError):
        em.wilson_interval(3, 2)


def test_alpha_on_a_hand_made_l_shaped_path():
    # 3 m east then 4 m north: d = 7 m, Delta = 5 m, alpha = 0.4
    track = np.array([[0.0, 0.0], [1.5, 0.0], [3.0, 0.0], [3.0, 2.0], [3.0, 4.0]])
    assert em.path_length(track) == pytest.approx(7.0)
    assert em.displacement(track) == pytest.approx(5.0)
    assert em.distance_overhead(track) == pytest.approx(0.4)
    # the tracer's metric (used by the runner's result) agrees
    from formation_control.metrics import distance_overhead
    assert distance_overhead(track) == pytest.approx(0.4)
    assert math.isnan(em.distance_overhead(np.array([[1.0, 1.0], [2.0, 1.0], [1.0, 1.0]])))


def test_team_overhead_counts_every_robot():
    x = np.linspace(0.0, 5.0, 11)
    left = np.c_[x, np.full_like(x, 1.0)]
    right = np.c_[x, np.full_like(x, -1.0)]
    centroid = (left + right) / 2
    assert em.distance_overhead(centroid) == pytest.approx(0.0)
    assert em.team_distance_overhead(centroid, [left, right]) == pytest.approx(1.0)
    # a single robot: the team overhead is its own overhead
    zig = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    assert em.team_distance_overhead(zig, [zig]) == pytest.approx(em.distance_overhead(zig))
    assert em.distance_overhead(zig) == pytest.approx(math.sqrt(2) - 1)


def test_spl_hand_values():
    assert em.spl(True, 10.0, 10.0) == 1.0
    assert em.spl(True, 10.0, 20.0) == pytest.approx(0.5)
    assert em.spl(True, 10.0, 8.0) == 1.0        # shorter than l (end before the source)
    assert em.spl(False, 10.0, 10.0) == 0.0
    # SPL = 1 / (1 + alpha) when the path starts at the start and ends at the source
    track = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    assert em.spl(True, 5.0, em.path_length(track)) == pytest.approx(
        1 / (1 + em.distance_overhead(track)))


def test_describe_and_crosswind_error():
    d = em.describe([1.0, 2.0, 3.0, 4.0, float('nan')])
    assert d['n'] == 4 and d['mean'] == 2.5 and d['median'] == 2.5
    assert d['sd'] == pytest.approx(np.std([1, 2, 3, 4], ddof=1))
    assert d['q1'] == pytest.approx(1.75) and d['q3'] == pytest.approx(3.25)
    assert math.isnan(em.describe([])['mean'])
    assert em.crosswind_error(1.85, 1.9) == pytest.approx(0.05)


def test_silenced_robots_reads_the_missions_events_and_the_launchers_lost_hosts(tmp_path):
    """A run directory's silenced robots: those of the mission's silence events, then those
    whose host died (summary.json robots_lost), each once; a run without either has none."""
    import json
    import shutil

    import yaml
    from plume_bringup.analyze import silence_times, silenced_robots
    config = pathlib.Path(__file__).resolve().parents[3] / 'config'
    (tmp_path / 'config').mkdir()
    for sub in ('formations', 'params'):
        shutil.copytree(config / sub, tmp_path / 'config' / sub)
    doc = yaml.safe_load((config / 'missions' / 'tunnel_line3.yaml').read_text())
    run = tmp_path / 'config' / 'run'
    run.mkdir()
    (run / 'mission.yaml').write_text(yaml.safe_dump(doc))
    assert silenced_robots(run) == []
    doc['mission']['events'] = [{'t': 30.0, 'silence': 'k3'}]
    (run / 'mission.yaml').write_text(yaml.safe_dump(doc))
    assert silenced_robots(run) == ['k3']
    (run / 'summary.json').write_text(json.dumps({'robots_lost': [
        {'robot': 'k1', 'exit_code': -9, 'sim_time': 41.0},
        {'robot': 'k3', 'exit_code': -9, 'sim_time': 50.0}]}))
    assert silenced_robots(run) == ['k3', 'k1']
    assert silence_times(run) == {'k3': 30.0, 'k1': 41.0}    # the event came first for k3


def test_a_silenced_follower_is_measured_only_while_it_ran():
    """Headless, the follower silenced at 150 s has its statistics up to then; the same
    mission without the event measures the whole run (the graph's analysis shares this)."""
    from plume_bringup.runner import run_mission
    overrides = {'duration': 200.0}
    full = run_mission('lawnmower_simple', seed=2, overrides=overrides)
    cut = run_mission('lawnmower_simple', seed=2, overrides={
        **overrides, 'events': [{'t': 150.0, 'silence': 'auv'}]})
    (name, whole), = full['followers'].items()
    part = cut['followers'][name]
    assert 'statistics_until_s' not in whole
    assert part['statistics_until_s'] == 150.0
    assert part['est_samples'] < whole['est_samples']


def test_vertical_error_at_the_final_coordinate():
    t = np.arange(5.0)
    ground = np.column_stack([t, t, np.zeros(5), np.zeros(5), np.zeros(5)])
    flyer = np.column_stack([t, t, np.zeros(5), 0.2 * t, np.zeros(5)])
    tracks = {'k1': ground, 'f1': flyer}
    # source x 3.1, stop 0.1: the centroid reaches x = 3 at t = 3, flyer z 0.6 there
    out = em.vertical_error(tracks, ['k1', 'f1'], ['f1'], [3.1, 0.0, 1.0], 0.1)
    assert out['flyer_z_m'] == pytest.approx(0.6) and out['err_v_m'] == pytest.approx(0.4)
    # never reached: the last sample
    out = em.vertical_error(tracks, ['k1', 'f1'], ['f1'], [9.0, 0.0, 0.5], 0.1)
    assert out['flyer_z_m'] == pytest.approx(0.8) and out['err_v_m'] == pytest.approx(0.3)
    assert em.vertical_error(tracks, ['k1'], [], [3.1, 0.0, 1.0], 0.1) == {}

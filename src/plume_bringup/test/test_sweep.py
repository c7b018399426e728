"""The sweep runner: resumable, failures recorded, seeds from run ids, the same rows on any
number of workers, a sidecar naming what made the CSV, and the per-run metrics."""

import io
import json
import math

import numpy as np
import pytest

from plume_bringup import sweep
from plume_bringup.sweep import Cell, run_sweep

#: 3 s of sim time in the tunnel: the world, five rigs per robot and the tracers, quickly
SHORT = {'duration': 3.0}


def _cells():
    return [Cell('line3/right', 'table18_1_line3', {**SHORT, 'start.recipe': 'right'},
                 (0, 1, 2), {'formation': 'line3'}),
            Cell('line3/left', 'table18_1_line3', {**SHORT, 'start.recipe': 'left'}, (0, 1),
                 {'formation': 'line3'})]


def _by_id(path):
    return {rid: row for rid, row in sweep.latest_rows(path).items()}


def test_run_ids_carry_the_seed():
    assert sweep.run_id('compare/tunnel/upwind/right', 7) == 'compare/tunnel/upwind/right/s7'
    assert sweep.seed_of('compare/tunnel/upwind/right/s7') == 7
    assert Cell('a/b', 'tunnel_line3', seeds=(3, 5)).run_ids() == ['a/b/s3', 'a/b/s5']
    with pytest.raises(ValueError, match='s<seed>'):
        sweep.seed_of('a/b')


def test_rows_do_not_depend_on_the_number_of_workers(tmp_path):
    one, two = tmp_path / 'one.csv', tmp_path / 'two.csv'
    assert run_sweep(_cells(), one, workers=1, progress=False)['ran'] == 5
    assert run_sweep(_cells(), two, workers=2, progress=False)['ran'] == 5
    rows_one, rows_two = _by_id(one), _by_id(two)
    assert set(rows_one) == set(rows_two) == {rid for c in _cells() for rid in c.run_ids()}
    varying = ('wall_s', 'cpu_s')
    for rid, row in rows_one.items():
        assert {k: v for k, v in row.items() if k not in varying} == \
            {k: v for k, v in rows_two[rid].items() if k not in varying}, rid
        assert row['error'] == '' and row['formation'] == 'line3'
        assert row['seed'] == str(sweep.seed_of(rid))
    # every seed starts differently (the recipe draws from the run's seed)
    starts = {rows_one[f'line3/right/s{s}']['shortest_m'] for s in (0, 1, 2)}
    assert len(starts) == 3


def test_resume_runs_only_missing_runs_and_keeps_failures(tmp_path):
    out = tmp_path / 'runs.csv'
    bad = Cell('bad', 'table18_1_line3', {**SHORT, 'world.overrides.no_such_key': 1.0}, (0,))
    first = run_sweep([*_cells()[:1], bad], out, workers=1, progress=False)
    assert first == {'total': 4, 'skipped': 0, 'ran': 4, 'failed': 1}
    rows = _by_id(out)
    assert 'no_such_key' in rows['bad/s0']['error']            # recorded, not dropped
    assert rows['bad/s0']['mission'] == 'table18_1_line3' and rows['bad/s0']['seed'] == '0'
    again = run_sweep([*_cells(), bad], out, workers=1, progress=False)
    assert again == {'total': 6, 'skipped': 4, 'ran': 2, 'failed': 0}
    assert len(sweep.read_rows(out)) == 6
    retried = run_sweep([bad], out, workers=1, progress=False, retry_failed=True)
    assert retried['ran'] == 1 and retried['failed'] == 1
    # an interrupted append (half a line) is dropped and runs again
    with out.open('a') as f:
        f.write('line3/left/s9,line3/left,table18_1')
    assert 'line3/left/s9' not in _by_id(out)


def test_sidecar_records_command_missions_cells_and_invocations(tmp_path):
    out = tmp_path / 'runs.csv'
    cells = _cells()[:1]
    run_sweep(cells, out, workers=1, progress=False, command='make something')
    run_sweep(cells, out, workers=1, progress=False, command='make something')
    meta = json.loads(sweep.meta_path(out).read_text())
    assert meta['command'] == 'make something'
    assert meta['missions'] == ['config/missions/table18_1_line3.yaml']
    assert meta['cells'][0]['overrides'] == {'duration': 3.0, 'start.recipe': 'right'}
    assert meta['cells'][0]['seeds'] == [0, 1, 2] and meta['runs'] == 3
    assert [i['ran'] for i in meta['invocations']] == [3, 0]
    assert 'git' in meta


def test_labels_may_not_shadow_run_columns(tmp_path):
    with pytest.raises(ValueError, match='eps_m'):
        run_sweep([Cell('x', 'tunnel_line3', SHORT, (0,), {'eps_m': 1})], tmp_path / 'x.csv',
                  progress=False)


def test_progress_bar_counts_runs_and_shows_an_eta():
    stream = io.StringIO()
    bar = sweep.progress_bar(4, stream=stream)
    bar.update(1)
    bar.set_postfix(failed=1, refresh=True)
    bar.close()
    text = stream.getvalue()
    assert '1/4' in text and 'failed=1' in text and '<' in text     # elapsed<remaining


def test_tracer_team_metrics_on_hand_made_tracks():
    """A straight two-robot run and a miss: team alpha, SPL, tight success, min distance."""
    from plume_bringup.evaluation import metrics as em
    source = np.array([13.7, 1.9, 0.0])
    t = np.arange(0.0, 131.0, 0.5)
    x = 0.7 + 0.1 * t

    def track(y):
        return np.column_stack([t, x, np.full_like(x, y), 0 * x, 0 * x])

    tracks = {'k1': track(2.15), 'k2': track(1.65)}
    m = em.team_metrics(tracks, ['k1', 'k2'], source, 0.1)
    assert m['robots'] == 2 and m['eps_tight_ok']
    assert m['alpha_team_pct'] == pytest.approx(100.0, abs=1e-6)   # two robots, straight
    assert m['path_m'] == pytest.approx(12.9, abs=0.06)            # to x_s - 0.1
    assert m['shortest_m'] == pytest.approx(13.0)
    assert m['min_distance_m'] == pytest.approx(0.0, abs=0.06)
    assert em.spl(True, m['shortest_m'], m['path_m']) == pytest.approx(1.0)
    off = {k: v + np.array([0, 0, 0.4, 0, 0]) for k, v in tracks.items()}
    m = em.team_metrics(off, ['k1', 'k2'], source, 0.1)
    assert not m['eps_tight_ok'] and m['min_distance_m'] == pytest.approx(0.4, abs=1e-6)


def test_follower_true_errors_and_turn_statistics_by_hand():
    from plume_bringup.evaluation import metrics as em
    t = np.arange(0.0, 300.0, 1.0)
    a = np.column_stack([t, np.full_like(t, -6.5), 0 * t])   # leaders heading +x, A right
    b = np.column_stack([t, np.full_like(t, 6.5), 0 * t])
    behind = np.column_stack([t - 11.0, 0.5 * np.sin(t / 10.0), 0 * t])
    errors = em.follower_errors(t, a, b, behind, 13.0)
    z = np.hypot(11.0, 6.5 - behind[:, 1]), np.hypot(11.0, 6.5 + behind[:, 1])
    assert errors['delta'] == pytest.approx(z[0] - z[1])   # z_B - z_A
    assert errors['following'].all()
    turn = t > 250.0
    stats = em.follower_metrics(t, errors, turn, settle=150.0)
    assert stats['eps_mean_m'] == pytest.approx(np.mean(0.5 * (z[0] + z[1])[t >= 150] - 13.0))
    assert stats['delta_turn_max_m'] == pytest.approx(np.max(np.abs(errors['delta'][turn])))
    assert stats['in_formation_fraction'] == 1.0 and stats['following_throughout']
    ahead = behind + np.array([30.0, 0.0, 0.0])                    # in front of the leaders
    assert not em.follower_errors(t, a, b, ahead, 13.0)['following'].any()
    assert math.isnan(em.follower_metrics(t, errors, np.ones(t.size, bool))
                      ['delta_straight_p95_m'])

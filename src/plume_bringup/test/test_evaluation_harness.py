"""Harness, sweeps and report: resumability, paired seeds, per-run rows, summary columns."""

import csv
import io
import math

import numpy as np
import pytest

from plume_bringup.evaluation import harness, report, sweeps
from plume_bringup.evaluation.harness import RunSpec


def fake_run(spec: RunSpec) -> dict:
    """A stand-in for run_one: success on even seeds, deterministic numbers."""
    ok = spec.seed % 2 == 0
    return {'run_id': spec.run_id, 'sweep': spec.sweep, 'method': spec.method,
            'condition': spec.condition, 'recipe': spec.recipe, 'offset_m': spec.offset,
            'seed': spec.seed, 'robots': 1, 'reached': True, 'success': ok,
            'success_tight': ok, 'alpha': 0.01 * (spec.seed + 1), 'alpha_team': 0.02,
            'epsilon': 0.05 if ok else 0.5, 'time_to_source': 100.0 + spec.seed,
            'final_distance': 0.1, 'min_distance': 0.1, 'path_m': 13.0, 'team_path_m': 13.0,
            'shortest_m': 13.0, 'spl': 1.0 if ok else 0.0, 'end_time': 100.0,
            'timeout_s': 390.0, 'wall_s': 0.0, 'error': ''}


def failing_run(spec: RunSpec) -> dict:
    """A runner whose every run reports an error."""
    return {'run_id': spec.run_id, 'method': spec.method, 'condition': spec.condition,
            'seed': spec.seed, 'error': 'RuntimeError: boom'}


SPECS = [RunSpec('compare', m, 'tunnel', 'right', 0.5, s)
         for s in range(3) for m in ('surge_cast', 'upwind')]


@pytest.mark.parametrize('workers', [1, 2])
def test_second_run_with_the_same_file_runs_nothing_new(tmp_path, workers):
    out = tmp_path / 'runs.csv'
    first = harness.run_sweep(SPECS + SPECS[:2], out, workers=workers, progress=False,
                              runner=fake_run)
    assert first == {'total': 6, 'skipped': 0, 'ran': 6, 'errors': 0}
    second = harness.run_sweep(SPECS, out, workers=workers, progress=False, runner=fake_run)
    assert second == {'total': 6, 'skipped': 6, 'ran': 0, 'errors': 0}
    rows = harness.read_rows(out)
    assert sorted(r['run_id'] for r in rows) == sorted(s.run_id for s in SPECS)
    # a larger sweep over the same file runs only the new runs
    more = SPECS + [RunSpec('compare', 'casting', 'tunnel', 'right', 0.5, 0)]
    third = harness.run_sweep(more, out, workers=workers, progress=False, runner=fake_run)
    assert third['ran'] == 1 and third['skipped'] == 6


def test_a_row_cut_short_and_error_rows_are_run_again(tmp_path):
    out = tmp_path / 'runs.csv'
    harness.run_sweep(SPECS[:2], out, workers=1, progress=False, runner=failing_run)
    assert harness.done_ids(out) == set()
    counts = harness.run_sweep(SPECS[:2], out, workers=1, progress=False, runner=fake_run)
    assert counts['ran'] == 2
    # simulate an interrupted append: half a line at the end
    with out.open('a') as f:
        f.write(SPECS[2].run_id + ',compare,surge')
    assert harness.done_ids(out) == {SPECS[0].run_id, SPECS[1].run_id}
    counts = harness.run_sweep(SPECS[:3], out, workers=1, progress=False, runner=fake_run)
    assert counts['ran'] == 1
    latest = report.latest_rows(out)
    assert latest[SPECS[0].run_id]['error'] == ''          # the good row wins


def test_progress_bar_draws_counts_and_eta():
    clock = iter([0.0, 10.0, 20.0])
    stream = io.StringIO()
    bar = harness.ProgressBar(4, stream=stream, clock=lambda: next(clock), width=8)
    line = bar.update()
    assert '1/4 runs' in line and 'ETA     30 s' in line and '[##......]' in line
    line = bar.update(failed=1)
    assert '2/4 runs' in line and '1 errors' in line


def test_run_ids_and_timeout():
    spec = RunSpec('compare', 'surge_cast', 'tunnel', 'right', 0.5, 7)
    assert spec.run_id == 'surge_cast/tunnel/right/0.50/7'
    # tunnel: source x 13.7, start line x 0.7, 0.5 m off the axis, 0.1 m/s, factor 3
    assert harness.timeout_for(spec) == pytest.approx(3 * math.hypot(13.0, 0.5) / 0.1)
    scattered = RunSpec('compare', 'casting', 'tunnel', 'scattered', 0.5, 7)
    assert harness.timeout_for(scattered) == pytest.approx(390.0)


def test_evaluate_a_straight_track_and_a_miss():
    source = np.array([13.7, 1.9, 0.0])
    t = np.arange(0.0, 131.0, 0.5)
    x = 0.7 + 0.1 * t
    straight = np.stack([x, np.full_like(x, 1.9), np.zeros_like(x), np.zeros_like(x)], 1)
    sim = {'times': t, 'poses': straight[:, None, :], 'centroid': straight[:, :3],
           'source': source, 'end_time': 130.0}
    spec = RunSpec('compare', 'upwind', 'tunnel', 'centre', 0.0, 0)
    row = harness.evaluate(spec, sim, 390.0)
    assert row['success'] and row['success_tight'] and row['reached']
    assert row['alpha'] == pytest.approx(0.0, abs=1e-9)
    assert row['epsilon'] == pytest.approx(0.0, abs=1e-9)
    assert row['spl'] == pytest.approx(1.0, abs=1e-3)
    assert row['time_to_source'] == pytest.approx(129.0, abs=0.5)
    # the same track 0.4 m to the side: reached, not a success, SPL 0
    off = straight.copy()
    off[:, 1] += 0.4
    sim = dict(sim, poses=off[:, None, :], centroid=off[:, :3])
    row = harness.evaluate(spec, sim, 390.0)
    assert row['reached'] and not row['success'] and row['spl'] == 0.0
    assert row['epsilon'] == pytest.approx(0.4)


def test_every_method_gets_the_same_seeds_and_starts():
    specs = sweeps.compare(range(6))
    by_key = {}
    for s in specs:
        by_key.setdefault((s.condition, s.seed), set()).add((s.method, s.recipe))
    for (condition, seed), members in by_key.items():
        assert {m for m, _ in members} == set(sweeps.COMPARE_METHODS)
        assert len({r for _, r in members}) == 1                  # one recipe per seed
    standard = sweeps.standard(100)
    per_config = {}
    for s in standard['compare']:
        per_config[(s.method, s.condition)] = per_config.get((s.method, s.condition), 0) + 1
    assert min(per_config.values()) >= 100
    ordered = sweeps.interleave(list(standard.values()))
    seeds = [s.seed for s in ordered]
    assert seeds == sorted(seeds)


def test_summary_csv_has_exactly_the_columns(tmp_path):
    out = tmp_path / 'runs.csv'
    specs = {'compare': [RunSpec('compare', m, 'tunnel', 'right', 0.5, s)
                         for s in range(4) for m in ('surge_cast', 'formation_line3')]}
    harness.run_sweep(specs['compare'], out, workers=1, progress=False, runner=fake_run)
    written = report.write_report(specs, out, tmp_path, 'eval_test', 'make eval')
    with written['summary_csv'].open() as f:
        reader = csv.reader(f)
        header = next(reader)
        body = list(reader)
    assert header == ['method', 'condition', 'runs', 'success_rate', 'success_ci_low',
                      'success_ci_high', 'alpha_mean_pct', 'alpha_total_path_mean_pct',
                      'eps_mean_m', 'time_mean_s', 'spl_mean']
    row = dict(zip(header, body[0]))
    assert row['runs'] == '4' and float(row['success_rate']) == 0.5   # seeds 0, 2 succeed
    lo, hi = float(row['success_ci_low']), float(row['success_ci_high'])
    assert (lo, hi) == pytest.approx((0.15004, 0.84996), abs=1e-4)
    assert float(row['alpha_mean_pct']) == pytest.approx(2.5)         # mean of 1..4 %
    assert float(row['time_mean_s']) == pytest.approx(101.0)          # successes only
    text = written['summary_md'].read_text()
    assert '0.54 %' in text and 'Table 18.1' in text
    assert written['compare_plot'].stat().st_size > 0


def test_thesis_table18_transcription_matches_the_thesis_overall_means():
    # 18.2.2: mean alpha 0.54 % (sd 0.28 %), mean eps 0.04 m (sd 0.03 m) over the 12 runs
    alpha = [a for cells in report.THESIS_TABLE18.values() for a, _ in cells.values()]
    eps = [e for cells in report.THESIS_TABLE18.values() for _, e in cells.values()]
    assert len(alpha) == 12
    assert np.mean(alpha) == pytest.approx(0.54, abs=0.005)
    assert np.std(alpha, ddof=1) == pytest.approx(0.28, abs=0.01)    # 0.286, as printed
    assert np.mean(eps) == pytest.approx(0.04, abs=0.005)
    assert np.std(eps, ddof=1) == pytest.approx(0.03, abs=0.006)


def test_offset_report_with_all_successes_and_all_failures(tmp_path):
    # n/n and 0/n cells: the Wilson bound equals the rate up to rounding (plot must not fail)
    out = tmp_path / 'runs.csv'
    specs = {'offset': [RunSpec('offset', m, 'tunnel', 'right', o, s)
                        for s in (0, 2) for o in (0.0, 1.0) for m in ('upwind', 'casting')]
             + [RunSpec('offset', 'surge_cast', 'tunnel', 'right', 1.0, 1)]}
    harness.run_sweep(specs['offset'], out, workers=1, progress=False, runner=fake_run)
    written = report.write_report(specs, out, tmp_path, 'eval_test', 'make eval')
    assert written['offset_plot'].stat().st_size > 0
    table = {(r['method'], r['condition']): r
             for r in report.load_table(written['summary_csv'])}
    assert float(table[('upwind', 'tunnel_offset_1.00m')]['success_rate']) == 1.0
    assert float(table[('surge_cast', 'tunnel_offset_1.00m')]['success_rate']) == 0.0
    assert 'Start-offset sweep' in written['summary_md'].read_text()


def test_harness_table20_run_is_the_tracers_table20_run():
    """The harness's Table 20.1 cell and formation_control.experiments' are the same mission."""
    from formation_control.experiments import WEBOTS_3D_MISSION
    from formation_control.headless import run_mission
    spec = RunSpec('table20', 'formation_line3_flyer', 'webots3d_h0.20', 'left', 0.5, 7)
    ours = harness.simulate_formation(spec, harness.timeout_for(spec))
    theirs = run_mission(dict(WEBOTS_3D_MISSION, formation='line3_flyer',
                              world_overrides={'source_height': 0.2}), 7)
    assert ours['reached'] and theirs['reached']
    assert ours['epsilon'] == pytest.approx(theirs['epsilon'], abs=1e-12)
    assert ours['time_to_source'] == pytest.approx(theirs['time_to_source'])

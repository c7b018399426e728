"""The experiments as cells over committed mission files: cells, timeouts, tables, report."""

import csv
import math
import re

import numpy as np
import pytest

from plume_bringup import experiments as ex
from plume_bringup.evaluation import report
from plume_bringup.mission import load_mission
from plume_bringup.sweep import Cell, ID_COLUMNS, METRIC_COLUMNS, TAIL_COLUMNS


def test_every_cell_is_a_committed_mission_that_loads_with_its_overrides():
    cells = (ex.table18_cells(range(1)) + ex.table20_cells(range(1))
             + ex.follower_cells(range(1)) + ex.part_v_cells() + ex.scenario_cells()
             + ex.eval_cells(quick=True))
    assert len({c.cell for c in cells}) == len(cells)
    seen = set()
    for cell in cells:
        key = (cell.mission, repr(sorted(cell.overrides.items())))
        if key in seen:
            continue
        seen.add(key)
        mission = load_mission(cell.mission, check_ports=False, overrides=cell.overrides)
        assert str(mission.path).endswith(f'config/missions/{cell.mission}.yaml')


def test_comparison_timeout_is_three_straight_line_travel_times():
    # tunnel: source x 13.7 m, start line x 0.7 m, 0.5 m off the axis, 0.1 m/s, factor 3
    line = {'start.recipe': 'right', 'start.offset': 0.5}
    assert ex.comparison_duration('table18_1_line3', line) == \
        pytest.approx(3 * math.hypot(13.0, 0.5) / 0.1)
    mission, overrides = ex.method_cell('surge_cast')
    assert ex.comparison_duration(mission, {**overrides, **line}) == \
        pytest.approx(3 * math.hypot(13.0, 0.5) / 0.1)
    assert ex.comparison_duration('table18_1_line3', {'start.recipe': 'scattered'}) == \
        pytest.approx(390.0)
    # Webots 3D: 10 m downwind, 0.5 m off-centre, at 0.07 m/s
    assert ex.comparison_duration('table20_1_3d') == \
        pytest.approx(3 * math.hypot(10.0, 0.5) / 0.07)
    # ... and it is each cell's duration
    cell = next(c for c in ex.compare_cells(range(3)) if c.labels['method'] == 'casting'
                and c.labels['recipe'] == 'left')
    assert cell.overrides['duration'] == pytest.approx(3 * math.hypot(13.0, 0.5) / 0.1,
                                                       abs=1e-3)
    assert cell.overrides['robots.k1.params.baseline.method'] == 'casting'


def test_every_method_gets_the_same_seeds_and_start_recipes():
    cells = ex.compare_cells(range(6))
    by_key = {}
    for cell in cells:
        for seed in cell.seeds:
            by_key.setdefault((cell.labels['condition'], seed), set()).add(
                (cell.labels['method'], cell.labels['recipe']))
    assert len(by_key) == 12
    for members in by_key.values():
        assert {m for m, _ in members} == set(ex.COMPARE_METHODS)
        assert len({r for _, r in members}) == 1                 # one recipe per seed
    standard = ex.eval_cells(seeds=100)
    runs = sum(len(c.seeds) for c in standard)
    assert runs == 2 * 7 * 100 + 6 * 5 * 100 + 5 * 2 * 100


def _rows(**columns):
    n = len(next(iter(columns.values())))
    return [{k: v[i] for k, v in columns.items()} for i in range(n)]


def test_table18_statistics_over_the_reached_runs():
    rows = _rows(formation=['line3'] * 4, start=['right'] * 4, error=['', '', '', 'boom'],
                 reached=['True', 'True', 'False', ''], success=['True', 'False', 'False', ''],
                 alpha_pct=['1.0', '3.0', '50.0', ''], eps_m=['0.01', '0.03', '0.9', ''])
    (row,) = ex.table18_rows(rows)
    assert row['runs'] == 3 and row['failed'] == 1
    assert row['success_rate'] == pytest.approx(1 / 3)
    assert row['alpha_mean_pct'] == pytest.approx(2.0)           # reached runs only
    assert row['eps_sd_m'] == pytest.approx(np.std([0.01, 0.03], ddof=1))


def test_table20_paired_differences_hand_computed():
    rows = []
    for seed, (e2, e3) in enumerate([(0.010, 0.008), (0.006, 0.007), (0.012, 0.006)]):
        rows.append({'height_m': '0.1', 'mode': '2d', 'seed': str(seed), 'reached': 'True',
                     'eps_m': str(e2)})
        rows.append({'height_m': '0.1', 'mode': '3d', 'seed': str(seed), 'reached': 'True',
                     'eps_m': str(e3)})
    rows.append({'height_m': '0.1', 'mode': '3d', 'seed': '3', 'reached': 'True', 'eps_m': '0'})
    rows += [{'height_m': '0.1', 'mode': m, 'seed': '4', 'reached': 'False', 'eps_m': '0.5'}
             for m in ('2d', '3d')]
    (row,) = ex.paired_differences(rows)   # seed 3 has no 2D partner, seed 4 did not arrive
    diffs = [-0.002, 0.001, -0.006]
    assert row['pairs'] == 3
    assert row['diff_mean_m'] == pytest.approx(sum(diffs) / 3)
    sd = (sum((d - sum(diffs) / 3) ** 2 for d in diffs) / 2) ** 0.5
    half = 4.302652729911275 * sd / 3 ** 0.5     # t(0.975, 2)
    assert row['diff_ci_low_m'] == pytest.approx(sum(diffs) / 3 - half)
    assert row['diff_ci_high_m'] == pytest.approx(sum(diffs) / 3 + half)
    assert row['share_3d_lower'] == pytest.approx(2 / 3)


def test_follower_rows_by_hand(tmp_path):
    runs = _rows(row=['full', 'full', 'part_v'], loss_rate=['0.1', '0.1', '0'], error=['', '', ''],
                 follower_delta_straight_p95_m=['1.0', '2.0', 'nan'],
                 follower_delta_turn_max_m=['3.0', '5.0', 'nan'],
                 follower_delta_abs_p95_m=['9', '9', '1.0'],
                 follower_eps_mean_m=['0.1', '-0.3', '0.0'],
                 follower_eps_sd_m=['0.2', '0.4', '1.0'],
                 follower_in_formation_fraction=['1.0', '0.5', '0.1'],
                 follower_following_fraction=['1', '1', '0.9'])
    full, part_v = ex.follower_rows(runs)
    assert full['runs'] == 2
    assert full['delta_straight_p95_m'] == pytest.approx(1.5)
    assert full['delta_turn_max_m'] == pytest.approx(5.0)
    assert full['eps_mean_m'] == pytest.approx(-0.1)
    assert full['eps_sd_m'] == pytest.approx(0.3)
    assert full['in_formation_fraction'] == pytest.approx(0.75)
    assert part_v['delta_straight_p95_m'] == pytest.approx(1.0)     # every settled sample
    assert math.isnan(part_v['delta_turn_max_m'])
    assert part_v['in_formation_fraction'] == pytest.approx(0.9)    # behind the leaders
    path = ex.write_table(tmp_path / 'follower.csv', [full, part_v], ex.FOLLOWER_COLUMNS)
    with open(path) as handle:
        header, first, second = list(csv.reader(handle))
    assert header == list(ex.FOLLOWER_COLUMNS)
    assert first[:3] == ['full', '0.1', '2'] and second[4] == ''


def _write_runs(path, rows):
    columns = list(ID_COLUMNS) + ['experiment', 'method', 'condition', 'recipe', 'offset_m'] \
        + list(METRIC_COLUMNS) + list(TAIL_COLUMNS)
    with path.open('w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=columns, extrasaction='ignore')
        writer.writeheader()
        for row in rows:
            writer.writerow(row)


def _fake(cell: Cell, seed: int):
    ok = seed % 2 == 0
    return {'run_id': f'{cell.cell}/s{seed}', 'cell': cell.cell, 'mission': cell.mission,
            'seed': seed, **cell.labels, 'reached': True, 'success': ok, 'success_tight': ok,
            'alpha_pct': 1.0 * (seed + 1), 'alpha_team_pct': 2.0,
            'eps_m': 0.05 if ok else 0.5, 'time_to_source_s': 100.0 + seed, 'spl': float(ok),
            'sim_time': 100.0, 'wall_s': 1.0, 'cpu_s': 1.0, 'error': ''}


def test_summary_csv_has_exactly_the_columns(tmp_path):
    cells = [c for c in ex.compare_cells(range(12), conditions=('tunnel',))
             if c.labels['method'] in ('surge_cast', 'formation_line3')
             and c.labels['recipe'] == 'right']
    out = tmp_path / 'runs.csv'
    _write_runs(out, [_fake(c, s) for c in cells for s in c.seeds])
    written = report.write_report(cells, out, tmp_path, 'eval_test', 'make eval')
    with written['summary_csv'].open() as f:
        reader = csv.reader(f)
        header = next(reader)
        body = list(reader)
    assert header == ['method', 'condition', 'runs', 'success_rate', 'success_ci_low',
                      'success_ci_high', 'alpha_mean_pct', 'alpha_total_path_mean_pct',
                      'eps_mean_m', 'time_mean_s', 'spl_mean']
    row = dict(zip(header, body[0]))
    assert row['runs'] == '4' and float(row['success_rate']) == 0.5   # seeds 0, 6 succeed
    lo, hi = float(row['success_ci_low']), float(row['success_ci_high'])
    assert (lo, hi) == pytest.approx((0.15004, 0.84996), abs=1e-4)
    assert float(row['alpha_mean_pct']) == pytest.approx(np.mean([1, 4, 7, 10]))
    assert float(row['time_mean_s']) == pytest.approx(103.0)          # successes only
    text = written['summary_md'].read_text()
    assert '0.54 %' in text and 'Table 18.1' in text and '`tunnel_surge_cast`' in text
    assert written['compare_plot'].stat().st_size > 0
    _assert_images_resolve(written['summary_md'])


def _assert_images_resolve(summary_md):
    """Every image of the written summary is linked relative to the summary's own folder."""
    links = re.findall(r'!\[[^\]]*\]\(([^)]+)\)', summary_md.read_text())
    assert links, 'no image linked'
    missing = [link for link in links if not (summary_md.parent / link).is_file()]
    assert not missing, f'image links that do not resolve from {summary_md.parent}: {missing}'


def test_offset_report_with_all_successes_and_all_failures(tmp_path):
    cells = ex.offset_cells((0, 2), methods=('upwind', 'casting'), offsets=(0.0, 1.0))
    out = tmp_path / 'runs.csv'
    _write_runs(out, [_fake(c, s) for c in cells for s in c.seeds])
    written = report.write_report(cells, out, tmp_path, 'eval_test', 'make eval')
    assert written['offset_plot'].stat().st_size > 0
    _assert_images_resolve(written['summary_md'])
    table = {(r['method'], r['condition']): r
             for r in report.load_table(written['summary_csv'])}
    assert float(table[('upwind', 'tunnel_offset_1.00m')]['success_rate']) == 1.0
    assert 'Start-offset sweep' in written['summary_md'].read_text()


def test_thesis_table18_transcription_matches_the_thesis_overall_means():
    # 18.2.2: mean alpha 0.54 % (sd 0.28 %), mean eps 0.04 m (sd 0.03 m) over the 12 runs
    alpha = [a for cells in report.THESIS_TABLE18.values() for a, _ in cells.values()]
    eps = [e for cells in report.THESIS_TABLE18.values() for _, e in cells.values()]
    assert len(alpha) == 12
    assert np.mean(alpha) == pytest.approx(0.54, abs=0.005)
    assert np.std(alpha, ddof=1) == pytest.approx(0.28, abs=0.01)    # 0.286, as printed
    assert np.mean(eps) == pytest.approx(0.04, abs=0.005)
    assert np.std(eps, ddof=1) == pytest.approx(0.03, abs=0.006)


def test_tracer_3d_full_cells_and_table_by_hand():
    cells = ex.tracer_3d_full_cells(30)
    by_id = {c.cell: c for c in cells}
    assert len(by_id) == len(cells) == 2 * len(ex.TRACER3D_FULL_HEIGHTS)
    assert len(by_id['tracer_3d_full/h1.00/square5_flyers'].seeds) == 100
    assert len(by_id['tracer_3d_full/h0.50/single_flyer'].seeds) == 30
    for height in ex.TRACER3D_FULL_HEIGHTS:    # both formations on the same seeds
        a, b = (by_id[f'tracer_3d_full/h{height:.2f}/{f}'] for f in ex.TRACER3D_FULL_MISSIONS)
        assert a.seeds == b.seeds and a.overrides == b.overrides
    load_mission(by_id['tracer_3d_full/h1.00/square5_flyers'].mission, check_ports=False,
                 overrides=by_id['tracer_3d_full/h1.00/square5_flyers'].overrides)
    rows = _rows(height_m=['1.0'] * 4, formation=['square5_flyers'] * 3 + ['single_flyer'],
                 error=['', '', '', ''], reached=['True'] * 4,
                 success=['True', 'True', 'False', 'False'], eps_m=['0.01', '0.02', '0.3', '0.5'],
                 alpha_pct=['1'] * 4, final_distance_m=['0.1', '0.12', '0.32', '0.5'],
                 err_v_m=['0.05', '0.4', '0.1', '0.8'], flyer_z_m=['1.05', '0.6', '0.9', '0.2'])
    square, single = sorted(ex.tracer_3d_full_rows(rows), key=lambda r: r['formation'])[::-1]
    assert square['formation'] == 'square5_flyers' and square['runs'] == 3
    assert square['success_rate'] == pytest.approx(2 / 3)
    assert square['success_3d_rate'] == pytest.approx(1 / 3)     # err_v 0.4 m is too high
    assert square['err_h_mean_m'] == pytest.approx(0.18)
    assert square['err_v_mean_m'] == pytest.approx(0.55 / 3)
    assert single['success_rate'] == 0.0 and single['err_v_mean_m'] == pytest.approx(0.8)

"""The results script: row set, aggregation and the CSV columns fixed by issue 6."""

import csv
import math

import pytest

from range_follower import experiments as ex


def test_row_set_covers_the_issue():
    labels = {(label, loss) for label, loss, _ in ex.row_specs()}
    for loss in (0.0, 0.1, 0.2, 0.3):
        assert ('full', loss) in labels and ('full_compensated', loss) in labels
    assert ('simplified', 0.0) in labels and ('sideways', 0.0) in labels
    assert ('full_outlier_burst', 0.0) in labels and ('full_outliers', 0.0) in labels


def test_aggregation_by_hand():
    runs = [{'delta_straight_p95_m': 1.0, 'delta_turn_max_m': 3.0, 'eps_mean_m': 0.1,
             'eps_sd_m': 0.2, 'in_formation_fraction': 1.0},
            {'delta_straight_p95_m': 2.0, 'delta_turn_max_m': 5.0, 'eps_mean_m': -0.3,
             'eps_sd_m': 0.4, 'in_formation_fraction': 0.5}]
    row = ex._aggregate('full', 0.1, runs)
    assert row['runs'] == 2
    assert row['delta_straight_p95_m'] == pytest.approx(1.5)
    assert row['delta_turn_max_m'] == pytest.approx(5.0)
    assert row['eps_mean_m'] == pytest.approx(-0.1)
    assert row['eps_sd_m'] == pytest.approx(0.3)
    assert row['in_formation_fraction'] == pytest.approx(0.75)
    part5 = ex._aggregate('part5', 0.0, [{'delta_abs_p95_m': 1.0, 'eps_mean_m': 0.0,
                                          'eps_sd_m': 1.0, 'following_fraction': 0.9}])
    assert math.isnan(part5['delta_turn_max_m'])
    assert part5['in_formation_fraction'] == pytest.approx(0.9)


def test_csv_has_exactly_the_issue_columns(tmp_path):
    path = tmp_path / 'follower.csv'
    ex.write_csv(path, [{'scenario': 'full', 'loss_rate': 0.2, 'runs': 5,
                         'delta_straight_p95_m': 0.5, 'delta_turn_max_m': math.nan,
                         'eps_mean_m': 0.0, 'eps_sd_m': 0.1,
                         'in_formation_fraction': 1.0}], ex.CSV_COLUMNS)
    with open(path) as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ['scenario', 'loss_rate', 'runs', 'delta_straight_p95_m',
                       'delta_turn_max_m', 'eps_mean_m', 'eps_sd_m', 'in_formation_fraction']
    assert rows[1] == ['full', '0.2000', '5', '0.5000', '', '0.0000', '0.1000', '1.0000']

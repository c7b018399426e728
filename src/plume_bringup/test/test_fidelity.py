"""The fidelity page: the catalogue covers every thesis figure and table, rows are honest."""

import copy
import json

import pytest
import yaml
from plume_bringup import fidelity


@pytest.fixture(scope='module')
def raw_catalogue():
    return yaml.safe_load(fidelity.CATALOGUE.read_text())['fidelity']


def test_catalogue_covers_every_listed_figure_and_table(raw_catalogue):
    catalogue = fidelity.validate(raw_catalogue)
    assert [e['id'] for e in catalogue['entries']] == list(fidelity.REQUIRED_IDS)
    for entry in catalogue['entries']:
        assert entry.get('thesis_says'), entry['id']
        assert entry.get('command'), entry['id']
        assert entry.get('outputs'), entry['id']
        assert entry.get('check', 'none') == 'none' or entry['check'] in fidelity.CHECKS
    for name in ('18.3', '18.4', '18.5', '18.6', '18.7', '18.8', '25.4', '25.5', '25.6',
                 '20.1', '19.1'):
        entry = next(e for e in catalogue['entries'] if e['id'] == name)
        assert entry['command'].startswith('python -m plume_bringup.fidelity --run --only ')
        producer = entry['command'].split()[-1]
        assert producer in catalogue['producers'], name


def test_unknown_figure_id_fails(raw_catalogue):
    doc = copy.deepcopy(raw_catalogue)
    doc['entries'].append(dict(doc['entries'][0], id='18.99'))
    with pytest.raises(fidelity.CatalogueError, match='18.99'):
        fidelity.validate(doc)


def test_missing_or_repeated_figure_fails(raw_catalogue):
    doc = copy.deepcopy(raw_catalogue)
    doc['entries'] = [e for e in doc['entries'] if e['id'] != '20.1']
    with pytest.raises(fidelity.CatalogueError, match='20.1'):
        fidelity.validate(doc)
    doc = copy.deepcopy(raw_catalogue)
    doc['entries'].append(copy.deepcopy(doc['entries'][3]))
    with pytest.raises(fidelity.CatalogueError, match='twice'):
        fidelity.validate(doc)


def test_unknown_check_or_producer_fails(raw_catalogue):
    doc = copy.deepcopy(raw_catalogue)
    doc['entries'][0]['check'] = 'looks_fine'
    with pytest.raises(fidelity.CatalogueError, match='looks_fine'):
        fidelity.validate(doc)
    doc = copy.deepcopy(raw_catalogue)
    doc['producers']['nowhere'] = {'runs': []}
    with pytest.raises(fidelity.CatalogueError, match='nowhere'):
        fidelity.validate(doc)


def test_rows_without_files_are_missing_with_what_is_pending(raw_catalogue, tmp_path):
    catalogue = fidelity.validate(raw_catalogue)
    page = fidelity.render(catalogue, root=tmp_path)
    rows = [line for line in page.splitlines() if line.startswith('| **')]
    assert len(rows) == len(fidelity.REQUIRED_IDS)
    assert all('missing: pending' in row for row in rows)
    assert 'matches' not in page.split('|---|')[-1]
    pending = next(r for r in rows if r.startswith('| **18.11**'))
    assert 'real-trial' in pending and 'tracer_table18_1_webots.csv' in pending


def _figure(root, stem, numbers):
    plots = root / 'results' / 'plots'
    plots.mkdir(parents=True, exist_ok=True)
    (plots / f'{stem}.png').write_bytes(b'')
    (plots / f'{stem}.json').write_text(json.dumps({'numbers': numbers}))


def test_verdict_is_measured_from_the_numbers(raw_catalogue, tmp_path):
    entry = next(e for e in fidelity.validate(raw_catalogue)['entries'] if e['id'] == '18.4')
    steady = {'parked_s': 11.5, 'v_mean': 1.0, 'v_rel_sd': 0.1, 'v_sd': 0.1, 'omega_sd': 0.02}
    _figure(tmp_path, 'fig18_4_controls', steady)
    row = fidelity.evaluate(entry, root=tmp_path)
    assert row['status'] == 'ok' and row['verdict'].startswith('matches')
    _figure(tmp_path, 'fig18_4_controls', dict(steady, omega_sd=0.2))
    row = fidelity.evaluate(entry, root=tmp_path)
    assert row['verdict'].startswith('differs, because') and 'omega' in row['verdict']


def test_table_rows_follow_the_committed_csv(raw_catalogue, tmp_path):
    entry = next(e for e in fidelity.validate(raw_catalogue)['entries'] if e['id'] == 'T18.1')
    results = tmp_path / 'results'
    results.mkdir()
    header = 'formation,start,runs,success_rate,alpha_mean_pct,alpha_sd_pct,eps_mean_m,eps_sd_m\n'
    (results / 'tracer_table18_1.csv').write_text(
        header + 'line3,right,30,1,0.5,0.2,0.04,0.02\nline3,left,30,1,0.6,0.2,0.05,0.03\n')
    row = fidelity.evaluate(entry, root=tmp_path)
    assert row['verdict'].startswith('matches') and '60 runs' in row['ours']
    (results / 'tracer_table18_1.csv').write_text(header + 'line3,right,30,1,0.02,0.01,0.004,0\n')
    assert fidelity.evaluate(entry, root=tmp_path)['verdict'].startswith('differs')

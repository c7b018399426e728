"""Shipped configuration loads; malformed fields are named in the error."""

import pathlib

import pytest
import yaml

from formation_control.config import (NODE_PARAMETERS, load_formation, load_params,
                                      params_from_mapping)
from formation_control.core import TracerParams

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.mark.parametrize('path', sorted((ROOT / 'config' / 'formations').glob('*.yaml')),
                         ids=lambda p: p.stem)
def test_every_shipped_formation_loads(path):
    formation = load_formation(path)
    assert formation.is_connected()
    assert len(formation.robot_ids) >= 3


@pytest.mark.parametrize('name', ['tracer_tunnel', 'tracer_webots', 'tracer_marine'])
def test_every_shipped_parameter_file_loads(name):
    params, extras = load_params(name)
    assert isinstance(params, TracerParams)
    load_formation(extras['formation_file'])


def test_thesis_gains_in_parameter_files():
    tunnel, _ = load_params('tracer_tunnel')
    assert (tunnel.crosswind_gain, tunnel.centring_gain, tunnel.max_filter_samples) == \
        (1.5e-5, 4000.0, 5)  # 1.5e-6 per cycle at 10 Hz
    webots, _ = load_params('tracer_webots')
    assert (webots.centring_gain, webots.crosswind_gain, webots.max_filter_samples) == \
        (200.0, 0.2, 50)
    marine, _ = load_params('tracer_marine')
    assert (marine.crosswind_gain, marine.centring_gain, marine.formation_weight) == \
        (5e-2, 2e-2, 0.5)


def test_formation_classes():
    rect = load_formation('rectangle5_tunnel')
    classes = rect.classes()
    assert classes['left'] == ['k1', 'k2'] and classes['right'] == ['k4', 'k5']
    assert classes['centre'] == ['k3']
    assert classes['front'] == ['k2', 'k4'] and classes['back'] == ['k1', 'k5']
    flyer = load_formation('line3_flyer').classes()
    assert flyer['top'] == ['f1'] and flyer['centre'] == ['k2']
    assert flyer['top_centre'] == ['f1'] and classes['top_centre'] == []
    assert rect.laplacian()[2, 2] == 4 and rect.laplacian()[0, 0] == 3  # Fig 18.9


@pytest.mark.parametrize('spec, field', [
    ({'robots': ['a', 'b'], 'upwind_bias': [0, 0], 'crosswind_bias': [1]}, 'crosswind_bias'),
    ({'robots': ['a', 'b'], 'upwind_bias': [0, 'x'], 'crosswind_bias': [1, 0]}, 'upwind_bias'),
    ({'robots': ['a', 'b'], 'upwind_bias': [0, 0], 'crosswind_bias': [1, 0],
      'edges': [['a', 'c']]}, 'edges[0]'),
    ({'robots': 'ab', 'upwind_bias': [0, 0], 'crosswind_bias': [1, 0]}, 'robots'),
])
def test_bad_formation_names_field(tmp_path, spec, field):
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump({'formation': spec}))
    with pytest.raises(ValueError, match=field.replace('[', r'\[').replace(']', r'\]')):
        load_formation(path)


@pytest.mark.parametrize('key, value', [('centring_gain', 'big'), ('max_filter_samples', 2.5),
                                        ('crosswind_scaling', 'quadratic'),
                                        ('centring_gain', -1.0), ('no_such_gain', 1.0),
                                        ('source_declaration', 1)])
def test_bad_parameter_names_field(key, value):
    with pytest.raises(ValueError, match=key):
        params_from_mapping({key: value})


def test_parameter_file_node_section_overrides(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'centring_gain': 10.0}},
                                    'tracer': {'ros__parameters': {'centring_gain': 20.0}}}))
    params, extras = load_params(path)
    assert params.centring_gain == 20.0
    assert extras['formation_file'] == NODE_PARAMETERS['formation_file'][0]


def test_readme_lists_every_tracer_parameter():
    """The tracer_node parameter table documents every TracerParams field."""
    import dataclasses
    import pathlib
    from formation_control.core import TracerParams
    readme = (pathlib.Path(__file__).resolve().parents[1] / 'README.md').read_text()
    missing = [f.name for f in dataclasses.fields(TracerParams) if f'| `{f.name}` |' not in readme]
    assert not missing, missing

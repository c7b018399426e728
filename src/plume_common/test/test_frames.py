"""REP 105 frame names, the fixed transforms of a robot and the tree check."""

import pytest

from plume_common import frames


def test_names_and_static_transforms():
    assert frames.odom('k1') == 'k1/odom' and frames.base_link('k1') == 'k1/base_link'
    assert frames.sensor('k1', 'gps') == 'k1/gps'
    with pytest.raises(ValueError, match='unknown sensor frame'):
        frames.sensor('k1', 'laser')
    static = {child: (parent, xyz) for parent, child, xyz, _ in
              frames.static_transforms('k1', odour_sensor_height=0.05)}
    assert static['k1/odom'] == ('map', (0.0, 0.0, 0.0))
    assert static['k1/odour_sensor'] == ('k1/base_link', (0.0, 0.0, 0.05))
    assert 'k1/odom' not in {c for _, c, _, _ in frames.static_transforms('k1',
                                                                          odom_in_map=False)}


def test_frame_problems_finds_unreachable_empty_and_cyclic_frames():
    parents = {child: parent for parent, child, _, _ in frames.static_transforms('k1')}
    parents['k1/base_link'] = 'k1/odom'
    assert frames.frame_problems(parents, ['map', 'k1/base_link', 'k1/gps']) == []
    problems = frames.frame_problems(parents, ['k2/base_link', '', 'k1'])
    assert len(problems) == 3 and any('empty' in p for p in problems)
    assert frames.frame_problems({'a': 'b', 'b': 'a'}, ['a'])[0].startswith("frame 'a'")

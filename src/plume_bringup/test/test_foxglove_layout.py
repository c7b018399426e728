"""The committed Foxglove layouts are the generator's output for their missions."""

import json

from plume_bringup.foxglove_layout import COMMITTED, layout_for, layout_paths
from plume_bringup.mission import config_root, load_mission


def test_committed_layouts_are_current():
    for name, mission in COMMITTED.items():
        committed = json.loads((config_root() / 'foxglove' / name).read_text())
        assert committed == layout_for(load_mission(mission)), \
            f'config/foxglove/{name} is stale: python -m plume_bringup.foxglove_layout --write'


def test_marine_layout_shows_the_followers_errors_and_ranges():
    paths = layout_paths(load_mission('marine_triangle_a'))
    assert ('/auv/follower/status', 'differential_mode_error') in paths
    assert ('/auv/follower/status', 'common_mode_error') in paths
    assert ('/auv/modem/range', 'range') in paths
    assert ('/leader_a/tracer/status', 'crosswind_scale') in paths
    assert ('/world/markers', '') in paths


def test_layout_tree_names_only_configured_panels():
    layout = layout_for(load_mission('tunnel_rectangle5'))

    def leaves(node):
        if isinstance(node, str):
            return [node]
        return leaves(node['first']) + leaves(node['second'])

    assert sorted(leaves(layout['layout'])) == sorted(layout['configById'])
    odour = layout['configById']['Plot!odour']['paths']
    assert [p['value'] for p in odour] == [f'/k{i}/odour.value' for i in range(1, 6)]

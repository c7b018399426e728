"""Part V (Fig 25.3): tracer leaders and the follower on the freshwater plume."""

import pytest

pytest.importorskip('formation_control.core')
pytest.importorskip('plume_sim.core.world')

from range_follower.part5 import run_mission  # noqa: E402


def test_follower_stays_behind_tracer_leaders_up_the_plume():
    result = run_mission({'start_offset': -8.0, 'follower': {'scale_adjustment': True}},
                         seed=1)
    assert result['following_fraction'] == 1.0
    assert result['final_source_distance'] < 5.0          # the formation reached the hose
    assert result['arrival_time'] < 400.0
    assert abs(result['eps_mean_m']) < 1.0                # relative to d_f (26.1)
    odour = [s['odour_f'] for s in result['samples']]
    assert max(odour) > 0.5                               # freshness relayed up the plume


def test_unknown_key_is_named():
    with pytest.raises(ValueError, match='offset'):
        run_mission({'offset': 1.0})

"""The ROS graph and the headless runner agree on α and ε for the same mission and seed."""

import pytest

from plume_bringup.agreement import ALPHA_TOLERANCE_PCT, EPS_TOLERANCE_M, compare

pytestmark = pytest.mark.ros


def test_graph_and_headless_agree(tmp_path, ros_env, monkeypatch):
    """Line of three, right start, seed 3: both succeed; α and ε within the tolerance."""
    for key in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE'):
        monkeypatch.setenv(key, ros_env[key])
    result = compare('line3', 'right', seed=3, bag_dir=tmp_path)
    assert result['launcher_exit'] == 0
    assert result['headless_success'] and result['graph_success'], result
    assert result['alpha_difference_pct'] <= ALPHA_TOLERANCE_PCT, result
    assert result['eps_difference_m'] <= EPS_TOLERANCE_M, result

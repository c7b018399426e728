"""The launcher monitor's end rule, without a ROS graph (state set directly)."""

import numpy as np
import pytest

pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

from plume_bringup.monitor import END_GRACE, MissionMonitor  # noqa: E402


def _monitor(flow_upwind, start, source=(13.7, 1.9, 0.0)):
    monitor = MissionMonitor.__new__(MissionMonitor)   # no rclpy: only the bookkeeping
    monitor.started, monitor.sim_time, monitor.duration = True, 0.0, 300.0
    monitor.source = np.asarray(source, float)
    monitor.flow_upwind = None if flow_upwind is None else np.asarray(flow_upwind, float)
    monitor.tracers = ['k1']
    monitor.declared, monitor.arrival_time = {}, None
    monitor.positions = {'k1': np.array([*start, 0.0])}
    monitor.centroid_track = [(0.0, *start, 0.0)]
    return monitor


@pytest.mark.parametrize('flow_upwind', [(1.0, 0.0), None])
def test_arrival_ends_the_mission_with_and_without_wind(flow_upwind):
    """In still air the start-to-source axis stands in for upwind (Fig 19.1b missions)."""
    monitor = _monitor(flow_upwind, (11.7, 1.4))
    assert np.allclose(np.linalg.norm(monitor.upwind), 1.0)
    assert monitor.end_reason({}) is None
    monitor.positions['k1'] = np.array([13.65, 1.95, 0.0])     # past x_s - 0.1 on the axis
    monitor.sim_time = 30.0
    assert monitor.end_reason({}) is None                     # arrival noted, grace running
    monitor.sim_time = 30.0 + END_GRACE
    assert monitor.end_reason({}) == 'centroid reached the source'
    assert monitor.crosswind_error() < 0.1


def test_still_air_arrival_is_the_analysis_rule_x_past_the_source():
    """Started 0.5 m to the side: crossing x_s - 0.1 ends it, a sideways overshoot does not."""
    monitor = _monitor(None, (11.7, 1.4))
    assert monitor.upwind == pytest.approx([1.0, 0.0])
    monitor.positions['k1'] = np.array([13.55, 2.6, 0.0])     # beside the source, not past
    monitor.sim_time = 60.0
    assert monitor.end_reason({}) is None and monitor.arrival_time is None
    monitor.positions['k1'] = np.array([13.61, 2.6, 0.0])
    monitor.end_reason({})
    assert monitor.arrival_time == 60.0
    assert monitor.crosswind_error() == pytest.approx(0.7)

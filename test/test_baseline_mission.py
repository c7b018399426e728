"""The surge-cast baseline runs in the ROS graph: plume-launch tunnel_surge_cast, bag, summary.

A real multi-process mission (world, recorder, the robot host with the baseline node and its
simulated drivers); it waits on the launcher's exit with a deadline, never on sleeps.
"""

import json
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
MISSION = ROOT / 'config' / 'missions' / 'tunnel_surge_cast.yaml'
pytestmark = pytest.mark.ros

DURATION = 30.0     # s of sim time: the plume reaches the start line after ~13 s


def test_surge_cast_mission_finds_the_plume_and_surges(ros_env, tmp_path):
    """Casting before the plume arrives, then surging upwind on it; complete bag."""
    from rosbags.highlevel import AnyReader

    from plume_bringup.mission import load_mission
    from plume_bringup.recorder import segment_paths

    summary_path = tmp_path / 'summary.json'
    result = subprocess.run(
        [sys.executable, '-m', 'plume_bringup.launcher', str(MISSION), '--duration',
         str(DURATION), '--bag-dir', str(tmp_path / 'bags'), '--json', str(summary_path),
         '--progress-period', '0'],
        env=ros_env, capture_output=True, text=True, timeout=120)
    out = result.stdout + result.stderr
    assert result.returncode == 0, out
    summary = json.loads(summary_path.read_text())
    assert summary['reason'].startswith('timeout'), summary
    assert summary['sim_time'] >= DURATION
    assert all(code == 0 for code in summary['exit_codes'].values()), out

    start = load_mission(MISSION, check_ports=False).robots[0].start
    modes, twists, xs = [], [], []
    with AnyReader(segment_paths(pathlib.Path(summary['bag']))) as reader:
        topics = {c.topic for c in reader.connections}
        for topic in ('/k1/wind', '/k1/odour', '/k1/wheel_encoders'):
            assert topic in topics, sorted(topics)
        wanted = [c for c in reader.connections
                  if c.topic in ('/k1/tracer/status', '/k1/cmd_vel', '/k1/ground_truth/odom')]
        for connection, _, raw in reader.messages(connections=wanted):
            msg = reader.deserialize(raw, connection.msgtype)
            if connection.topic == '/k1/tracer/status':
                modes.append(msg.mode)
            elif connection.topic == '/k1/cmd_vel':
                twists.append((msg.twist.linear.x, msg.twist.angular.z))
            else:
                xs.append(msg.pose.pose.position.x)
    finding, tracing = 1, 2                       # TracerStatus.MODE_FINDING / MODE_TRACING
    assert modes and modes[0] == finding, modes[:5]
    assert tracing in modes, sorted(set(modes))
    assert modes.index(tracing) > 0
    assert len(twists) > 0.5 * DURATION / 0.1 and any(v > 0.05 for v, _ in twists)
    # it surged upwind (+x) from the start line once it met the plume
    assert xs[-1] > start['x'] + 0.5, (start, xs[-1])

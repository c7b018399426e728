"""In the ROS graph: a mission started off the plume finds, traces and declares on its own.

``plume-launch`` runs ``supervisor_offplume5`` (five robots beside the plume, parked, no
finding formation file, no ``initial_mode``; the tracers' mission supervisor on), started
closer to the source so the run is short. The bag's ``tracer/status`` must show every robot
go from finding to tracing and a robot declare the source (19.2), which ends the mission.
Waits on the launcher's exit with a deadline, never on sleeps.
"""

import json
import pathlib
import subprocess
import sys

import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.ros

MODE_FINDING, MODE_TRACING, MODE_DECLARED = 1, 2, 4   # plume_msgs/TracerStatus MODE_*


def _short_mission(tmp_path: pathlib.Path) -> pathlib.Path:
    """The shipped mission, its robots 6 m further upwind (7 m from the source), shorter."""
    document = yaml.safe_load((ROOT / 'config' / 'missions' /
                               'supervisor_offplume5.yaml').read_text())
    mission = document['mission']
    mission['duration'] = 200.0
    mission['record']['segment_duration'] = 5.0
    for robot in mission['robots']:
        robot['start']['x'] += 6.0
    path = tmp_path / 'supervisor_offplume5.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def _modes(bag: pathlib.Path):
    """Return robot -> the sequence of distinct consecutive modes in its tracer/status."""
    from rosbags.highlevel import AnyReader

    from plume_bringup.recorder import segment_paths
    modes = {}
    with AnyReader(segment_paths(bag)) as reader:
        connections = [c for c in reader.connections if c.topic.endswith('/tracer/status')]
        for connection, _, raw in reader.messages(connections=connections):
            msg = reader.deserialize(raw, connection.msgtype)
            seq = modes.setdefault(msg.robot_id, [])
            if not seq or seq[-1] != msg.mode:
                seq.append(int(msg.mode))
    return modes


def test_offplume_mission_finds_traces_and_declares_in_the_graph(ros_env, tmp_path):
    """finding -> tracing -> declared, recorded in tracer/status; exit 0, source declared."""
    summary_path = tmp_path / 'summary.json'
    proc = subprocess.Popen(
        [sys.executable, '-m', 'plume_bringup.launcher', str(_short_mission(tmp_path)),
         '--bag-dir', str(tmp_path / 'bags'), '--json', str(summary_path),
         '--progress-period', '0'], env=ros_env, stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=600)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, out
    summary = json.loads(summary_path.read_text())
    assert summary['reason'] == 'source declared', summary
    modes = _modes(pathlib.Path(summary['bag']))
    assert sorted(modes) == ['k1', 'k2', 'k3', 'k4', 'k5'], modes
    for robot, seq in modes.items():
        assert MODE_FINDING in seq and MODE_TRACING in seq[seq.index(MODE_FINDING):], \
            (robot, seq)
    declared = [r for r, seq in modes.items() if seq[-1] == MODE_DECLARED]
    assert declared, modes
    for robot in declared:
        seq = modes[robot]
        assert seq.index(MODE_FINDING) < seq.index(MODE_TRACING) < seq.index(MODE_DECLARED)

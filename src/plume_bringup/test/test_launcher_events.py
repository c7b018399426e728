"""plume-launch applies a mission's controller events in the graph: a set_mode request to one
tracer and a silenced robot whose nodes stop without failing the mission (waits on the
launcher's exit with a deadline)."""

import json
import pathlib
import re
import subprocess
import sys

import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[3]
pytestmark = pytest.mark.ros

pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')


def test_set_mode_and_silence_events_in_the_graph(ros_env, tmp_path):
    document = yaml.safe_load((ROOT / 'config' / 'missions' / 'tunnel_line3.yaml').read_text())
    # long enough for the launcher's monitor to have heard every tracer's status on a slow
    # machine (its discovery runs while the mission does; 20 s of sim time, about 10 s of
    # wall time at real-time factor 0, once missed k2 on a loaded CI machine)
    document['mission']['duration'] = 60.0
    document['mission']['events'] = [{'t': 2.0, 'set_mode': 'stopped', 'robot': 'k1'},
                                     {'t': 3.0, 'silence': 'k3'}]
    mission = tmp_path / 'events.yaml'
    mission.write_text(yaml.safe_dump(document))
    summary_path = tmp_path / 'summary.json'
    result = subprocess.run([sys.executable, '-m', 'plume_bringup.launcher', str(mission),
                             '--no-record', '--bag-dir', str(tmp_path / 'bags'), '--json',
                             str(summary_path), '--progress-period', '0'], env=ros_env,
                            capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads(summary_path.read_text())
    assert summary['reason'] == 'timeout (60 s sim time)', summary
    assert summary['silenced'] == ['k3']
    assert summary['modes']['k1'] == 'stopped' and summary['modes']['k2'] != 'stopped'
    assert any('mission.events[0]' in e and 'k1 set to stopped' in e
               for e in summary['events']), summary['events']
    assert summary['exit_codes']['robot_k3'] in (0, -2, 130)
    # the world silenced k3 on the first step at or after 3 s (steps of 32 ms: 3.008 s)
    world_log = (pathlib.Path(summary['run_dir']) / 'logs' / 'world.log').read_text()
    applied = re.search(r'mission\.events\[1\] at ([0-9.]+) s: k3 silenced', world_log)
    assert applied and 3.0 <= float(applied.group(1)) < 3.032, world_log

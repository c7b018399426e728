"""The launcher runs missions in the ROS graph, records complete bags, and leaves no process.

These start real multi-process missions (world, recorder, one robot host per robot), so they
wait on files, process exits and launcher output with deadlines, never on sleeps.
"""

import json
import os
import pathlib
import re
import signal
import subprocess
import sys

import numpy as np
import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.ros


def short_mission(tmp_path, name='tunnel_line3', duration=25.0, **changes):
    """Copy a shipped mission with a shorter duration (and other changes) into tmp_path."""
    document = yaml.safe_load((ROOT / 'config' / 'missions' / f'{name}.yaml').read_text())
    document['mission']['duration'] = duration
    document['mission']['record']['segment_duration'] = 2.0
    for key, value in changes.items():
        document['mission'][key] = value
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def launch(args, env, **kwargs):
    """Start plume-launch as a child process in its own session."""
    return subprocess.Popen([sys.executable, '-m', 'plume_bringup.launcher', *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True, **kwargs)


def descendants_alive(run_dir: pathlib.Path):
    """Return pids of processes whose command line names this run directory."""
    alive = []
    for proc in pathlib.Path('/proc').iterdir():
        if not proc.name.isdigit():
            continue
        try:
            cmdline = (proc / 'cmdline').read_bytes().replace(b'\0', b' ').decode()
        except OSError:
            continue
        if str(run_dir) in cmdline or (str(run_dir.parent) in cmdline and 'recorder' in cmdline):
            alive.append(int(proc.name))
    return alive


def read_bag(bag: pathlib.Path):
    """Open every segment with rosbags AnyReader and the mcap reader; return topic -> count."""
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader

    from plume_bringup.recorder import segment_paths
    segments = segment_paths(bag)
    assert segments, f'no complete segment in {bag}'
    counts = {}
    with AnyReader(segments) as reader:
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)   # every type decodes
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    mcap_total, schemas = 0, set()
    for segment in segments:
        with open(next(segment.glob('*.mcap')), 'rb') as handle:
            reader = make_reader(handle)
            assert reader.get_header().profile == 'ros2'
            schemas |= {s.name for s in reader.get_summary().schemas.values()}
            mcap_total += sum(1 for _ in reader.iter_messages())
    assert mcap_total == sum(counts.values())
    assert 'plume_msgs/msg/TracerStatus' in schemas, sorted(schemas)
    return counts


def test_mission_runs_to_completion_and_records(ros_env, tmp_path):
    """A short tracer mission ends on its timeout with a bag holding every mission topic."""
    mission = short_mission(tmp_path)
    summary_path = tmp_path / 'summary.json'
    proc = launch([str(mission), '--bag-dir', str(tmp_path / 'bags'), '--json',
                   str(summary_path), '--progress-period', '0'], ros_env)
    out, _ = proc.communicate(timeout=240)
    assert proc.returncode == 0, out
    summary = json.loads(summary_path.read_text())
    assert summary['reason'].startswith('timeout')
    assert summary['sim_time'] >= 25.0
    assert summary['exit_codes'] and all(c == 0 for c in summary['exit_codes'].values()), out
    counts = read_bag(pathlib.Path(summary['bag']))
    for topic in ['/clock', '/world/info', '/formation/share', '/k1/ground_truth/odom',
                  '/k1/wind', '/k1/odour', '/k1/range_bearing', '/k1/cmd_vel',
                  '/k1/tracer/status', '/k3/tracer/status']:
        assert counts.get(topic, 0) > 0, f'{topic} missing from the bag: {sorted(counts)}'
    assert not descendants_alive(pathlib.Path(summary['run_dir']))


def test_sigint_mid_mission_leaves_complete_bag_and_no_process(ros_env, tmp_path):
    """SIGINT to the launcher mid-mission: exit 130, every segment complete, nothing left."""
    mission = short_mission(tmp_path, duration=600.0)
    proc = launch([str(mission), '--bag-dir', str(tmp_path / 'bags'), '--progress-period',
                   '0.5', '--real-time-factor', '2.0'], ros_env)
    lines = []
    for line in proc.stdout:                       # wait for progress past 10 s sim time
        lines.append(line)
        match = re.match(r'\[plume-launch\] t_sim=\s*([0-9.]+)', line)
        if match and float(match.group(1)) > 10.0:
            break
    else:
        pytest.fail('launcher ended before reaching 10 s sim time:\n' + ''.join(lines))
    os.killpg(proc.pid, signal.SIGINT)
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 130, ''.join(lines) + out
    run_dir = next((tmp_path / 'bags').iterdir())
    counts = read_bag(run_dir / 'bag')
    assert counts.get('/k1/tracer/status', 0) > 0
    assert not [p for p in (run_dir / 'bag').glob('segment_*')
                if not (p / 'metadata.yaml').exists()], 'an unfinished segment was left'
    assert not descendants_alive(run_dir)


def test_robot_killed_mid_mission_the_rest_reach_the_source(ros_env, tmp_path):
    """SIGKILL of one robot's host after 30 s of sim time (on_robot_exit: continue, the
    default): the launcher reports it, the others drop its edges and still reach the source,
    and the summary and the analysis name the lost robot."""
    from plume_bringup.analyze import analyse
    summary_path = tmp_path / 'summary.json'
    proc = launch(['tunnel_rectangle5', '--bag-dir', str(tmp_path / 'bags'), '--json',
                   str(summary_path), '--progress-period', '0.5'], ros_env)
    lines, killed = [], None
    for line in proc.stdout:
        lines.append(line)
        match = re.match(r'\[plume-launch\] t_sim=\s*([0-9.]+)', line)
        # 30 s of sim time (about 15 s of wall time): the monitor has heard k5's controller
        if match and float(match.group(1)) > 30.0 and 'mode=tracing' in line:
            run_dir = next((tmp_path / 'bags').iterdir())
            hosts = [pid for pid in descendants_alive(run_dir)
                     if b'__ns:=/k5' in pathlib.Path(f'/proc/{pid}/cmdline').read_bytes()]
            assert hosts, 'no process of k5 found'
            for pid in hosts:
                os.kill(pid, signal.SIGKILL)
            killed = hosts
            break
    else:
        pytest.fail('launcher ended before 30 s of sim time:\n' + ''.join(lines))
    out, _ = proc.communicate(timeout=600)
    out = ''.join(lines) + out
    assert killed and proc.returncode == 0, out
    assert 'robot k5 exited' in out and 'goes on without it' in out
    summary = json.loads(summary_path.read_text())
    assert summary['reason'] == 'centroid reached the source', summary
    assert [lost['robot'] for lost in summary['robots_lost']] == ['k5']
    assert summary['robots_lost'][0]['sim_time'] > 30.0
    result = analyse(pathlib.Path(summary['bag']), plots=False)
    assert result['success'], result
    assert not descendants_alive(pathlib.Path(summary['run_dir']))


def test_dead_child_is_reported_and_the_rest_stopped(ros_env, tmp_path):
    """A robot whose node cannot start makes the launcher print its log and exit 3."""
    mission = short_mission(tmp_path, duration=600.0)
    document = yaml.safe_load(mission.read_text())
    # An invalid gain: the tracer node rejects it at start-up and its process exits.
    document['mission']['robots'][1]['params'] = {'max_filter_samples': -4}
    mission.write_text(yaml.safe_dump(document))
    proc = launch([str(mission), '--bag-dir', str(tmp_path / 'bags'), '--progress-period',
                   '0'], ros_env)
    out, _ = proc.communicate(timeout=180)
    assert proc.returncode == 3, out
    assert 'child robot_k2 exited' in out
    assert 'max_filter_samples' in out           # the tail of the child's log names the field
    run_dir = next((tmp_path / 'bags').iterdir())
    assert not descendants_alive(run_dir)


@pytest.mark.parametrize('change, words', [
    (lambda m: m['robots'][0].update(platfrom='khepera3'), 'mission.robots[0].platfrom'),
    (lambda m: m['robots'][0].update(drivers={'odour': 'serial'},
                                     hardware={'odour': {'port': '/dev/nonexistent_tty'}}),
     'mission.robots[0].hardware.odour.port: cannot open serial port'),
])
def test_bad_mission_exits_before_starting(ros_env, tmp_path, change, words):
    """A malformed mission names the file and field, exits 2 and starts nothing."""
    mission = short_mission(tmp_path)
    document = yaml.safe_load(mission.read_text())
    change(document['mission'])
    mission.write_text(yaml.safe_dump(document))
    result = subprocess.run([sys.executable, '-m', 'plume_bringup.launcher', str(mission),
                             '--bag-dir', str(tmp_path / 'bags')], env=ros_env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert str(mission) in result.stderr and words in result.stderr
    assert not (tmp_path / 'bags').exists()


def test_unknown_robot_for_vehicle_mode(ros_env, tmp_path):
    """--robot with a name not in the mission is a configuration error."""
    result = subprocess.run([sys.executable, '-m', 'plume_bringup.launcher',
                             str(short_mission(tmp_path)), '--robot', 'k9'], env=ros_env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and '--robot k9: no such robot' in result.stderr


@pytest.mark.parametrize('name, reason', [
    ('tunnel_line3', 'centroid reached the source'),
    ('finding_tracing_declaration', 'source declared'),
])
def test_quick_mission_runs_to_completion(ros_env, tmp_path, name, reason):
    """Shipped quick missions end on their own condition, with a bag the analysis reads."""
    from plume_bringup.analyze import analyse
    summary_path = tmp_path / 'summary.json'
    proc = launch([name, '--bag-dir', str(tmp_path / 'bags'), '--json', str(summary_path),
                   '--progress-period', '0'], ros_env)
    out, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, out
    summary = json.loads(summary_path.read_text())
    assert summary['reason'] == reason, summary
    result = analyse(pathlib.Path(summary['bag']), plots=False)
    assert result['eps_m'] < 0.25, result
    # REP 105: every frame of every stamped message reaches map through /tf and /tf_static
    from plume_bringup.tf_check import check_bag
    assert check_bag(pathlib.Path(summary['bag'])) == []
    if name == 'finding_tracing_declaration':
        assert result['source_declared']
        assert 'declared' in summary['modes'].values()     # the first robot to declare ends it
    else:
        assert result['success'] and result['alpha_pct'] < 1.0, result


def test_awkward_paths_are_written_exactly_where_asked(ros_env, tmp_path):
    """Spaces, '#', ':', a newline and '../' in the mission path, --bag-dir and --json.

    Every path reaches the nodes through parameter files (a `-p bag_path:=...` string is
    parsed as YAML by rcl and would be cut at ' #'), so the bag, the logs (rcl's included,
    ROS_LOG_DIR) and the summary land exactly where asked, and the summary names them.
    """
    from plume_bringup.bagfiles import segment_paths
    awkward = tmp_path / 'a b #c: d\ne'
    awkward.mkdir()
    mission = short_mission(awkward, duration=4.0)
    bag_dir = awkward / '..' / 'runs #1: x'
    summary_path = awkward / 'sum mary #.json'
    proc = launch([str(mission), '--bag-dir', str(bag_dir), '--json', str(summary_path),
                   '--progress-period', '0'], ros_env)
    out, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0, out
    summary = json.loads(summary_path.read_text())
    bag = pathlib.Path(summary['bag'])
    run_dirs = list((tmp_path / 'runs #1: x').iterdir())
    assert len(run_dirs) == 1 and bag.parent.samefile(run_dirs[0])
    assert segment_paths(bag), 'no bag segment where the summary says'
    logs = run_dirs[0] / 'logs'
    assert list((logs / 'ros').glob('*.log')), 'rcl logs are not in the run directory'
    assert not list(tmp_path.glob('a b*/tunnel_line3_*')), 'a run directory outside --bag-dir'


def _free_port() -> int:
    import socket
    with socket.socket() as sock:
        sock.bind(('127.0.0.1', 0))
        return sock.getsockname()[1]


def test_foxglove_client_receives_and_decodes_a_running_mission(ros_env, tmp_path):
    """--foxglove: a WebSocket client sees the odour and status topics advertised with their
    ros2msg schemas, subscribes, and decodes CDR messages with the advertised schema alone."""
    import struct
    import time

    from mcap_ros2._dynamic import generate_dynamic
    from websockets.sync.client import connect

    from plume_bringup.testing import wait_until
    port = _free_port()
    # the mission must outlast the client's deadline: it does not end when the team reaches
    # the source (on a loaded machine that came first, and closed the bridge)
    mission = short_mission(tmp_path, duration=400.0,
                            end={'source_declared': True, 'reach_source_x': False})
    proc = launch([str(mission), '--bag-dir',
                   str(tmp_path / 'bags'), '--foxglove', str(port), '--real-time-factor', '1',
                   '--progress-period', '0'], ros_env)
    wanted = {'/k1/odour': 'plume_msgs/msg/OdourReading',
              '/k1/tracer/status': 'plume_msgs/msg/TracerStatus'}
    channels, decoded = {}, {}
    try:
        deadline = time.monotonic() + 180
        opened = []

        def bridge_accepts():             # the bridge starts with the mission: retry connecting
            assert proc.poll() is None, 'the mission ended before the bridge accepted'
            try:
                opened.append(connect(f'ws://127.0.0.1:{port}',
                                      subprotocols=['foxglove.sdk.v1'], open_timeout=5))
            except OSError:
                return False
            return True
        wait_until(bridge_accepts, 180.0, 'the Foxglove bridge to accept a client', step=0.2)
        ws = opened[0]
        with ws:
            subscribed = {}
            from plume_bringup.foxglove_layout import layout_paths
            from plume_bringup.mission import load_mission
            shown = {topic for topic, _ in layout_paths(load_mission(mission))}
            # until both are decoded and every topic the layout shows has been advertised
            while len(decoded) < len(wanted) or not shown <= set(channels):
                left = deadline - time.monotonic()
                assert left > 0, (f'decoded {sorted(decoded)} of {sorted(wanted)}; advertised '
                                  f'{len(channels)} channels, subscribed {sorted(subscribed)}')
                frame = ws.recv(timeout=left)
                if isinstance(frame, str):
                    message = json.loads(frame)
                    for channel in message.get('channels', []):
                        channels[channel['topic']] = channel
                    missing = [t for t in wanted if t in channels and t not in subscribed]
                    if missing:
                        for topic in missing:
                            subscribed[topic] = len(subscribed) + 1
                        ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                            {'id': subscribed[t], 'channelId': channels[t]['id']}
                            for t in missing]}))
                    continue
                opcode, subscription, log_time = struct.unpack_from('<BIQ', frame)
                assert opcode == 1
                topic = next(t for t, i in subscribed.items() if i == subscription)
                channel = channels[topic]
                decode = generate_dynamic(channel['schemaName'], channel['schema'])
                decoded[topic] = (log_time, decode[channel['schemaName']](frame[13:]))
    finally:
        proc.send_signal(2)
        out, _ = proc.communicate(timeout=120)
    for topic, type_name in wanted.items():
        channel = channels[topic]
        assert channel['schemaName'] == type_name and channel['encoding'] == 'cdr'
        assert channel['schemaEncoding'] == 'ros2msg'
    odour = decoded['/k1/odour'][1]
    assert odour.robot_id == 'k1' and odour.header.frame_id.startswith('k1/')
    assert decoded['/k1/tracer/status'][1].robot_id == 'k1'
    assert decoded['/k1/odour'][0] > 0                  # sim-time log times, as in the bags
    assert proc.returncode == 130, out
    # every topic and field the mission's Foxglove layout plots is one the bridge advertised
    from plume_bringup.topics import message_class
    for topic, field in layout_paths(load_mission(mission)):
        assert topic in channels, f'layout topic {topic} not advertised'
        if field:
            cls = message_class(channels[topic]['schemaName'])
            assert field.split('.')[0] in cls.get_fields_and_field_types(), (topic, field)


def test_emulated_hardware_drivers_in_a_simulated_mission(ros_env, tmp_path):
    """``--driver odour=emulated --driver wind=emulated``: k2 runs the serial drivers against
    emulated boards on ptys fed by the world; their readings reach the bag and the tracer."""
    from rosbags.highlevel import AnyReader

    from plume_bringup.recorder import segment_paths
    mission = short_mission(tmp_path, duration=30.0)
    summary_path = tmp_path / 'summary.json'
    proc = launch([str(mission), '--bag-dir', str(tmp_path / 'bags'), '--json',
                   str(summary_path), '--progress-period', '0',
                   '--driver', 'odour=emulated', '--driver', 'wind=emulated'], ros_env)
    out, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0, out
    summary = json.loads(summary_path.read_text())
    odour, wind, statuses = [], [], []
    with AnyReader(segment_paths(pathlib.Path(summary['bag']))) as reader:
        wanted = [c for c in reader.connections
                  if c.topic in ('/k2/odour', '/k2/wind', '/diagnostics')]
        for connection, _, raw in reader.messages(connections=wanted):
            msg = reader.deserialize(raw, connection.msgtype)
            if connection.topic == '/k2/odour':
                odour.append(msg)
            elif connection.topic == '/k2/wind':
                wind.append(msg)
            else:
                statuses += [s for s in msg.status if s.name.startswith('k2/')]
    assert len(odour) > 100 and len(wind) > 50, (len(odour), len(wind))
    assert {m.technology for m in odour} == {1}, 'k2 odour must come from the MOX driver'
    assert max(m.value for m in odour) > 1.0      # the emulated board saw the plume
    from plume_bringup.launcher import EMULATED_COUNTS_PER_UNIT
    assert max(m.raw for m in odour) < 65535 / EMULATED_COUNTS_PER_UNIT   # not saturated
    directions = [m.direction for m in wind[len(wind) // 2:]]
    # the tunnel wind blows to -x; robots face upwind (+x), so it comes from ahead (~0 rad)
    assert float(np.mean(np.cos(directions))) > 0.8, directions[:10]
    names = {s.name for s in statuses}
    assert any('odour' in n for n in names) and any('wind' in n for n in names), names
    run_dir = pathlib.Path(summary['run_dir'])
    assert (run_dir / 'devices' / 'k2_wind.cal').exists()
    assert not descendants_alive(run_dir)

"""A fleet over real network interfaces: two Linux network namespaces joined by a veth pair.

Namespace A runs the world, the recorder and robots k1 and k2 (``plume-launch MISSION
--remote k3 --discovery-range SUBNET``); namespace B runs k3 as on a vehicle (``plume-launch
MISSION --robot k3 --sim-time --discovery-range SUBNET``), with one domain id. Fast DDS is
restricted to UDPv4 (``FASTDDS_BUILTIN_TRANSPORTS``) so that no sample can take the shared
memory shortcut between the namespaces: everything k3 hears and says crosses the veth.

The test needs root, ``ip`` and ``tcpdump``, and skips with the reason otherwise. It asserts
that discovery and data cross the veth, that the mission completes, that the bag in A holds
k3's topics, and that no packet of the test reaches any interface of the host outside the
two namespaces. It removes its namespaces even when it fails.
"""

import json
import os
import pathlib
import shutil
import subprocess
import sys
import uuid

import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
SUBNET = '10.231.{}.{}'


def _run(*args, check=True):
    return subprocess.run(list(args), capture_output=True, text=True, check=check, timeout=30)


def _why_not() -> str:
    if os.geteuid() != 0:
        return 'needs root to create network namespaces'
    for tool in ('ip', 'tcpdump'):
        if shutil.which(tool) is None:
            return f'needs {tool}'
    probe = f'plume_probe_{uuid.uuid4().hex[:6]}'
    result = _run('ip', 'netns', 'add', probe, check=False)
    if result.returncode != 0:
        return f'cannot create a network namespace: {result.stderr.strip()}'
    _run('ip', 'netns', 'del', probe, check=False)
    return ''


REASON = _why_not()
pytestmark = pytest.mark.skipif(bool(REASON), reason=REASON or 'ok')


@pytest.fixture
def namespaces():
    """Two namespaces A and B joined by a veth pair on a /24; yields (a, b, ip_a, ip_b)."""
    tag = uuid.uuid4().hex[:6]
    a, b = f'plume_a_{tag}', f'plume_b_{tag}'
    third = int(tag[:2], 16) % 200 + 20
    ip_a, ip_b = SUBNET.format(third, 1), SUBNET.format(third, 2)
    veth_a, veth_b = f'pva{tag}', f'pvb{tag}'
    try:
        _run('ip', 'netns', 'add', a)
        _run('ip', 'netns', 'add', b)
        _run('ip', 'link', 'add', veth_a, 'type', 'veth', 'peer', 'name', veth_b)
        _run('ip', 'link', 'set', veth_a, 'netns', a)
        _run('ip', 'link', 'set', veth_b, 'netns', b)
        for ns, dev, ip in ((a, veth_a, ip_a), (b, veth_b, ip_b)):
            _run('ip', '-n', ns, 'link', 'set', 'lo', 'up')
            _run('ip', '-n', ns, 'addr', 'add', f'{ip}/24', 'dev', dev)
            _run('ip', '-n', ns, 'link', 'set', dev, 'up', 'multicast', 'on')
            # DDS discovery is multicast: route it over the veth (there is no default route)
            _run('ip', '-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', dev)
        yield a, b, ip_a, ip_b, veth_a
    finally:
        for ns in (a, b):
            # processes left inside (a failed test) would keep the namespace alive
            pids = _run('ip', 'netns', 'pids', ns, check=False).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), 9)
                except (ProcessLookupError, ValueError):
                    pass
            _run('ip', 'netns', 'del', ns, check=False)    # also removes the veth pair


def _env(ros_env):
    env = dict(ros_env)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SUBNET'
    env['FASTDDS_BUILTIN_TRANSPORTS'] = 'UDPv4'
    return env


def _capture(args, path):
    """Start tcpdump; return the process once it listens (its 'listening on' line)."""
    log = open(path.with_suffix('.log'), 'w')
    proc = subprocess.Popen(['tcpdump', '-n', '-U', '-w', str(path), *args], stdout=log,
                            stderr=subprocess.STDOUT)
    from plume_bringup.testing import wait_until
    wait_until(lambda: proc.poll() is not None or
               'listening on' in path.with_suffix('.log').read_text(), 15, 'tcpdump to listen')
    assert proc.poll() is None, path.with_suffix('.log').read_text()
    return proc, log


def _stop(proc):
    """End a child: SIGINT (its process group when it leads one), then SIGKILL after 30 s."""
    import signal

    def send(number):
        try:
            if os.getpgid(proc.pid) == proc.pid:
                os.killpg(proc.pid, number)
            else:
                proc.send_signal(number)
        except ProcessLookupError:
            pass

    if proc.poll() is not None:
        return
    send(signal.SIGINT)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        send(signal.SIGKILL)
        proc.wait(timeout=10)


def _count(path):
    result = _run('tcpdump', '-n', '-r', str(path), check=False)
    return len([line for line in result.stdout.splitlines() if line.strip()])


def test_three_robots_across_a_veth_pair(namespaces, ros_env, tmp_path):
    a, b, ip_a, ip_b, veth_a = namespaces
    env = _env(ros_env)
    mission = yaml.safe_load((ROOT / 'config' / 'missions' / 'tunnel_line3.yaml').read_text())
    mission['mission']['duration'] = 15.0
    mission['mission']['record']['segment_duration'] = 5.0
    path = tmp_path / 'fleet.yaml'
    path.write_text(yaml.safe_dump(mission))
    # packets of the test anywhere on the host outside the namespaces: the test subnet, or
    # this domain's DDS ports (7400 + 250 D ... + 249) on a non-loopback address
    host_pcap, veth_pcap = tmp_path / 'host.pcap', tmp_path / 'veth.pcap'
    subnet = '.'.join(ip_a.split('.')[:3]) + '.0/24'
    low = 7400 + 250 * int(env['ROS_DOMAIN_ID'])
    summary = tmp_path / 'summary.json'
    launcher = [sys.executable, '-m', 'plume_bringup.launcher', str(path),
                '--discovery-range', 'SUBNET', '--progress-period', '0']
    procs, logs = [], []
    out = vehicle_out = ''
    try:
        host, host_log = _capture(['-i', 'any', f'net {subnet} or (udp portrange '
                                   f'{low}-{low + 249} and not net 127.0.0.0/8)'], host_pcap)
        procs.append(host)
        logs.append(host_log)
        procs.append(subprocess.Popen(
            ['ip', 'netns', 'exec', a, 'tcpdump', '-n', '-U', '-i', veth_a, '-w',
             str(veth_pcap), 'udp'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        world = subprocess.Popen(['ip', 'netns', 'exec', a, *launcher, '--remote', 'k3',
                                  '--bag-dir', str(tmp_path / 'a'), '--json', str(summary)],
                                 env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                 text=True, start_new_session=True)
        procs.append(world)
        vehicle = subprocess.Popen(['ip', 'netns', 'exec', b, *launcher, '--robot', 'k3',
                                    '--sim-time', '--bag-dir', str(tmp_path / 'b'),
                                    '--no-record'],
                                   env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                   text=True, start_new_session=True)
        procs.append(vehicle)
        out, _ = world.communicate(timeout=300)
        vehicle.send_signal(2)         # a vehicle on sim time waits for Ctrl-C
        vehicle_out, _ = vehicle.communicate(timeout=60)
    finally:
        for proc in reversed(procs):
            _stop(proc)
        for log in logs:
            log.close()
    assert world.returncode == 0, f'{out}\n--- vehicle:\n{vehicle_out}'
    result = json.loads(summary.read_text())
    assert result['reason'].startswith(('timeout', 'centroid reached')), result
    assert set(result['modes']) == {'k1', 'k2', 'k3'}, result
    from plume_bringup.analyze import read_run
    data = read_run(pathlib.Path(result["bag"]))
    assert 'k3' in data['tracer'] and len(data['tracer']['k3']) > 10, \
        'the bag in A lacks the status of k3 (running in B)'
    assert 'k3' in data['odom'], 'the bag in A lacks k3 (simulated in A, driven from B)'
    assert _count(veth_pcap) > 100, 'no DDS traffic crossed the veth'
    assert _count(host_pcap) == 0, 'packets of the fleet left the namespaces'

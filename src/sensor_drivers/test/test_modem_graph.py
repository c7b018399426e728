"""Simulated modems through the real world node's acoustic medium: a follower's ranging
request reaches the leader's modem, the world's transponder reply (armed by the leader's
``KIND_RANGE_REPLY``) comes back, and ``modem/range`` is the vehicles' distance."""

import math
import time

import pytest

rclpy = pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')
pytest.importorskip('plume_sim.world_node')
pytest.importorskip('plume_bringup.robot_host')

from plume_bringup.testing import spin_until, start_process, stop_process  # noqa: E402
from plume_common.payload import encode_reply  # noqa: E402
from plume_msgs.msg import AcousticFrame, AcousticRange  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from sensor_drivers.nodes.common import RELIABLE_QOS  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_sim_modems_range_through_the_world(rclpy_context, ros_env, tmp_path):
    distance = 50.0
    world = start_process(
        ['-m', 'plume_sim.world_node', '--ros-args', '-p', 'scenario:=lagoon',
         '-p', f'robots:=["sd_auv medusa 100.0 90.0 -1.0 0.0", '
               f'"sd_leader medusa {100.0 + distance} 90.0 -1.0 0.0"]',
         '-p', 'seed:=2', '-p', 'real_time_factor:=4.0'],
        ros_env, str(tmp_path / 'world.log'))
    hosts = [start_process(
        ['-m', 'plume_bringup.robot_host', '--nodes', 'sensor_drivers.nodes.sim_modem_node',
         '--ros-args', '-r', f'__ns:=/{name}', '-p', 'use_sim_time:=true',
         '-p', f'robot_id:={name}'], ros_env, str(tmp_path / f'{name}.log'))
        for name in ('sd_auv', 'sd_leader')]
    node = rclpy.create_node('operator', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    follower_tx = node.create_publisher(AcousticFrame, '/sd_auv/modem/tx', RELIABLE_QOS)
    leader_tx = node.create_publisher(AcousticFrame, '/sd_leader/modem/tx', RELIABLE_QOS)
    ranges, heard = [], []
    node.create_subscription(AcousticRange, '/sd_auv/modem/range', ranges.append, RELIABLE_QOS)
    node.create_subscription(AcousticFrame, '/sd_leader/modem/rx', heard.append, RELIABLE_QOS)
    reply = encode_reply(0, 1.25)
    try:
        assert spin_until(executor, lambda: follower_tx.get_subscription_count() >= 1 and
                          leader_tx.get_subscription_count() >= 1, 30.0)
        # one request at a time until three ranges came back; the leader re-arms its reply
        # (as a leader does whenever its heading changes): an arm published before the
        # world matched the modem's /world/acoustic_tx publisher is lost (volatile QoS)
        last = {'sent': -math.inf, 'ranges': 0}

        def three_ranges():
            now = time.monotonic()
            # a new request once the previous one was answered, or after 2 s of wall time
            # (frames published before the world matched the modem's publisher are lost)
            if len(ranges) > last['ranges'] or now - last['sent'] > 2.0:
                leader_tx.publish(AcousticFrame(destination_id='sd_auv', kind=1,
                                                payload=list(reply)))
                follower_tx.publish(AcousticFrame(destination_id='sd_leader', kind=0,
                                                  payload=[0x21, 0x3C, 0x00, 0x05]))
                last.update(sent=now, ranges=len(ranges))
            return len(ranges) >= 3 and any(m.has_heading for m in ranges)
        ok = spin_until(executor, three_ranges, 60.0)
        logs = '\n'.join(f'--- {p.name}\n{p.read_text()[-1500:]}' for p in tmp_path.glob('*.log'))
        assert ok, f'{len(ranges)} ranges, {len(heard)} frames at the leader\n{logs}'
        assert heard and heard[0].source_id == 'sd_auv' and heard[0].kind == 0
        for msg in ranges:
            # one leg of the world's 0.2 m two-way noise (sqrt 2), plus rare multipath outliers
            assert msg.range == pytest.approx(distance, abs=3.0) or msg.range > distance
            assert msg.responder_id == 'sd_leader'
        with_heading = [m for m in ranges if m.has_heading]
        assert with_heading[0].responder_heading == pytest.approx(1.25, abs=2 * math.pi / 256)
        assert list(with_heading[0].payload) == list(reply)
        assert min(abs(m.range - distance) for m in ranges) < 1.0
    finally:
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown()
        for host in hosts:
            stop_process(host)
        stop_process(world)

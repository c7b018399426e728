"""plume-run: one mission file run headless on the graph's own parts, deterministic per seed."""

import json
import math
import subprocess
import sys

import pytest

from plume_bringup import params, runner


def test_parameter_keys_match_like_rcl():
    assert params.key_matches('/**', '/k1', 'tracer')
    assert params.key_matches('/**/odour_driver', '/k1', 'odour_driver')
    assert not params.key_matches('/**/odour_driver', '/k1', 'wind_driver')
    assert params.key_matches('/k1/tracer', '/k1', 'tracer')
    assert not params.key_matches('/k2/tracer', '/k1', 'tracer')
    assert params.key_matches('tracer', '', 'tracer')          # no slash: root namespace
    assert not params.key_matches('tracer', '/k1', 'tracer')
    assert params.key_matches('/*/tracer', '/k1', 'tracer')


def test_later_parameter_files_override_earlier_ones():
    first = {'/**': {'ros__parameters': {'rate': 10.0, 'sigma_axis': 0.1}}}
    second = {'/**/wind_driver': {'ros__parameters': {'rate': 5.0}}}
    assert params.node_parameters([first, second], '/k1', 'wind_driver') == \
        {'rate': 5.0, 'sigma_axis': 0.1}
    assert params.node_parameters([second, first], '/k1', 'wind_driver')['rate'] == 10.0


def test_tracer_mission_reaches_the_source_and_is_reproducible():
    first = runner.run_mission('tunnel_line3', seed=1)
    again = runner.run_mission('tunnel_line3', seed=1)
    other = runner.run_mission('tunnel_line3', seed=2)
    assert first['reason'] == 'centroid reached the source'
    assert first['success'] and first['eps_m'] < 0.25
    assert 0.0 <= first['alpha_pct'] < 5.0
    assert (first['alpha_pct'], first['eps_m']) == (again['alpha_pct'], again['eps_m'])
    assert (first['alpha_pct'], first['eps_m']) != (other['alpha_pct'], other['eps_m'])


def test_rigs_and_controllers_are_configured_from_the_parameter_files():
    mission = runner.load_mission('tunnel_line3', check_ports=False,
                                  overrides={'robots.k2.params.odour_driver.gain': 3.0})
    run = runner.HeadlessMission(mission, 1)
    k1, k2 = run.by_name['k1'], run.by_name['k2']
    assert k1.rigs['wind'].params.sigma_direction == pytest.approx(0.11)   # drivers_tunnel
    assert k1.rigs['range_bearing'].period == pytest.approx(0.2)           # 5 Hz boards
    assert k1.rigs['odour'].params.gain == 1.0 and k2.rigs['odour'].params.gain == 3.0
    assert k1.controller.core.params.centring_gain == 1000.0       # tracer_tunnel_replica
    assert k1.seed == 1 + 1000 and k2.seed == 1 + 2000                     # the launcher's


def test_follower_statistics_are_true_errors_next_to_the_followers_estimates():
    result = runner.run_mission('lawnmower_full', seed=1, overrides={'duration': 200.0})
    biased = runner.run_mission('lawnmower_full', seed=1, overrides={
        'duration': 200.0, 'robots.auv.params.modem_driver.sound_speed': 1550.0})
    stats, wrong = result['followers']['auv'], biased['followers']['auv']
    assert result['reason'].startswith('timeout')
    assert stats['est_samples'] > 100 and abs(stats['eps_mean_m']) < 0.2
    # a modem converting with a 3 % high sound speed: the follower believes it holds d
    # (its own estimate barely moves) while it truly sits about 3 % of 13 m too close
    assert abs(wrong['est_eps_mean_m'] - stats['est_eps_mean_m']) < 0.1
    assert wrong['eps_mean_m'] - stats['eps_mean_m'] == pytest.approx(-0.4, abs=0.15)


def test_events_apply_headless():
    result = runner.run_mission('tunnel_line3', seed=1, keep=True, overrides={
        'duration': 20.0, 'events': [{'t': 5.0, 'silence': 'k3'},
                                     {'t': 8.0, 'set_mode': 'stopped'}]})
    run = result['_run']
    assert run.by_name['k3'].silent
    assert {s.controller.mode for s in run.stacks if not s.silent} == {5}
    assert len(run.log) == 2


def test_cli_prints_the_machine_readable_lines_and_names_a_bad_field(tmp_path):
    out = tmp_path / 'r.json'
    done = subprocess.run([sys.executable, '-m', 'plume_bringup.runner', 'tunnel_line3',
                           '--headless', '--seed', '1', '--set', 'duration=30',
                           '--json', str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[-2].startswith('alpha: ') and lines[-1].startswith('eps_m: ')
    assert json.loads(out.read_text())['reason'].startswith('timeout')
    bad = subprocess.run([sys.executable, '-m', 'plume_bringup.runner', 'tunnel_line3',
                          '--headless', '--set', 'world.overrides.wind_sped=1'],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and 'mission.world.overrides' in bad.stderr


def test_headless_runner_never_imports_ros():
    code = ('import sys, plume_bringup.runner; '
            'sys.exit(1 if "rclpy" in sys.modules else 0)')
    assert subprocess.run([sys.executable, '-c', code], timeout=60).returncode == 0


def test_drop_delays_count_cycles_from_the_silence():
    """k5 silenced at 60 s: dropped at 60.2 s (3rd cycle of 0.1 s) by one mate, never by one."""
    out = runner.drop_delays({'k5': 60.0}, {'k1': ([(12.0, 'k5'), (60.2, 'k5')], 0.1),
                                            'k2': ([(60.4, 'k4')], 0.1),
                                            'k3': (None, 0.1)})  # the thesis's rule: not counted
    assert out['drop_cycles'] == {'k1:k5': 3, 'k2:k5': math.inf}
    assert out['drop_cycles_max'] == 3 and out['dropped_all'] is False
    both = runner.drop_delays({'k5': 60.0}, {'k1': ([(60.2, 'k5')], 0.1),
                                             'k2': ([(60.05, 'k5')], 0.1)})
    assert both['drop_cycles_max'] == 3 and both['dropped_all'] is True
    none = runner.drop_delays({'k5': 60.0}, {'k1': (None, 0.1)})
    assert none['drop_cycles_max'] is None and none['dropped_all'] is None

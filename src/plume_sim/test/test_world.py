"""World assembly, scenarios, headless runner, freshwater field and flows."""

import math

import numpy as np
import pytest

from plume_sim.core import scenarios
from plume_sim.core.flow import GriddedFlow, MeanderingFlow, make_flow
from plume_sim.core.freshwater import (AnalyticFreshwaterPlume, GriddedSalinity,
                                       half_normal_salinity_noise)
from plume_sim.core.headless import HeadlessRunner
from plume_sim.core.plume import concentration_from_filaments
from plume_sim.core.world import World

FIVE = [{'name': f'k{i}', 'platform': 'khepera4',
         'start': {'x': 0.7, 'y': 1.4 + 0.25 * i, 'z': 0.0, 'yaw': 0.0}} for i in range(5)]


def test_every_scenario_builds_and_steps():
    """All thesis scenarios build a world that steps, with the source inside the arena."""
    for name in scenarios.SCENARIOS:
        world = World.from_config({'scenario': name}, [], seed=1)
        lo, hi = world.arena
        assert np.all(world.source_position >= lo) and np.all(world.source_position <= hi)
        for _ in range(5):
            world.step()
        assert world.t == pytest.approx(5 * world.dt)


def test_scenario_geometry_matches_the_thesis():
    """Webots: 20 m x 4 m, source 1 m from the inlet, centred; tunnel: source at y = 1.9 m."""
    webots = scenarios.build('webots')
    assert webots['arena']['max'][:2] == [20.0, 4.0]
    assert webots['source']['position'] == [19.0, 2.0, 0.0]
    assert webots['flow']['velocity'] == [-1.0, 0.0, 0.0]
    tunnel = scenarios.build('wind_tunnel')
    assert tunnel['arena']['max'][0] - tunnel['source']['position'][0] == pytest.approx(0.8)
    assert tunnel['source']['position'][1] == 1.9
    assert tunnel['source']['position'][0] - tunnel['suggested_start']['x'] == pytest.approx(13)
    assert scenarios.build('wide_plume')['plume']['growth_rate'] == 1e-3
    assert scenarios.build('webots', wide_plume=True)['plume']['growth_rate'] == 1e-3
    assert scenarios.build('lagoon')['arena']['max'][:2] == [330.0, 180.0]
    fresh = scenarios.build('freshwater_plume')
    assert fresh['arena']['min'] == [0.0, 0.0, -4.0] and fresh['arena']['max'][:2] == [108, 40]
    assert scenarios.build('wind_tunnel_3d', source_height=0.5)['source']['position'][2] == 0.5


def test_unknown_override_and_scenario_are_named():
    """A typo in an override or scenario name raises ValueError naming it."""
    with pytest.raises(ValueError, match='growth_rat'):
        scenarios.build('webots', growth_rat=1e-3)
    with pytest.raises(ValueError, match='tunnel'):
        scenarios.build('tunnel')
    with pytest.raises(ValueError, match='time_step'):
        scenarios.build('webots', time_step=-1)


def test_mission_world_block_and_seed_reproducibility():
    """The mission world block builds the same world for the same seed; robots don't perturb
    the plume stream."""
    block = {'scenario': 'wind_tunnel', 'time_step': 0.032, 'overrides': {'growth_rate': 1e-3}}
    a = World.from_config(block, FIVE, seed=3)
    b = World.from_config(block, FIVE[:2], seed=3)
    c = World.from_config(block, FIVE, seed=4)
    assert a.plume.params.growth_rate == 1e-3 and a.dt == 0.032
    for _ in range(100):
        for w in (a, b, c):
            w.step()
    np.testing.assert_array_equal(a.filaments()[0], b.filaments()[0])
    assert not np.array_equal(a.filaments()[0], c.filaments()[0])


def test_world_concentration_equals_the_published_snapshot_function():
    """concentration_from_filaments on world.filaments() gives world.concentration()."""
    world = World.from_config({'scenario': 'wind_tunnel'}, FIVE, seed=1)
    for _ in range(400):
        world.step()
    points = np.array([[x, 1.9, 0.05] for x in np.linspace(5, 13.5, 50)])
    pos, width = world.filaments()
    info = world.info
    c = concentration_from_filaments(pos, width, points, info['molecules_per_filament'],
                                     info['concentration_scale'])
    np.testing.assert_allclose(world.concentration(points), c)
    assert c.max() > 0


def test_world_commands_poses_and_wheel_increments():
    """Twist commands move Kheperas; unknown robots are named; MEDUSAs take references."""
    world = World.from_config({'scenario': 'webots'}, FIVE[:1], seed=1)
    world.command_twist('k0', 0.1, 0.0)
    for _ in range(10):
        world.step()
    assert world.pose('k0')[0] == pytest.approx(0.7 + 0.1 * 0.32)
    assert world.velocity('k0')[0] == pytest.approx(0.1)
    left, right = world.wheel_increments('k0')
    assert left == pytest.approx(0.032, abs=1e-5) and right == pytest.approx(0.032, abs=1e-5)
    with pytest.raises(KeyError, match='k9'):
        world.pose('k9')
    marine = World.from_config({'scenario': 'lagoon'}, [
        {'name': 'leader_a', 'platform': 'medusa', 'start': {'x': 10, 'y': 10, 'yaw': 0}}],
        seed=1)
    marine.command_reference('leader_a', 0.5, 0.0)
    for _ in range(300):
        marine.step()
    assert marine.pose('leader_a')[0] > 12.0
    assert marine.acoustic.modems == ['leader_a']


def test_line_of_sight_is_occluded_by_a_third_robot():
    """k0 -> k2 is blocked by k1 standing between them, and free when k1 moves aside."""
    robots = [{'name': n, 'platform': 'khepera3', 'start': {'x': x, 'y': y}}
              for n, x, y in (('k0', 1.0, 1.0), ('k1', 1.5, 1.0), ('k2', 2.0, 1.0))]
    world = World.from_config({'scenario': 'webots'}, robots, seed=1)
    assert not world.line_of_sight('k0', 'k2')
    assert world.line_of_sight('k0', 'k1')
    world.vehicles['k1'].y = 1.3
    assert world.line_of_sight('k0', 'k2')


def test_headless_runner_calls_components_at_their_rates():
    """Components run at their own periods in sim time; run stops at until_t or on stop()."""
    world = World.from_config({'scenario': 'webots'}, FIVE[:1], seed=1)
    runner = HeadlessRunner(world)

    class Recorder:
        def __init__(self, period):
            self.period = period
            self.times = []

        def step(self, t, w):
            self.times.append(t)
    fast, slow = Recorder(0.1), Recorder(1.0)
    runner.add(fast)
    runner.add(slow)
    end = runner.run(10.0)
    assert end == pytest.approx(10.016, abs=0.033)
    assert len(slow.times) == 10 and len(fast.times) == 100
    assert np.all(np.diff(slow.times) > 0.95) and np.all(np.diff(slow.times) < 1.05)
    end = runner.run(100.0, stop=lambda w: w.t > 12.0)
    assert 12.0 < end < 12.1
    with pytest.raises(ValueError, match='period'):
        runner.add(object())


def test_freshwater_plume_dimensions_and_noise():
    """The mean plume's 34.98 ppt contour is ~75 m long, ~25 m wide, ~2 m deep (25.1)."""
    plume = AnalyticFreshwaterPlume((100.0, 20.0, 0.0), (-1.0, 0.0, 0.0), 0.05,
                                    np.random.default_rng(0), intermittency_std=0.0,
                                    meander_std=0.0)
    xs = np.arange(0.0, 108.0, 0.25)
    surface = plume.salinity(np.column_stack([xs, np.full_like(xs, 20.0), np.zeros_like(xs)]))
    inside = xs[surface <= 34.98]
    assert inside.max() - inside.min() == pytest.approx(75.0, abs=2.0)
    best_width = 0.0
    for x in np.arange(30.0, 100.0, 1.0):
        ys = np.arange(0.0, 40.0, 0.1)
        s = plume.salinity(np.column_stack([np.full_like(ys, x), ys, np.zeros_like(ys)]))
        if np.any(s <= 34.98):
            best_width = max(best_width, np.ptp(ys[s <= 34.98]))
    assert best_width == pytest.approx(25.0, abs=1.5)
    depths = np.arange(0.0, 4.0, 0.02)
    deepest = 0.0
    for x in np.arange(30.0, 100.0, 1.0):
        s = plume.salinity(np.column_stack([np.full_like(depths, x), np.full_like(depths, 20),
                                            -depths]))
        if np.any(s <= 34.98):
            deepest = max(deepest, depths[s <= 34.98].max())
    assert deepest == pytest.approx(2.0, abs=0.15)
    assert surface.min() >= 0 and surface.max() <= 35.0
    # half-normal noise, saturated at 35 ppt: ambient stays 35, fresh readings only rise
    rng = np.random.default_rng(5)
    noisy = half_normal_salinity_noise(np.full(20000, 34.0), rng, sigma=0.1)
    assert np.all(noisy >= 34.0)
    assert np.mean(noisy - 34.0) == pytest.approx(0.1 * math.sqrt(2 / math.pi), rel=0.03)
    assert np.all(half_normal_salinity_noise(np.full(100, 35.0), rng) == 35.0)


def test_freshwater_world_is_patchy_in_time_and_odour_is_freshness():
    """The salinity at a fixed point changes over time; concentration = 35 - salinity."""
    world = World.from_config({'scenario': 'freshwater_plume'}, [], seed=2)
    point = np.array([[70.0, 20.0, -0.5]])
    values = []
    for _ in range(3000):                           # 96 s
        world.step()
        values.append(world.salinity(point)[0])
    assert np.ptp(values) > 0.01
    assert world.concentration(point)[0] == pytest.approx(35.0 - world.salinity(point)[0])
    assert world.mean_flow.tolist() == [-0.05, 0.0, 0.0]


def test_gridded_loaders(tmp_path):
    """Gridded flow and salinity files interpolate trilinearly and name missing arrays."""
    x, y, z = np.linspace(0, 10, 11), np.linspace(0, 4, 5), np.array([-1.0, 0.0])
    u = np.tile(x[:, None, None], (1, 5, 2)) * 0.1
    path = tmp_path / 'flow.npz'
    np.savez(path, x=x, y=y, z=z, u=u, v=np.zeros_like(u))
    flow = GriddedFlow.from_file(path)
    np.testing.assert_allclose(flow.velocity(np.array([[2.5, 1.0, -0.5]]), 0.0),
                               [[0.25, 0.0, 0.0]])
    s = 35.0 - np.tile(x[:, None, None], (1, 5, 2))
    spath = tmp_path / 'sal.npz'
    np.savez(spath, x=x, y=y, z=z, salinity=s)
    field = GriddedSalinity.from_file(spath)
    assert field.salinity(np.array([[2.5, 1.0, 0.0]]))[0] == pytest.approx(32.5)
    bad = tmp_path / 'bad.npz'
    np.savez(bad, x=x, y=y)
    with pytest.raises(ValueError, match='u'):
        GriddedFlow.from_file(bad)
    with pytest.raises(ValueError, match='flow.model'):
        make_flow({'model': 'turbulent'}, np.random.default_rng(0), (0, 0, 0), 10.0)


def test_meandering_flow_keeps_mean_speed_and_wanders():
    """The meandering wind has the mean speed and a crosswind component that varies in time."""
    flow = MeanderingFlow((-1.0, 0.0, 0.0), np.random.default_rng(1), direction_std=0.2,
                          speed_std=0.0, correlation_time=2.0, inlet=(20.0, 0.0, 0.0),
                          length=25.0)
    cross = []
    for k in range(2000):
        flow.step(k * 0.05, 0.05)
        v = flow.velocity(np.array([[20.0, 0.0, 0.0]]), k * 0.05)[0]
        assert np.linalg.norm(v) == pytest.approx(1.0)
        cross.append(v[1])
    assert np.std(cross) == pytest.approx(math.sin(0.2), rel=0.25)
    # downstream points see the inlet's past (frozen turbulence): lag = distance / speed
    near = flow.velocity(np.array([[10.0, 0.0, 0.0]]), 0.0)[0]
    lag = flow.series.at_lag(np.array([10.0]))[0]
    assert near[1] == pytest.approx(math.sin(lag[0]) * flow.cross[1])


def test_scenario_files_derive_from_a_base(tmp_path):
    """A YAML scenario with base + overrides builds; the shipped meandering one is valid."""
    import pathlib
    path = tmp_path / 'narrow.yaml'
    path.write_text('base: webots\nplume: {growth_rate: 1.0e-5}\nwind_speed: 0.5\n')
    cfg = scenarios.build(str(path))
    assert cfg['scenario'] == 'narrow' and cfg['plume']['growth_rate'] == 1e-5
    assert cfg['flow']['velocity'] == [-0.5, 0.0, 0.0]
    shipped = pathlib.Path(__file__).resolve().parents[3] / 'config' / 'scenarios' / \
        'wind_tunnel_meandering.yaml'
    world = World.from_config({'scenario': str(shipped)}, FIVE[:1], seed=1)
    assert isinstance(world.flow_model, MeanderingFlow)
    with pytest.raises(ValueError, match='not found'):
        scenarios.build('missing.yaml')
    with pytest.raises(ValueError, match='duration'):
        World.from_config({'scenario': 'webots', 'duration': 3.0}, [], seed=1)


def test_per_platform_vehicle_defaults():
    """Scenario vehicle defaults reach the vehicles; per-robot options override them."""
    flyer = {'name': 'f1', 'platform': 'flyer', 'start': {'x': 5, 'y': 2, 'z': 0.1}}
    tunnel = World.from_config({'scenario': 'wind_tunnel_3d'}, [flyer], seed=1)
    assert tunnel.vehicles['f1'].z_limits == (0.23, 0.53) and tunnel.pose('f1')[2] == 0.23
    webots = World.from_config({'scenario': 'webots_3d'}, [flyer], seed=1)
    assert webots.vehicles['f1'].z_limits == (0.0, 2.0)
    custom = World.from_config({'scenario': 'webots_3d',
                                'overrides': {'vehicles': {'flyer': {'z_limits': [0.15, 0.6]}}}},
                               [flyer], seed=1)
    assert custom.vehicles['f1'].z_limits == (0.15, 0.6)
    custom.command_twist('f1', 0.0, 0.0, 0.1)
    for _ in range(200):
        custom.step()
    assert custom.pose('f1')[2] == pytest.approx(0.6)
    with pytest.raises(ValueError, match='hovercraft'):
        World.from_config({'scenario': 'webots', 'overrides': {
            'vehicles': {'hovercraft': {}}}}, [], seed=1)


def test_csv_grids_from_a_cfd_export(tmp_path):
    """ParaView-style CSV point tables load as gridded flow and salinity fields."""
    rows = ['"Points:0","Points:1","Points:2","U:0","U:1","U:2"']
    srows = ['x,y,z,salinity']
    for x in (0.0, 10.0):
        for y in (0.0, 4.0):
            for z in (-0.5, 0.0):
                rows.append(f'{x},{y},{z},{-0.1 * x},0.0,0.0')
                srows.append(f'{x},{y},{z},{35.0 - x / 10.0}')
    (tmp_path / 'flow.csv').write_text('\n'.join(rows) + '\n')
    (tmp_path / 'sal.csv').write_text('\n'.join(srows) + '\n')
    flow = GriddedFlow.from_file(tmp_path / 'flow.csv')
    np.testing.assert_allclose(flow.velocity(np.array([[5.0, 2.0, -0.25]]), 0.0),
                               [[-0.5, 0.0, 0.0]])
    sal = GriddedSalinity.from_file(tmp_path / 'sal.csv')
    assert sal.salinity(np.array([[5.0, 2.0, -0.25]]))[0] == pytest.approx(34.5)
    (tmp_path / 'holes.csv').write_text('\n'.join(rows[:-1]) + '\n')
    with pytest.raises(ValueError, match='complete'):
        GriddedFlow.from_file(tmp_path / 'holes.csv')


def test_full_config_with_unknown_key_is_rejected():
    """A complete world config with a stray key names it."""
    cfg = scenarios.build('webots')
    cfg['overides'] = {}
    with pytest.raises(ValueError, match='overides'):
        World(cfg, seed=1)


@pytest.mark.parametrize('overrides, field', [
    ({'flow': {'velocity': 'east'}}, 'flow.velocity'),
    ({'flow_model': 'meandering', 'direction_std': 'big'}, 'flow.direction_std'),
    ({'acoustic': {'reply_latency': -1}}, 'acoustic.reply_latency'),
    ({'salinity': {'width': 'wide'}}, 'salinity.width'),
    ({'radio': {'loss': 0.1}}, 'radio'),
])
def test_malformed_world_overrides_name_the_field(overrides, field):
    """Bad scenario overrides raise ValueError naming the field."""
    scenario = 'freshwater_plume' if 'salinity' in overrides else 'wind_tunnel'
    with pytest.raises(ValueError, match=field.replace('.', r'\.')):
        World.from_config({'scenario': scenario, 'overrides': overrides}, [], seed=1)


def test_plume_warmup_floods_still_air_before_t0():
    """plume.warmup releases odour before t = 0 (19.3: the tunnel flooded for ten minutes)."""
    overrides = {'wind_speed': 0.0, 'release_rate': 10.0, 'max_filaments': 6000}
    cold = World.from_config({'scenario': 'wind_tunnel', 'overrides': overrides}, [], seed=2)
    warm = World.from_config({'scenario': 'wind_tunnel',
                              'overrides': dict(overrides, plume_warmup=300.0)}, [], seed=2)
    assert cold.t == warm.t == 0.0
    assert len(cold.filaments()[1]) == 0
    # 3000 released at 10/s; those that diffused out of the open arena ends are gone
    assert 500 < len(warm.filaments()[1]) <= 3000
    # in still air the odour has only diffused: it surrounds the source, none 3 m downwind
    source = np.asarray(warm.source_position)
    near = warm.concentration(np.array([source + [-0.5, 0.0, 0.0]]))[0]
    far = warm.concentration(np.array([source + [-3.0, 0.0, 0.0]]))[0]
    assert near > 10.0 * max(far, 1e-9) and near > 0.0
    with pytest.raises(ValueError, match='warmup'):
        World.from_config({'scenario': 'wind_tunnel', 'overrides': {'plume_warmup': -1.0}},
                          [], seed=2)

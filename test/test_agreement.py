"""One mission file, one seed: the ROS graph and the headless runner nearly coincide.

Per controller family the same committed mission runs through ``plume-launch`` (world node,
sim driver nodes, robot hosts, recorder; analysed from the bag) and through ``plume-run``'s
``run_mission``. Both build everything from the same code, so the differences left are the
graph's callback order within a tick; the tolerances (``plume_bringup.agreement.TOLERANCES``)
are measured over ten seeds (``results/agreement.csv``). Each test also breaks one rig of the
headless run on purpose (one robot's sensor off by a factor of two) and checks that the same
comparison then fails: the check can tell a broken rig from a working one.
"""

import pytest

from plume_bringup import agreement

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SEED = 1

#: family -> overrides of the headless run only: one rig deliberately broken
BROKEN_RIG = {
    # the right-hand robot's odour board reads double: the centring of (17.9) is biased
    'tracer': {'robots.k3.params.odour_driver.gain': 2.0},
    # the robot's odour board is noisy (sigma 100 units, twice the detection threshold):
    # false detections keep it surging straight upwind
    'baseline': {'robots.k1.params.odour_driver.noise': 100.0},
    # the follower's modem converts time to range with a 3 % wrong sound speed
    'follower': {'robots.auv.params.modem_driver.sound_speed': 1550.0},
    # the AUV's modem converts time to range with a 7 % wrong sound speed
    'marine': {'robots.auv.params.modem_driver.sound_speed': 1600.0},
}


@pytest.fixture
def graph_env(ros_env, monkeypatch):
    """The launcher runs in this process: give it the test run's DDS isolation."""
    for key in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'PYTHONPATH'):
        if key in ros_env:
            monkeypatch.setenv(key, ros_env[key])


def _agree_and_detect(family: str, work) -> None:
    mission, overrides = agreement.FAMILIES[family]
    graph = agreement.graph_run(mission, SEED, overrides, work)
    assert graph['launcher_exit'] == 0, graph['reason']
    headless = agreement.headless_run(mission, SEED, overrides)
    row = agreement.compare_results(family, SEED, graph, headless)
    assert row['graph_reason'] == row['headless_reason'], row
    assert row['within_tolerance'], row
    broken = agreement.headless_run(mission, SEED, {**overrides, **BROKEN_RIG[family]})
    row_broken = agreement.compare_results(family, SEED, graph, broken)
    assert not row_broken['within_tolerance'], row_broken


def test_agreement_tracer(tmp_path, graph_env):
    """Line of three in the tunnel: mean crosswind offset within 1 cm, final ε within 15 mm,
    α within 0.1 points; a right-hand board reading double moves the offset by about 4 cm."""
    _agree_and_detect('tracer', tmp_path)


def test_agreement_follower(tmp_path, graph_env):
    """AUV behind two lawnmower leaders (300 s): δ p95 within 0.3 m."""
    _agree_and_detect('follower', tmp_path)


def test_agreement_marine(tmp_path, graph_env):
    """Two marine leaders tracing the freshwater plume (120 s) with the AUV behind them."""
    _agree_and_detect('marine', tmp_path)


def test_agreement_baseline(tmp_path, graph_env):
    """Surge-cast on one Khepera in the tunnel."""
    _agree_and_detect('baseline', tmp_path)

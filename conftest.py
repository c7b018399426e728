"""Workspace-wide pytest configuration: import paths, DDS isolation and shared ROS fixtures.

Every test run gets its own ROS_DOMAIN_ID and keeps DDS on loopback
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) *before* any test imports rclpy, so no individual
test needs to care. Child processes inherit the same environment.
"""

import os
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent
# Pure-core tests import the package sources directly (the installed copies are rebuilt by the
# bootstrap from the same files before every `make test`).
# Tests are imported with --import-mode=importlib (test basenames repeat across packages), so
# shared test helpers next to the tests (e.g. src/<pkg>/test/<helper>.py) are put on the path.
for _pkg in sorted((ROOT / 'src').iterdir()):
    if (_pkg / 'setup.py').exists() and str(_pkg) not in sys.path:
        sys.path.insert(0, str(_pkg))
    if (_pkg / 'test').is_dir() and str(_pkg / 'test') not in sys.path:
        sys.path.append(str(_pkg / 'test'))


def _pick_domain_id() -> int:
    """Return this run's ROS_DOMAIN_ID: PLUME_TEST_DOMAIN_ID, or a free id reserved for it."""
    fixed = os.environ.get('PLUME_TEST_DOMAIN_ID')
    if fixed:
        return int(fixed)
    from plume_bringup.domains import reserve_domain
    return reserve_domain()      # locked for this session: no other run on this machine uses it


TEST_DOMAIN_ID = _pick_domain_id()
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(TEST_DOMAIN_ID)
os.environ.pop('ROS_STATIC_PEERS', None)


def pytest_report_header(config):
    """Show the DDS isolation in the pytest header."""
    return (f'ROS_DOMAIN_ID={TEST_DOMAIN_ID} '
            f'ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"]}')


@pytest.fixture(scope='session')
def ros_domain_id() -> int:
    """ROS_DOMAIN_ID shared by every node and child process of this test run."""
    return TEST_DOMAIN_ID


@pytest.fixture
def ros_env(ros_domain_id):
    """Environment for child processes: loopback DDS, this run's domain id, unbuffered output."""
    from plume_bringup.testing import loopback_environment
    env = loopback_environment(ros_domain_id)
    env['PYTHONPATH'] = os.pathsep.join(
        [p for p in sys.path if p.startswith(str(ROOT / 'src'))] +
        [env.get('PYTHONPATH', '')])
    return env


@pytest.fixture
def rclpy_context():
    """An initialised rclpy context for the duration of one test, shut down afterwards."""
    import rclpy
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


@pytest.fixture
def rng():
    """A seeded numpy Generator (seed 12345) for reproducible core tests."""
    import numpy as np
    return np.random.default_rng(12345)

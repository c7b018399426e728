"""Every custom message crosses a process boundary intact."""

import subprocess
import sys

import pytest

from plume_bringup.msg_roundtrip import custom_message_types, distinctive_instance
from plume_bringup.testing import start_process, stop_process

pytestmark = pytest.mark.ros


def test_every_message_has_every_field_distinctive():
    """The generated instances differ from defaults in every field (else the check is weak)."""
    for msg_class in custom_message_types():
        default = msg_class()
        instance = distinctive_instance(msg_class)
        for field in msg_class.get_fields_and_field_types():
            assert getattr(instance, field) != getattr(default, field), \
                f'{msg_class.__name__}.{field} equals its default'


def test_round_trip_across_processes(ros_env, tmp_path):
    """A publisher process sends one of each type; a receiver process gets each intact."""
    publisher = start_process(['-m', 'plume_bringup.msg_roundtrip', 'publish'], ros_env,
                              str(tmp_path / 'publisher.log'))
    try:
        result = subprocess.run(
            [sys.executable, '-m', 'plume_bringup.msg_roundtrip', 'receive', '--timeout', '60'],
            env=ros_env, capture_output=True, text=True, timeout=120)
    finally:
        code = stop_process(publisher)
    lines = result.stdout.splitlines()
    expected = len(custom_message_types())
    assert expected >= 16
    assert f'result: {expected}/{expected} custom message types intact across processes' \
        in lines, result.stdout + result.stderr
    assert 'roundtrip service SetMode: ok' in lines
    assert result.returncode == 0
    assert code == 0, (tmp_path / 'publisher.log').read_text()

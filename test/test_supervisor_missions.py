"""Headless: the mission supervisor finds, traces and declares; a silenced robot is dropped.

Both use the one headless runner on shipped mission files (``plume_bringup.runner``), so they
check the tracer's supervisor and robot-loss re-forming in closed loop with the world.
"""

import pytest

from formation_control.controller import TracerController
from formation_control.core.supervisor import (PHASE_DECLARED, PHASE_FINDING, PHASE_PARKED,
                                               PHASE_TRACING)
from plume_bringup.runner import run_mission

#: the rectangle moved 2 m to the left: 1 m left of the plume axis (y = 1.9 m), not right
LEFT_START = {f'robots[{i}].start.y': y + 2.0 for i, y in enumerate((1.4, 1.4, 0.9, 0.4, 0.4))}


@pytest.mark.parametrize('side, overrides', [('right', {}), ('left', LEFT_START)])
def test_offplume_mission_finds_traces_and_declares(side, overrides):
    """Started off the plume, parked, no finding file: finding -> tracing -> declared."""
    result = run_mission('supervisor_offplume5', seed=1, overrides=overrides, keep=True)
    run = result.pop('_run')
    assert result['reason'] == 'source declared', result
    assert result['success'] and result['eps_m'] < 0.1, result
    declared = 0
    for stack in run.stacks:
        supervisor = stack.controller.core.supervisor
        phases = [b for _, _, b in supervisor.transitions]
        assert supervisor.transitions[0][1] == PHASE_PARKED
        assert phases[:2] == [PHASE_FINDING, PHASE_TRACING], (stack.name, phases)
        declared += phases[-1] == PHASE_DECLARED
    assert declared >= 1
    # the search stayed inside the tunnel (3.5 m wide), on the walls' side of the margin
    for track in run.tracks().values():
        assert 0.0 < track[:, 2].min() and track[:, 2].max() < 3.5


def test_silenced_robot_dropped_within_three_cycles_and_the_rest_reach_the_source(
        monkeypatch):
    """tunnel_rectangle5, k5 silenced at 60 s: out of every neighbour's graph by cycle 3."""
    log = []
    step = TracerController.step

    def logged(self, t):
        command = step(self, t)
        log.append((t, self.robot_id, command['status'].active_neighbours))
        return command

    monkeypatch.setattr(TracerController, 'step', logged)
    silence_t = 60.0
    result = run_mission('tunnel_rectangle5', seed=1, overrides={
        'events': [{'t': silence_t, 'silence': 'k5'}],
        'robots.*.params.tracer.loss_cycles': 2})
    assert result['success'] and result['reason'] == 'centroid reached the source', result
    neighbours_of_k5 = {'k1', 'k3', 'k4'}          # its static edges (rectangle5_tunnel)
    for rid in neighbours_of_k5:
        after = [a for t, r, a in log if r == rid and t >= silence_t]
        assert 'k5' in [a for t, r, a in log if r == rid and t < silence_t][-1]
        dropped = next(i + 1 for i, active in enumerate(after) if 'k5' not in active)
        assert dropped <= 3, (rid, dropped)
        assert all('k5' not in active for active in after[dropped:])

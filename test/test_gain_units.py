"""The centring gain matches the sensor's units in every committed mission (rule of 17.9).

17.9 sets k_l "to the same order of magnitude as the dynamic range of the sensor", so that the
centring urge of (17.8) nears u_c^max only for highly asymmetric readings, and is not lost in
the noise otherwise. Per committed mission with tracers, a short seeded headless run measures
the reading range R: the mean of the readings the tracers feed their max filter (the
odour board's baseline-subtracted value, or the marine leaders' freshness) over the first
:data:`SPAN` s. Its k_l (``centring_gain``) must be within a factor :data:`FACTOR` of R.
docs/fidelity.md gives the measured R of each scenario.
"""

import math
import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
MISSIONS = sorted(p.stem for p in (ROOT / 'config' / 'missions').glob('*.yaml'))
SPAN = 60.0       #: s of sim time per measuring run
FACTOR = 10.0     #: "of the order of": at most one order of magnitude apart
SEED = 0


def reading_range(mission: str, seed: int = SEED, span: float = SPAN):
    """Return ``(R, k_l per tracer)`` of a mission: R the mean reading over ``span`` s."""
    from plume_bringup.runner import run_mission
    values = []
    gains = {}

    def observe(run):
        for stack in run.stacks:
            core = getattr(stack.controller, 'core', None)
            if core is None or not hasattr(core, 'max_filter'):
                continue
            gains[stack.name] = float(core.params.centring_gain)
            max_filter = core.max_filter
            update = max_filter.update

            def record(value, t, update=update):
                values.append(float(value))
                return update(value, t)
            max_filter.update = record

    run_mission(mission, seed=seed, overrides={'duration': span}, observe=observe)
    finite = [v for v in values if math.isfinite(v)]
    return (float(np.mean(finite)) if finite else math.nan), gains


@pytest.mark.parametrize('mission', MISSIONS)
def test_centring_gain_is_of_the_order_of_the_reading_range(mission, monkeypatch):
    monkeypatch.chdir(ROOT)
    from plume_bringup.mission import load_mission
    from plume_bringup.events import TRACER_ROLES
    loaded = load_mission(mission, check_ports=False)
    if not any(r.role in TRACER_ROLES for r in loaded.robots):
        pytest.skip('no tracer in this mission')
    mean_reading, gains = reading_range(mission)
    assert gains, 'no tracer controller found'
    assert mean_reading > 0, f'{mission}: the tracers read nothing in {SPAN:.0f} s'
    for robot, k_l in sorted(gains.items()):
        ratio = k_l / mean_reading
        assert 1.0 / FACTOR <= ratio <= FACTOR, (
            f'{mission}: {robot} has k_l = {k_l:g} but the readings average '
            f'{mean_reading:.4g} (k_l / R = {ratio:.3g}; 17.9 wants the same order of '
            f'magnitude)')

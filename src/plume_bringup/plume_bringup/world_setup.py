"""The world set-up of a mission run: what the world is built from, in the graph and headless.

:func:`world_setup` resolves a mission for one seed (its start recipe, :mod:`plume_bringup.starts`)
and returns the set-up dict of :mod:`plume_sim.core.setup`: ``name``, ``seed``, the ``world``
block (overrides applied), every robot's ``name``, ``platform`` and explicit ``start`` pose, the
mission's ``events`` list and its formation graph's edges (``formation_edges``, drawn in the
world's markers). The launcher writes it to ``<run_dir>/world.yaml`` for the world
node (:func:`write_world_setup`); the headless runner builds its ``World`` from the same dict
(``plume_sim.core.setup.build_world``), so both start from identical worlds.
"""

from __future__ import annotations

import copy
import pathlib
from typing import Any, Dict

from plume_sim.core.setup import check_world_setup
from plume_sim.core.setup import write_world_setup as _write

from plume_bringup.mission import Mission
from plume_bringup.starts import resolve_start


def world_setup(mission: Mission, seed: int) -> Dict[str, Any]:
    """Return the world set-up of ``mission`` run with ``seed`` (start recipe resolved).

    Parameters
    ----------
    mission : Mission
        a loaded mission (overrides applied); a resolved one (no recipe) is used as it is.
    seed : int
        the run's seed: the world's, and the start recipe's unless it names its own.
    """
    resolved = resolve_start(mission, int(seed))
    return check_world_setup({
        'name': resolved.name,
        'seed': int(seed),
        'world': copy.deepcopy(dict(resolved.world)),
        'robots': [{'name': r.name, 'platform': r.platform,
                    'start': {k: float(r.start.get(k, 0.0)) for k in ('x', 'y', 'z', 'yaw')}}
                   for r in resolved.robots],
        'events': copy.deepcopy(list(resolved.raw.get('events') or [])),
        'formation_edges': [list(e) for e in resolved.formation_edges()],
    }, where=f'{mission.path}: world set-up')


def write_world_setup(path: pathlib.Path, mission: Mission, seed: int) -> pathlib.Path:
    """Write :func:`world_setup` of ``mission`` and ``seed`` to ``path`` (YAML); return it."""
    return _write(str(path), world_setup(mission, seed))


__all__ = ['world_setup', 'write_world_setup']

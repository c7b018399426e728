"""The run sets of ``make eval`` (standard) and ``make eval-quick`` (quick).

Three experiments, every method on the same seeds:

``compare``
    every method (four shipped tunnel formations, three single-robot baselines) on the wind
    tunnel and on the meandering-wind tunnel; the start recipe cycles through the three of
    18.2.1 with the seed (``right``, ``left``, ``scattered``; lines 0.5 m off the plume axis).
    Its tunnel part per formation and recipe is our Table 18.1.
``offset``
    start-offset sweep on the tunnel: a crosswind line ``offset`` m right of the plume axis.
``table20``
    Table 20.1: the three-robot line (2D) and the line plus a flying robot (3D) on the Webots
    replica with raised sources, starting 0.5 m off-centre (20.2).

The standard sweep has ``seeds`` (100) runs per configuration; :func:`interleave` orders the
runs seed-major so that a sweep stopped early still has balanced configurations.
"""

from __future__ import annotations

from typing import Dict, List, Sequence

from formation_control.core.baselines import METHODS
from plume_bringup.evaluation.harness import RunSpec

COMPARE_METHODS = ('formation_rectangle5', 'formation_inverted_v5', 'formation_line3',
                   'formation_inverted_v3') + METHODS
COMPARE_CONDITIONS = ('tunnel', 'meander')
COMPARE_RECIPES = ('right', 'left', 'scattered')
COMPARE_OFFSET = 0.5                         #: m, start line off the plume axis (18.2.1 a/b)
OFFSET_METHODS = ('formation_rectangle5', 'formation_line3') + METHODS
OFFSETS = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25)  #: m, to the right of the plume axis
TABLE20_HEIGHTS = (0.10, 0.15, 0.20, 0.25, 0.30)   #: m, source heights of Table 20.1
TABLE20_METHODS = ('formation_line3', 'formation_line3_flyer')


def compare(seeds: Sequence[int], methods: Sequence[str] = COMPARE_METHODS,
            conditions: Sequence[str] = COMPARE_CONDITIONS) -> List[RunSpec]:
    """Return the method comparison runs (recipe = ``COMPARE_RECIPES[seed % 3]``)."""
    return [RunSpec('compare', m, c, COMPARE_RECIPES[s % len(COMPARE_RECIPES)],
                    COMPARE_OFFSET, s)
            for s in seeds for c in conditions for m in methods]


def offset(seeds: Sequence[int], methods: Sequence[str] = OFFSET_METHODS,
           offsets: Sequence[float] = OFFSETS) -> List[RunSpec]:
    """Return the start-offset sweep runs (tunnel, line right of the axis)."""
    return [RunSpec('offset', m, 'tunnel', 'right', float(o), s)
            for s in seeds for o in offsets for m in methods]


def table20(seeds: Sequence[int], heights: Sequence[float] = TABLE20_HEIGHTS) -> List[RunSpec]:
    """Return the Table 20.1 runs (2D line vs 3D line + flyer, per source height)."""
    return [RunSpec('table20', m, f'webots3d_h{h:.2f}', 'left', 0.5, s)
            for s in seeds for h in heights for m in TABLE20_METHODS]


def interleave(groups: Sequence[List[RunSpec]]) -> List[RunSpec]:
    """Merge run lists seed-major (every run of seed 0 first, then seed 1, ...)."""
    merged = [spec for group in groups for spec in group]
    return sorted(merged, key=lambda s: s.seed)   # stable: keeps the order within a seed


def standard(seeds: int = 100) -> Dict[str, List[RunSpec]]:
    """Return the standard sweep, ``seeds`` runs per configuration."""
    return {'compare': compare(range(seeds)), 'offset': offset(range(seeds)),
            'table20': table20(range(seeds))}


def quick() -> Dict[str, List[RunSpec]]:
    """Return the quick sweep (a few runs per experiment, for CI; < 3 min on 2 cores)."""
    return {'compare': compare(range(2)),
            'offset': offset(range(1), offsets=(0.0, 0.5, 1.0)),
            'table20': table20(range(1), heights=(0.10,))}

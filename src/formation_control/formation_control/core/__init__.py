"""ROS-free core of the formation plume tracer (thesis Part IV and 24.2).

Modules: :mod:`.parameters` (TracerParams), :mod:`.records` (Share, Status), :mod:`.modes`
(the mode machine), :mod:`.neighbours` (ranges, shares, hybrid graph), :mod:`.behaviours`
(the urges and scale laws), :mod:`.filters`, :mod:`.formation` and :mod:`.tracer`
(TracerCore, composing them); :mod:`.baselines` holds the single-robot baselines.
"""

from formation_control.core.formation import Formation
from formation_control.core.modes import (MODE_BY_NAME, MODE_FINDING, MODE_NAMES, MODE_PARKED,
                                          MODE_SOURCE_DECLARED, MODE_STOPPED, MODE_TRACING,
                                          MODE_WINDLESS, ModeMachine)
from formation_control.core.neighbours import NeighbourMeasurement, Neighbourhood
from formation_control.core.parameters import TracerParams
from formation_control.core.records import Share, Status
from formation_control.core.tracer import TracerCore, TracerOutput

__all__ = ['Formation', 'TracerCore', 'TracerParams', 'TracerOutput', 'NeighbourMeasurement',
           'Neighbourhood', 'ModeMachine', 'Share', 'Status',
           'MODE_PARKED', 'MODE_FINDING', 'MODE_TRACING', 'MODE_WINDLESS',
           'MODE_SOURCE_DECLARED', 'MODE_STOPPED', 'MODE_NAMES', 'MODE_BY_NAME']

"""ROS-free core of the formation plume tracer (thesis Part IV and 24.2)."""

from formation_control.core.formation import Formation
from formation_control.core.tracer import (MODE_BY_NAME, MODE_FINDING, MODE_NAMES, MODE_PARKED,
                                           MODE_SOURCE_DECLARED, MODE_STOPPED, MODE_TRACING,
                                           MODE_WINDLESS, NeighbourMeasurement, TracerCore,
                                           TracerOutput, TracerParams)

__all__ = ['Formation', 'TracerCore', 'TracerParams', 'TracerOutput', 'NeighbourMeasurement',
           'MODE_PARKED', 'MODE_FINDING', 'MODE_TRACING', 'MODE_WINDLESS',
           'MODE_SOURCE_DECLARED', 'MODE_STOPPED', 'MODE_NAMES', 'MODE_BY_NAME']

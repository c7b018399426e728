# Wind tunnel replica with a meandering wind (coloured-noise inlet direction carried downstream,
# plume_sim.core.flow.MeanderingFlow) instead of the laminar 1 m/s of 7.2.1: a harder condition
# than the thesis's tunnel, not a replica of it. Use it as the world scenario of a mission:
#   world: {scenario: wind_tunnel_meandering.yaml}
# Calibration (config/scenarios/README.md#meandering-tunnel): the direction wanders with a
# standard deviation of 0.04 rad (a lateral turbulence intensity of 4 % at 1 m/s, an assumption:
# no meander spectrum of this tunnel is published), correlation time 5 s. Frozen in the flow,
# each filament keeps its release angle, so the centreline at the start line (13 m downwind)
# wanders about 13 m x 0.04 = 0.5 m rms, inside the walls 1.6 m and 1.9 m from the axis.
base: wind_tunnel
description: DISAL wind tunnel replica, meandering wind (harder condition)
flow: {model: meandering, velocity: [-1.0, 0.0, 0.0], direction_std: 0.04, speed_std: 0.05,
       correlation_time: 5.0}

# Wind tunnel replica with a meandering wind (coloured-noise inlet direction carried downstream,
# plume_sim.core.flow.MeanderingFlow) instead of the laminar 1 m/s of 7.2.1. Use it as the
# world scenario of a mission:  world: {scenario: wind_tunnel_meandering.yaml}
base: wind_tunnel
description: DISAL wind tunnel replica, meandering wind (harder condition)
flow: {model: meandering, velocity: [-1.0, 0.0, 0.0], direction_std: 0.15, speed_std: 0.05,
       correlation_time: 5.0}

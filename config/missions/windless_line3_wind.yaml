# Windless tracing (19.3-19.7, Fig 19.1a): line of three with a compass heading and a PID on
# the centring error, in the 1 m/s tunnel; the wind sensor is not used for the heading.
# PID gains: the thesis gives none; kp = 3 (kp = 1 left a steady 0.12 m offset in 6 seeded
# headless runs, kp = 3 gave 0.016-0.05 m, with k_l = 4000). k_l = 1000 of the replica
# (tracer_tunnel_replica.yaml, rule of 17.9): seeds 1-2 reach the source, eps 0.019/0.010 m.
mission:
  name: windless_line3_wind
  description: "Windless controller, line of three, tunnel with 1 m/s wind (Fig 19.1a)."
  seed: 1
  duration: 400.0
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/line3.yaml
  params: [params/tracer_tunnel.yaml, params/tracer_tunnel_replica.yaml, params/drivers_sim.yaml,
           params/drivers_tunnel.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}
  robots:
    - {name: k1, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 0.7, y: 1.65, yaw: 0.0}, params: {tracer: {initial_mode: windless, windless_heading: 0.0, windless_kp: 3.0, windless_ki: 0.01}}}
    - {name: k2, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 0.7, y: 1.4, yaw: 0.0}, params: {tracer: {initial_mode: windless, windless_heading: 0.0, windless_kp: 3.0, windless_ki: 0.01}}}
    - {name: k3, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 0.7, y: 1.15, yaw: 0.0}, params: {tracer: {initial_mode: windless, windless_heading: 0.0, windless_kp: 3.0, windless_ki: 0.01}}}

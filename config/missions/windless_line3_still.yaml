# Windless tracing (19.3-19.7, Fig 19.1b): line of three with a compass heading and a PID on
# the centring error, in still air (fan off: the plume only diffuses), starting 2 m downwind of
# the source and 0.5 m to its right; the wind sensor is not used for the heading. As in the
# thesis the odour is released for ten minutes before the trial to flood the tunnel
# (plume_warmup 600 s); filaments are released at 10/s (ten times the molecules each, the same
# odour flow) so that the 6000-filament buffer holds the whole ten minutes.
# PID gains: the thesis gives none; kp = 3 (kp = 1 left a steady 0.12 m offset in 6 seeded
# headless runs of the 1 m/s case, kp = 3 gave 0.016-0.05 m).
mission:
  name: windless_line3_still
  description: "Windless controller, line of three, still air flooded for 10 min, source 2 m ahead (Fig 19.1b)."
  seed: 1
  duration: 300.0
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0, overrides: {wind_speed: 0.0, plume_warmup: 600.0, release_rate: 10.0, max_filaments: 6000, molecules_per_filament: 8.3e10}}
  formation: formations/line3.yaml
  params: [params/tracer_tunnel.yaml, params/drivers_sim.yaml, params/drivers_tunnel.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}
  robots:
    - {name: k1, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 11.7, y: 1.65, yaw: 0.0}, params: {tracer: {initial_mode: windless, windless_heading: 0.0, windless_kp: 3.0, windless_ki: 0.01}}}
    - {name: k2, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 11.7, y: 1.4, yaw: 0.0}, params: {tracer: {initial_mode: windless, windless_heading: 0.0, windless_kp: 3.0, windless_ki: 0.01}}}
    - {name: k3, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 11.7, y: 1.15, yaw: 0.0}, params: {tracer: {initial_mode: windless, windless_heading: 0.0, windless_kp: 3.0, windless_ki: 0.01}}}

# Windless tracing (19.3-19.7, Fig 19.1a): line of three with a compass heading and a PID on
# the centring error, in still air (fan off: the plume only diffuses), starting 0.6 m downwind of the source; the wind sensor is not used for the heading.
mission:
  name: windless_line3_still
  description: "Windless controller, line of three, still air, source 0.6 m ahead (Fig 19.1b)."
  seed: 1
  duration: 300.0
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0, overrides: {wind_speed: 0.0}}
  formation: formations/line3.yaml
  params: [params/tracer_tunnel.yaml, params/drivers_sim.yaml, params/drivers_tunnel.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}
  robots:
    - {name: k1, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 13.1, y: 1.65, yaw: 0.0}, params: {tracer: {initial_mode: windless, windless_heading: 0.0, windless_kp: 1.0, windless_ki: 0.01}}}
    - {name: k2, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 13.1, y: 1.4, yaw: 0.0}, params: {tracer: {initial_mode: windless, windless_heading: 0.0, windless_kp: 1.0, windless_ki: 0.01}}}
    - {name: k3, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 13.1, y: 1.15, yaw: 0.0}, params: {tracer: {initial_mode: windless, windless_heading: 0.0, windless_kp: 1.0, windless_ki: 0.01}}}

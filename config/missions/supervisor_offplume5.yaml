# Mission supervisor (beyond the thesis, formation_control README): a rectangle of five
# started 1 m right of the plume axis, parked, with no finding formation file and no
# initial_mode. With no odour for search_delay s the supervisor enters finding with the
# diagonal it derives from the rectangle and sweeps an expanding crosswind zig-zag (both
# sides, inside the tunnel's walls: positions from the tunnel's tracking, gps_compass),
# switches to tracing on contact and declares the source (19.2), which ends the mission.
mission:
  name: supervisor_offplume5
  description: "Mission supervisor: rectangle of five started 1 m right of the plume, finds (derived diagonal, expanding zig-zag), traces and declares on its own."
  seed: 1
  duration: 500.0
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/rectangle5_tunnel.yaml
  params: [params/tracer_tunnel.yaml, params/tracer_tunnel_replica.yaml, params/drivers_sim.yaml,
           params/drivers_tunnel.yaml]
  end: {source_declared: true, reach_source_x: false}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}
  robots:
    - {name: k1, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 2.0, y: 1.4, yaw: 0.0}, params: &supervised {tracer: {supervisor: 'on', finding_formation_file: '', source_declaration: true, declaration_window: 6.0, declaration_ratio: 0.25, declaration_min_back: 50.0, arena_min_x: 0.0, arena_min_y: 0.0, arena_max_x: 14.5, arena_max_y: 3.5}}}
    - {name: k2, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 2.5, y: 1.4, yaw: 0.0}, params: *supervised}
    - {name: k3, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 2.25, y: 0.9, yaw: 0.0}, params: *supervised}
    - {name: k4, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 2.5, y: 0.4, yaw: 0.0}, params: *supervised}
    - {name: k5, platform: khepera3, role: tracer, drivers: {gps_compass: sim}, start: {x: 2.0, y: 0.4, yaw: 0.0}, params: *supervised}

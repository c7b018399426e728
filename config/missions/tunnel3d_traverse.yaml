# Wind-tunnel 3D run of 20.2 (Figs 20.2-20.3): three Khepera IV robots in a crosswind line and
# a fourth Khepera IV carried by the traversing system as the flying robot, centred crosswind
# and trailing 1 m (line3_flyer_trailing), its height limited to the traversing system's
# 0.23-0.53 m. The source is raised to 0.18 m (wind_tunnel_3d) at the tunnel's source
# crosswind position. The thesis's robots got absolute positions (overhead tracker and the
# traversing system) turned into range, bearing and elevation by an interface program: the
# range-bearing drivers here are noiseless. Gains: the 3D tracer parameters of 20.1-20.6
# (tracer_webots_3d.yaml) with the vertical scale bounded by the traversing system.
mission:
  name: tunnel3d_traverse
  description: "Wind-tunnel 3D run (20.2, Figs 20.2-20.3): Khepera IV line of three and the flyer on the traversing system (z 0.23-0.53 m, trailing 1 m), source at 0.18 m, absolute positions."
  seed: 1
  duration: 400.0
  world: {scenario: wind_tunnel_3d, time_step: 0.032, real_time_factor: 0.0, overrides: {vehicles: {flyer: {z_limits: [0.23, 0.53]}}}}
  formation: formations/line3_flyer_trailing.yaml
  params: [params/tracer_webots_3d.yaml, params/drivers_sim.yaml, params/drivers_webots_3d.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}
  robots:
    - name: k1
      platform: khepera4
      role: tracer
      start: {x: 1.7, y: 1.65, z: 0.0, yaw: 0.0}
      params: &k4 {tracer: {formation_file: line3_flyer_trailing, axle_length: 0.1054, vertical_scale_initial: 0.23, vertical_scale_min: 0.23, vertical_scale_max: 0.53}, range_bearing_driver: {range_rel_sigma: 0.0, bearing_sigma: 0.0}}
    - {name: k2, platform: khepera4, role: tracer, start: {x: 1.7, y: 1.4, z: 0.0, yaw: 0.0}, params: *k4}
    - {name: k3, platform: khepera4, role: tracer, start: {x: 1.7, y: 1.15, z: 0.0, yaw: 0.0}, params: *k4}
    - {name: f1, platform: flyer, role: tracer, start: {x: 0.7, y: 1.4, z: 0.23, yaw: 0.0}, params: *k4}

# Table 20.1 (20.2): line of three plus the flying robot (3D, 20.1) in the Webots replica with a raised
# source (scenario webots_3d; sweeps set world.overrides.source_height to 0.10-0.30 m). Start:
# a crosswind line 10 m downwind of the source and 0.5 m off its axis (y = 2.5 m, source at
# y = 2 m; Fig 20.1 starts ~14 m downwind, 10 m here to fit the 100-run table), drawn per seed
# with the placement jitter of 18.2.1. Odour and wind every 32 ms (drivers_webots_3d.yaml). The
# flyer is a Khepera IV (wheel base 0.1054 m) carried between 0.15 m and 0.6 m by the traversing
# system (20.2).
mission:
  name: table20_1_3d
  description: "Table 20.1 cell: line of three plus the flying robot (3D, 20.1), raised source, start 10 m downwind and 0.5 m off-centre, drawn per seed."
  seed: 1
  duration: 500.0
  world: {scenario: webots_3d, time_step: 0.032, real_time_factor: 0.0, overrides: {vehicles: {flyer: {z_limits: [0.15, 0.6]}}}}
  formation: formations/line3_flyer.yaml
  params: [params/tracer_webots_3d.yaml, params/drivers_sim.yaml, params/drivers_webots_3d.yaml]
  start: {recipe: centre, x: 9.0, y: 2.5, offset: 0.0, spacing: 0.25, yaw_jitter: 0.2, position_jitter: 0.03}
  end: {source_declared: true, reach_source_x: true, stop_distance: 0.1, success_radius: 0.25}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}
  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 9.0, y: 2.5, z: 0.0, yaw: 0.0}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 9.0, y: 2.5, z: 0.0, yaw: 0.0}}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 9.0, y: 2.5, z: 0.0, yaw: 0.0}}
    - {name: f1, platform: flyer, role: tracer, start: {x: 9.0, y: 2.5, z: 0.15, yaw: 0.0}, params: {tracer: {axle_length: 0.1054}}}

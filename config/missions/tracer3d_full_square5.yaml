# Full-3D tracing (beyond the thesis; 20.2: "there can be no lateral adjustments when the plume
# does not reach ground level"): five flyers in a crosswind-vertical square with a centre
# (square5_flyers), every robot moving in 3D, with vertical plume centring. Same scenario,
# start and end as table20_1_3d (the single-flyer baseline): a crosswind line 10 m downwind of
# the source and 0.5 m off its axis, drawn per seed; the source height comes from
# world.overrides.source_height (sweep tracer_3d_full: 0-1 m). The flyers start low (0.15-0.45
# m) and may fly between 0.1 m and 1.9 m (the 2 m high arena).
mission:
  name: tracer3d_full_square5
  description: "Full 3D (beyond the thesis): five flyers in a crosswind-vertical square with vertical centring, start 10 m downwind and 0.5 m off-centre as table20_1_3d."
  seed: 1
  duration: 500.0
  world: {scenario: webots_3d, time_step: 0.032, real_time_factor: 0.0, overrides: {vehicles: {flyer: {z_limits: [0.1, 1.9]}}}}
  formation: formations/square5_flyers.yaml
  params: [params/tracer_webots_3d.yaml, params/tracer_webots_3d_full.yaml, params/drivers_sim.yaml, params/drivers_webots_3d.yaml]
  start: {recipe: centre, x: 9.0, y: 2.5, offset: 0.0, spacing: 0.25, yaw_jitter: 0.2, position_jitter: 0.03}
  end: {source_declared: true, reach_source_x: true, stop_distance: 0.1, success_radius: 0.25}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}
  robots:
    - {name: f1, platform: flyer, role: tracer, start: {x: 9.0, y: 2.5, z: 0.45, yaw: 0.0}}
    - {name: f2, platform: flyer, role: tracer, start: {x: 9.0, y: 2.5, z: 0.45, yaw: 0.0}}
    - {name: f3, platform: flyer, role: tracer, start: {x: 9.0, y: 2.5, z: 0.3, yaw: 0.0}}
    - {name: f4, platform: flyer, role: tracer, start: {x: 9.0, y: 2.5, z: 0.15, yaw: 0.0}}
    - {name: f5, platform: flyer, role: tracer, start: {x: 9.0, y: 2.5, z: 0.15, yaw: 0.0}}

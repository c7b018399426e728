# Table 18.1 replica (18.2.1-18.2.2): crosswind line of three in the Webots-style wind-tunnel
# replica, the start drawn per seed by a recipe of 18.2.1 (plume_bringup.starts): E1 'right' (a
# crosswind line 0.5 m right of the plume axis, 13 m downwind of the source), E2 'left', E3
# 'scattered'; the sweeps of plume_bringup.experiments set start.recipe (and start.offset). The
# robots' own start poses below are placeholders the recipe replaces (x, y, yaw). k_l = 1000 of
# the replica (tracer_tunnel_replica.yaml, rule of 17.9; docs/fidelity.md).
mission:
  name: table18_1_line3_webots
  description: "Table 18.1 replica cell: crosswind line of three in the Webots-style wind-tunnel replica (laminar plume, ground-truth tracks), start recipe of 18.2.1 drawn per seed (E1 right by default; sweeps set start.recipe)."
  seed: 1
  duration: 400.0
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/line3.yaml
  params: [params/tracer_tunnel.yaml, params/tracer_tunnel_replica.yaml, params/drivers_sim.yaml,
           params/drivers_tunnel.yaml]
  start: {recipe: right, x: 0.7, offset: 0.5, spacing: 0.25, yaw_jitter: 0.2, position_jitter: 0.03}
  end: {source_declared: true, reach_source_x: true, stop_distance: 0.1, success_radius: 0.25}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}

  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 0.7, y: 1.9, z: 0.0, yaw: 0.0}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 0.7, y: 1.9, z: 0.0, yaw: 0.0}}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 0.7, y: 1.9, z: 0.0, yaw: 0.0}}

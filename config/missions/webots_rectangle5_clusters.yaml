# Webots replica, rectangle of five started in two clusters on the sides of the plume, as in
# Figs 18.7-18.8 (18.1.2: "the robots start out in two clusters on the sides of the arena" to
# show plume centring and formation control): k1, k2 on the left, k3-k5 on the right, about
# 14 m downwind of the source, standard plume (gamma = 4e-7).
mission:
  name: webots_rectangle5_clusters
  description: "Webots replica, rectangle of five started in two clusters on the sides of the plume (Figs 18.7-18.8)."
  seed: 1
  duration: 600.0
  world: {scenario: webots, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/rectangle5.yaml
  params: [params/tracer_webots.yaml, params/drivers_sim.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}

  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 5.0, y: 2.75, z: 0.0, yaw: 0.0}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 5.25, y: 2.6, z: 0.0, yaw: 0.0}}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 5.0, y: 1.45, z: 0.0, yaw: 0.0}}
    - {name: k4, platform: khepera3, role: tracer, start: {x: 5.25, y: 1.3, z: 0.0, yaw: 0.0}}
    - {name: k5, platform: khepera3, role: tracer, start: {x: 5.0, y: 1.15, z: 0.0, yaw: 0.0}}

# Webots replica, rectangle of five (Fig 18.8).
mission:
  name: webots_rectangle5
  description: "Webots replica, rectangle of five (Fig 18.8)."
  seed: 1
  duration: 600.0
  world: {scenario: webots, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/rectangle5.yaml
  params: [params/tracer_webots.yaml, params/drivers_sim.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}

  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 5.0, y: 2.5, z: 0.0, yaw: 0.0}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 5.5, y: 2.5, z: 0.0, yaw: 0.0}}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 5.0, y: 2.0, z: 0.0, yaw: 0.0}}
    - {name: k4, platform: khepera3, role: tracer, start: {x: 5.5, y: 1.5, z: 0.0, yaw: 0.0}}
    - {name: k5, platform: khepera3, role: tracer, start: {x: 5.0, y: 1.5, z: 0.0, yaw: 0.0}}

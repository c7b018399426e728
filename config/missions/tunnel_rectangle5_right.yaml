# Wind tunnel, rectangle of five, crosswind line centred 0.5 m right of the plume, 0.25 m spacing (recipe 'right' of 18.2.1 without jitter) (18.2.1, Fig 18.10).
mission:
  name: tunnel_rectangle5_right
  description: "Wind tunnel, rectangle of five, crosswind line centred 0.5 m right of the plume, 0.25 m spacing (recipe 'right' of 18.2.1 without jitter) (18.2.1, Fig 18.10)."
  seed: 1
  duration: 400.0
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/rectangle5_tunnel.yaml
  params: [params/tracer_tunnel.yaml, params/tracer_tunnel_replica.yaml, params/drivers_sim.yaml,
           params/drivers_tunnel.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}

  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 0.7, y: 1.9, z: 0.0, yaw: 0.0}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 0.7, y: 1.65, z: 0.0, yaw: 0.0}}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 0.7, y: 1.4, z: 0.0, yaw: 0.0}}
    - {name: k4, platform: khepera3, role: tracer, start: {x: 0.7, y: 1.15, z: 0.0, yaw: 0.0}}
    - {name: k5, platform: khepera3, role: tracer, start: {x: 0.7, y: 0.9, z: 0.0, yaw: 0.0}}

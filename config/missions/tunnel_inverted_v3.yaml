# Wind tunnel, inverted V of three (Table 18.1), crosswind line centred 0.5 m left of the plume, 0.25 m spacing (recipe 'left' of 18.2.1 without jitter).
mission:
  name: tunnel_inverted_v3
  description: "Wind tunnel, inverted V of three (Table 18.1), crosswind line centred 0.5 m left of the plume, 0.25 m spacing (recipe 'left' of 18.2.1 without jitter)."
  seed: 1
  duration: 400.0
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/inverted_v3.yaml
  params: [params/tracer_tunnel.yaml, params/tracer_tunnel_replica.yaml, params/drivers_sim.yaml,
           params/drivers_tunnel.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}

  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 0.7, y: 2.65, z: 0.0, yaw: 0.0}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 0.7, y: 2.4, z: 0.0, yaw: 0.0}}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 0.7, y: 2.15, z: 0.0, yaw: 0.0}}

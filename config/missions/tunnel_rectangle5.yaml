# Wind tunnel, rectangle of five (Fig 18.9/18.10), scattered start (18.2.1). The default mission of make demo.
mission:
  name: tunnel_rectangle5
  description: "Wind tunnel, rectangle of five (Fig 18.9/18.10), scattered start (18.2.1). The default mission of make demo."
  seed: 1
  duration: 400.0
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/rectangle5_tunnel.yaml
  params: [params/tracer_tunnel.yaml, params/tracer_tunnel_replica.yaml, params/drivers_sim.yaml,
           params/drivers_tunnel.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}

  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 0.7, y: 2.4, z: 0.0, yaw: 0.0}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 1.2, y: 2.3, z: 0.0, yaw: 0.0}}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 0.95, y: 1.8, z: 0.0, yaw: 0.0}}
    - {name: k4, platform: khepera3, role: tracer, start: {x: 1.15, y: 1.45, z: 0.0, yaw: 0.0}}
    - {name: k5, platform: khepera3, role: tracer, start: {x: 0.65, y: 1.5, z: 0.0, yaw: 0.0}}

# 3D tracing with a flying robot (20.1-20.6): three ground robots in a crosswind line and one
# flying robot above the centre, source raised to 0.18 m; the flyer moves vertically within
# the traversing system's limits (vertical scale factor 20.4-20.6).
mission:
  name: webots3d_flyer
  description: "3D formation: line of three plus a flying robot, raised source (20.1, 20.2, Table 20.1)."
  seed: 1
  duration: 500.0
  world: {scenario: webots_3d, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/line3_flyer.yaml
  params: [params/tracer_webots_3d.yaml, params/drivers_sim.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}
  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 5.0, y: 2.5, yaw: 0.0}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 5.0, y: 2.0, yaw: 0.0}}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 5.0, y: 1.5, yaw: 0.0}}
    - {name: f1, platform: flyer, role: tracer, start: {x: 5.0, y: 2.0, z: 0.15, yaw: 0.0}}

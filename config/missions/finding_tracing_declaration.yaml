# Plume finding (19.1-19.3) with the diagonal formation moving crosswind from outside the
# plume, switching to tracing above the threshold, then source declaration (19.2) when the
# front robot reads persistently less than the back ones, which stops the formation.
mission:
  name: finding_tracing_declaration
  description: "Plume finding with the diagonal, tracing with the inverted V of three, source declaration (19.1-19.3)."
  seed: 1
  duration: 500.0
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0}
  formation: formations/inverted_v3.yaml
  params: [params/tracer_tunnel.yaml, params/drivers_sim.yaml, params/drivers_tunnel.yaml]
  end: {source_declared: true, reach_source_x: false}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}
  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 7.0, y: 0.75, yaw: 0.0}, params: &finding {tracer: {initial_mode: finding, finding_formation_file: diagonal3, finding_threshold: 1000.0, finding_direction: 1.0, source_declaration: true, declaration_window: 6.0, declaration_ratio: 0.25, declaration_min_back: 50.0}}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 7.0, y: 0.45, yaw: 0.0}, params: *finding}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 7.0, y: 0.15, yaw: 0.0}, params: *finding}

# Waterborne plume tracing (Part V, 24-25, Fig 25.3), start c: two ASV leaders run the tracer in
# marine leader mode on GPS positions and the current direction (24.2-24.13), the AUV follows
# 0.5 m deep behind them from acoustic ranges and relays its freshness in each request (24.1).
# As in 25.1 the vehicles start in the plume (leaders 65 m down-flow of the hose, inside the
# 75 m contour), roughly in formation, the follower behind; the current is non-uniform (the
# hose jet and 1 cm/s eddies on the 5 cm/s base, plume_sim.core.currents) while the leaders
# are given only the base current (tracer_marine.yaml current_direction/current_speed).
# Success: final crosswind error of the leaders' centroid within 2 m (MEDUSA-sized vehicles
# in a 25 m wide plume; the 0.25 m of the Khepera missions does not fit this scale).
mission:
  name: marine_triangle_c
  description: "Marine triangle (two MEDUSA leaders + AUV) tracing the freshwater plume, start offset y = 28.0 m (Fig 25.3)."
  seed: 1
  duration: 600.0
  world: {scenario: freshwater_plume, time_step: 0.05, real_time_factor: 0.0, overrides: {flow: {model: marine_current, velocity: [-0.05, 0.0, 0.0], source: [100.0, 20.0, 0.0]}}}
  formation: formations/marine_triangle.yaml
  params: [params/tracer_marine.yaml, params/follower_marine.yaml, params/drivers_sim.yaml]
  end: {source_declared: true, reach_source_x: true, stop_distance: 5.0, success_radius: 2.0}
  record: {enabled: true, segment_duration: 30.0, storage: mcap}
  robots:
    - {name: leader_a, platform: medusa, role: marine_leader, start: {x: 35.0, y: 23.0, yaw: 0.0}}
    - {name: leader_b, platform: medusa, role: marine_leader, start: {x: 35.0, y: 33.0, yaw: 0.0}}
    - {name: auv, platform: medusa, role: follower, start: {x: 26.35, y: 28.0, z: -0.5, yaw: 0.0}}

# Waterborne plume tracing with a variable-depth follower (Part V, 26.2), start a of Fig 25.3
# (marine_triangle_a). 26.2 outlines it without a result: the leaders compute a vertical scale
# s_v and send (s_cw, s_v) in their ranging replies; the AUV takes s_v D as its depth reference
# and the target range d_f of (26.2), i.e. the scale adjustment of 26.1 combined with depth.
# The thesis gives no law for s_v; the leaders use (20.6) with the follower, the one vehicle off
# the surface, as the displaced robot and their own mean as the base layer,
# ds_v/dt = k_v (0.66 c_follower - mean(c_l, c_r)), k_v = k_cw = 0.05 (25.1), s_v in
# [0.5, 3] (AUV depth 0.25-1.5 m inside the ~2 m deep plume). The leaders send s_v only when
# k_v > 0 (formation_control: the leaders' vertical scaling for 26.2); without it the AUV
# stays at D = 0.5 m.
mission:
  name: marine_variable_depth
  description: "Marine triangle, start a, with the variable-depth follower of 26.2 (depth s_v D, target range d_f of 26.2)."
  seed: 1
  duration: 600.0
  world: {scenario: freshwater_plume, time_step: 0.05, real_time_factor: 0.0, overrides: {flow: {model: marine_current, velocity: [-0.05, 0.0, 0.0], source: [100.0, 20.0, 0.0]}}}
  formation: formations/marine_triangle.yaml
  params: [params/tracer_marine.yaml, params/follower_marine.yaml, params/drivers_sim.yaml]
  end: {source_declared: true, reach_source_x: true, stop_distance: 5.0, success_radius: 2.0}
  record: {enabled: true, segment_duration: 30.0, storage: mcap}
  robots:
    - {name: leader_a, platform: medusa, role: marine_leader, start: {x: 35.0, y: 7.0, yaw: 0.0}, params: &vertical {tracer: {vertical_gain: 0.05, vertical_scale_initial: 1.0, vertical_scale_min: 0.5, vertical_scale_max: 3.0}}}
    - {name: leader_b, platform: medusa, role: marine_leader, start: {x: 35.0, y: 17.0, yaw: 0.0}, params: *vertical}
    - {name: auv, platform: medusa, role: follower, start: {x: 26.35, y: 12.0, z: -0.5, yaw: 0.0}, params: {follower: {variable_depth: true, scale_adjustment: true}}}

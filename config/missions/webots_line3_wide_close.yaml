# Webots replica, line of three in the wide plume (gamma = 1e-3), started as in Fig 18.3 (18.1.1):
# centred in the plume and close together (0.1 m apart), so the formation has room to widen.
mission:
  name: webots_line3_wide_close
  description: "Webots replica, line of three in the wide plume (gamma = 1e-3), started centred and 0.1 m apart as in Fig 18.3."
  seed: 1
  duration: 600.0
  # growth rate: the thesis plug-in applies gamma = 1e-3 once per 32 ms step; plume_sim integrates
  # (7.16) per second, so the equivalent rate is 1e-3 / 0.032 = 0.03125 m^2/s.
  world: {scenario: wide_plume, time_step: 0.032, real_time_factor: 0.0, overrides: {growth_rate: 0.03125}}
  formation: formations/line3_webots.yaml
  params: [params/tracer_webots.yaml, params/drivers_sim.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}

  robots:
    - {name: k1, platform: khepera3, role: tracer, start: {x: 5.0, y: 2.1, z: 0.0, yaw: 0.0}}
    - {name: k2, platform: khepera3, role: tracer, start: {x: 5.0, y: 2.0, z: 0.0, yaw: 0.0}}
    - {name: k3, platform: khepera3, role: tracer, start: {x: 5.0, y: 1.9, z: 0.0, yaw: 0.0}}

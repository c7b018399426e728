# Wind tunnel, one Khepera III running the surge-cast baseline (Lochmatter & Martinoli), started where the method comparison (plume_bringup.experiments) starts its tunnel baseline runs: x = 0.7 m (13 m downwind of the source), 0.5 m right of the plume axis (recipe 'right' of 18.2.1 for one robot, without jitter).
mission:
  name: tunnel_surge_cast
  description: "Wind tunnel, one Khepera III running the surge-cast baseline (Lochmatter & Martinoli), started where the method comparison (plume_bringup.experiments) starts its tunnel baseline runs: x = 0.7 m (13 m downwind of the source), 0.5 m right of the plume axis (recipe 'right' of 18.2.1 for one robot, without jitter)."
  seed: 1
  duration: 390.0                  # s, the comparison timeout: 3 x 13.01 m (start to source) / 0.1 m/s
  world: {scenario: wind_tunnel, time_step: 0.032, real_time_factor: 0.0}
  params: [params/baseline_tunnel.yaml, params/drivers_sim.yaml, params/drivers_tunnel.yaml]
  end: {source_declared: true, reach_source_x: true}
  record: {enabled: true, segment_duration: 20.0, storage: mcap}

  robots:
    - {name: k1, platform: khepera3, role: baseline, start: {x: 0.7, y: 1.4, z: 0.0, yaw: 0.0}}

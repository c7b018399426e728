# Along-track/cross-track follower beside two in-line leaders (13.1-13.4, Fig 13.1).
mission:
  name: sideways
  description: "Follower 10 m to the right of two in-line lawnmower leaders (Fig 13.1)."
  seed: 1
  duration: 620.0
  world: {scenario: lagoon, time_step: 0.05, real_time_factor: 0.0, overrides: {outlier_probability: 0.0, acoustic_loss_probability: 0.0}}
  params: [params/follower_sideways.yaml, params/drivers_sim.yaml]
  end: {source_declared: false, reach_source_x: false}
  record: {enabled: true, segment_duration: 30.0, storage: mcap}
  robots:
    - {name: leader_a, platform: medusa, role: leader, start: {x: 300.0, y: 160.0, yaw: 3.141592653589793}, params: {leader: {leader_index: 0, partner_id: leader_b}}}
    - {name: leader_b, platform: medusa, role: leader, start: {x: 313.0, y: 160.0, yaw: 3.141592653589793}, params: {leader: {leader_index: 1, partner_id: leader_a}}}
    - {name: auv, platform: medusa, role: follower, start: {x: 306.5, y: 168.0, yaw: 3.141592653589793}}

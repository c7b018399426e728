# Range-based follower, full simulation (12.2, Fig 12.2): MEDUSA dynamics, alternating acoustic
# ranging every 2 s through the world's acoustic medium (sigma 0.2 m, 0.5 s reply latency),
# headings piggybacked on the replies; two surface leaders on a lawnmower in the lagoon.
# As in the thesis (12.2) no multipath outliers and no packet loss; the loss and outlier sweeps
# override them (results/follower.csv, python -m plume_bringup.experiments follower).
mission:
  name: lawnmower_full
  description: "Follower behind two lawnmower leaders, MEDUSA dynamics and acoustic ranging (Fig 12.2)."
  seed: 1
  duration: 620.0
  world: {scenario: lagoon, time_step: 0.05, real_time_factor: 0.0, overrides: {outlier_probability: 0.0, acoustic_loss_probability: 0.0}}
  params: [params/follower_full.yaml, params/drivers_sim.yaml]
  end: {source_declared: false, reach_source_x: false}
  record: {enabled: true, segment_duration: 30.0, storage: mcap}
  robots:
    - {name: leader_a, platform: medusa, role: leader, start: {x: 300.0, y: 166.5, yaw: 3.141592653589793}, params: {leader: {leader_index: 0, partner_id: leader_b}}}
    - {name: leader_b, platform: medusa, role: leader, start: {x: 300.0, y: 153.5, yaw: 3.141592653589793}, params: {leader: {leader_index: 1, partner_id: leader_a}}}
    - {name: auv, platform: medusa, role: follower, start: {x: 306.0, y: 158.0, yaw: 3.141592653589793}}

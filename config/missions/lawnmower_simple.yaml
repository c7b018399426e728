# Range-based follower, simplified simulation (12.1, Fig 12.1): unicycle kinematics (11.3-11.4),
# formation heading estimated from range rates (11.37-11.38), nothing piggybacked.
# Deviation: the thesis's continuous noiseless ranges exist only in the headless runner
# (range_follower.headless, scenario 'simplified'); in the ROS graph ranges come through the
# simulated modem, here with no range noise, no outliers and no loss (0.5 s reply latency kept:
# the modem drivers must use the same latency as the world).
mission:
  name: lawnmower_simple
  description: "Follower behind two lawnmower leaders, unicycle kinematics, heading from range rates (Fig 12.1)."
  seed: 1
  duration: 620.0
  world: {scenario: lagoon, time_step: 0.05, real_time_factor: 0.0, overrides: {range_noise_std: 0.0, outlier_probability: 0.0, acoustic_loss_probability: 0.0}}
  params: [params/follower_simplified.yaml, params/drivers_sim.yaml]
  end: {source_declared: false, reach_source_x: false}
  record: {enabled: true, segment_duration: 30.0, storage: mcap}
  robots:
    - {name: leader_a, platform: unicycle, role: leader, start: {x: 300.0, y: 166.5, yaw: 3.141592653589793}, params: {leader: {leader_index: 0, partner_id: leader_b}}}
    - {name: leader_b, platform: unicycle, role: leader, start: {x: 300.0, y: 153.5, yaw: 3.141592653589793}, params: {leader: {leader_index: 1, partner_id: leader_a}}}
    - {name: auv, platform: unicycle, role: follower, start: {x: 306.0, y: 158.0, yaw: 3.141592653589793}}

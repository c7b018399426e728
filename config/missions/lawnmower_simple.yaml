# Range-based follower, simplified vehicles (12.1, Fig 12.1): unicycle kinematics (11.3-11.4).
# Deviation: the thesis's simplified case (continuous noiseless ranges, heading from range
# rates 11.37-11.38, K_p^s = 1, K_i^s = 0.1, K_p^h = 1) is not reproduced (see
# src/range_follower/README.md). In both runners ranges
# come through the simulated modem every 2 s, alternating (no noise, outliers or loss; 0.5 s
# reply latency, which the modem drivers assume): with such ranges the range-rate heading and
# the simplified gains diverge (measured: eps ~ 60 m), so this mission uses the piggybacked
# heading and the full-simulation gains on the unicycle vehicles.
mission:
  name: lawnmower_simple
  description: "Follower behind two lawnmower leaders, the 12.1 unicycles on noiseless modem ranges with the piggybacked heading (Fig 12.1 vehicles; its continuous-range case is not reproduced)."
  seed: 1
  duration: 620.0
  world: {scenario: lagoon, time_step: 0.05, real_time_factor: 0.0, overrides: {range_noise_std: 0.0, outlier_probability: 0.0, acoustic_loss_probability: 0.0}}
  params: [params/follower_simplified.yaml, params/drivers_sim.yaml]
  end: {source_declared: false, reach_source_x: false}
  record: {enabled: true, segment_duration: 30.0, storage: mcap}
  robots:
    - {name: leader_a, platform: unicycle, role: leader, start: {x: 300.0, y: 166.5, yaw: 3.141592653589793}, params: {leader: {leader_index: 0, partner_id: leader_b}}}
    - {name: leader_b, platform: unicycle, role: leader, start: {x: 300.0, y: 153.5, yaw: 3.141592653589793}, params: {leader: {leader_index: 1, partner_id: leader_a}}}
    - {name: auv, platform: unicycle, role: follower, start: {x: 306.0, y: 158.0, yaw: 3.141592653589793}, params: {follower: {heading_source: piggyback, continuous_ranges: false, ranging_period: 2.0, kp_speed: 0.2, ki_speed: 0.005, kp_heading: 0.1, speed_max: 1.0, range_sigma: 0.2, range_process_noise: 0.01, outlier_gate: true}}}

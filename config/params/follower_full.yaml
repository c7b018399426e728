# Range-based follower and lawnmower leaders, full simulation of thesis 12.2 (MEDUSA dynamics,
# 2 s alternating acoustic ranges, piggybacked headings). Gains from 12.2.
/**/follower:
  ros__parameters:
    leader_ids: [leader_a, leader_b]
    formation: triangle
    heading_source: piggyback
    leader_separation: 13.0        # m, d
    desired_range: 13.0            # m
    kp_speed: 0.2                  # 1/s, K_p^s
    ki_speed: 0.005                # 1/s^2, K_i^s
    kp_heading: 0.1                # rad/m, K_p^h
    speed_min: 0.0                 # m/s
    speed_max: 1.0                 # m/s
    ranging_period: 2.0            # s, one request per slot, alternating (11.2.1)
    reply_timeout: 1.5             # s
    ranging_policy: alternate
    range_sigma: 0.2               # m
    range_process_noise: 0.01      # m^2/s^3
    outlier_gate: true
    relative_speed_bound: 1.5      # m/s, v_sup
    gate_accept_gain: 0.5          # k_a
    gate_relax_gain: 0.25          # k_r
    own_motion_compensation: false # thesis estimator: true feeds -v cos(alpha_i - psi) (11.5)
    # beyond the thesis (range_follower README, "Link robustness"); estimator: thesis selects
    # the 11.2 filters as printed (with leader_timeout: 0 the thesis's behaviour throughout)
    estimator: robust              # innovation gate + re-acquisition + own-motion compensation
    robust_process_noise: 0.001    # m^2/s^3, w of (11.40) for the compensated model
    innovation_gate_sigmas: 3.0    # k of |m - z_hat| <= k sqrt(P + R)
    innovation_gate_max: 3.0       # m
    reinit_gap: 60.0               # s
    reinit_consistent: 4
    reinit_tolerance: 0.75         # m
    leader_timeout: 40.0           # s: one leader silent -> hold on the other; both -> stop
    surface_when_lost: true
    odour_source: none
    control_period: 0.1            # s
/**/leader:
  ros__parameters:
    arrangement: side_by_side
    leader_separation: 13.0        # m
    speed: 0.5                     # m/s, v_f
    path_start_x: 300.0            # m (lagoon, upper right corner)
    path_start_y: 160.0            # m
    path_heading: 3.141592653589793
    leg_length: 60.0               # m (3 legs + 2 turns = 306 m, ~600 s at 0.5 m/s)
    legs: 3
    turn_radius: 20.0              # m
    first_turn: left
    control_period: 0.1            # s

# Formation plume tracer, Webots 3D evaluation (thesis 20.1-20.2, Table 20.1): the Webots gains
# of 18.1 (k_l = 200, N = 50) with the integral scaling laws (20.5)-(20.6), a flying robot
# (line3_flyer) or ground robots only (line3).
/**:
  ros__parameters:
    formation_file: line3_flyer
    finding_formation_file: diagonal3
    # Control and IR boards at 10 Hz (not the 32 ms Webots step) so that the 100-run tables
    # stay affordable; the odour and wind are still sampled every 32 ms (N = 50 -> 1.6 s).
    control_period: 0.1            # s
    axle_length: 0.0841            # m, Khepera III wheel base (plume_sim)
    wind_process_variance: 0.02    # rad^2/s
    wind_measurement_variance: 0.1 # rad^2
    max_filter_samples: 50         # N (18.1)
    share_expiry: 1.0              # s
    range_period: 0.1              # s
    stale_cycles: 3
    transient_edge_range: 0.25     # m
    pairwise_mean_ranges: true
    upwind_weight: 1.0
    centring_weight: 1.0
    formation_weight: 1.0
    # k_l of the order of our ground readings (the 17.9 rule); the Webots 200 of 18.1 makes the
    # formation oscillate in our units (alpha ~2 %, eps ~20 mm in a pilot of 4 runs)
    centring_gain: 1000.0
    centring_max: 0.5
    linear_gain: 0.07              # m/s for |u| = 1 (18.1)
    angular_gain: 0.5              # rad/s
    max_linear_speed: 0.1          # m/s
    max_angular_speed: 1.0         # rad/s
    crosswind_scaling: integral    # (20.5)
    crosswind_gain: 5.0e-5         # k_cw per s (1.5e-6 per 32 ms cycle, as in the tunnel)
    crosswind_scale_initial: 1.0
    crosswind_scale_min: 0.4       # x 0.5 m biases: 0.2 m half-span
    crosswind_scale_max: 3.0
    vertical_gain: 2.0e-5          # k_v of (20.6), per sensor unit per s
    vertical_scale_initial: 0.15   # m: the flyer starts at its lowest bias (20.2)
    vertical_scale_min: 0.15       # m (20.2)
    vertical_scale_max: 0.6        # m
    vertical_speed_gain: 0.07      # m/s per unit u_z
    max_vertical_speed: 0.1        # m/s
    altitude_min: 0.15             # m
    altitude_max: 0.6              # m
    upwind_scale: 1.0
    parked_threshold: 0.0
    finding_threshold: 50.0
    source_declaration: false

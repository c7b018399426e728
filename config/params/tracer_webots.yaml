# Formation plume tracer, Webots-like simulation (thesis 18.1): k_l = 200, k_cw = 0.2 with the
# proportional law (17.7), N = 50 samples (1.6 s at the 32 ms step), |u_w| = 1 -> 0.07 m/s.
/**:
  ros__parameters:
    formation_file: line3_webots
    finding_formation_file: diagonal3
    control_period: 0.032          # s, Webots step (18.1)
    axle_length: 0.0841            # m, Khepera III wheel base (plume_sim)
    wind_process_variance: 0.02    # rad^2/s
    wind_measurement_variance: 0.1 # rad^2
    max_filter_samples: 50         # N (18.1)
    share_expiry: 1.0              # s
    range_period: 0.032            # s
    stale_cycles: 3
    transient_edge_range: 0.25     # m
    pairwise_mean_ranges: true
    upwind_weight: 1.0
    centring_weight: 1.0
    formation_weight: 1.0
    centring_gain: 200.0           # k_l (18.1)
    centring_max: 0.5
    linear_gain: 0.07              # m/s for |u| = 1 (18.1)
    angular_gain: 0.5              # rad/s
    max_linear_speed: 0.1          # m/s
    max_angular_speed: 1.0         # rad/s
    crosswind_scaling: proportional  # (17.7)
    crosswind_gain: 0.2            # k_cw (18.1)
    crosswind_scale_initial: 0.3
    crosswind_scale_min: 0.2
    crosswind_scale_max: 1.5
    upwind_scale: 1.0
    parked_threshold: 0.0
    finding_threshold: 50.0
    source_declaration: false

# Formation plume tracer of the real Khepera III wind-tunnel trials (thesis 18.2), for the
# wind_tunnel_trial scenario: the thesis's tunnel gains k_l = 4000 (counts), k_cw = 1.5e-6,
# N = 5, IR boards at 5 Hz. Units: SI; odour in MiCS board counts (drivers_tunnel_trial.yaml).
# Keys are the declared parameters of formation_control/tracer_node (see its README table).
# Sources of each value: docs/fidelity.md.
/**:
  ros__parameters:
    formation_file: rectangle5_tunnel
    finding_formation_file: diagonal3
    control_period: 0.1            # s
    axle_length: 0.0841            # m, Khepera III wheel base (plume_sim)
    wind_process_variance: 0.02    # rad^2/s
    wind_measurement_variance: 0.1 # rad^2
    max_filter_samples: 5          # N (18.2)
    share_expiry: 1.0              # s
    range_period: 0.2              # s, IR boards at 5 Hz (18.2)
    stale_cycles: 3                # 17.2.3
    transient_edge_range: 0.25     # m
    pairwise_mean_ranges: true     # 17.2.1
    upwind_weight: 1.0             # k_w
    centring_weight: 1.0           # k_c
    formation_weight: 1.0          # k_f
    centring_gain: 4000.0          # k_l, counts (18.2)
    centring_max: 0.5              # u_c^max (17.9)
    linear_gain: 0.1               # m/s for |u| = 1 (our choice; thesis Webots 0.07)
    angular_gain: 0.5              # rad/s per unit u_y
    max_linear_speed: 0.15         # m/s
    max_angular_speed: 1.0         # rad/s
    crosswind_scaling: integral    # (17.14)
    crosswind_gain: 1.5e-5         # k_cw per s and count: the thesis 1.5e-6 per 0.1 s cycle (18.2)
    crosswind_scale_initial: 1.0
    crosswind_scale_min: 0.4       # 0.2 m half-span: Khepera 0.13 m + margin
    crosswind_scale_max: 3.0       # 1.5 m half-span inside the 4 m tunnel
    upwind_scale: 1.0
    parked_threshold: 0.0
    finding_threshold: 50.0
    source_declaration: false

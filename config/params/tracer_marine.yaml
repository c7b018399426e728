# Marine leader mode (thesis 24.2, 25.1): k_cw = 5e-2, k_l = 2e-2, k_f = 0.5, k_w = k_c = 1,
# freshness (24.1) through a 4 s max filter. The leaders are given only the base current
# (current_direction, current_speed: 0.05 m/s, 25.1); the world's current is non-uniform
# (flow model marine_current of the marine_* missions).
/**:
  ros__parameters:
    formation_file: marine_triangle
    finding_formation_file: ''
    control_period: 0.5            # s
    odour_input: salinity          # freshness from the salinity probe (24.1)
    marine_leader: true
    # S_max of (24.1), ppt. The thesis suggests 50 ppt without local data; with a known ambient
    # of 35 ppt (25.1) we use it: with 50, every vehicle reads ~15 outside the plume and (24.8)
    # grows s_cw to the (24.16) bound before the plume is reached (measured: eps ~ 35 m).
    salinity_bound: 35.0
    max_filter_window: 4.0         # s (24.1)
    share_expiry: 3.0              # s
    upwind_weight: 1.0             # k_w
    centring_weight: 1.0           # k_c
    formation_weight: 0.5          # k_f (25.1)
    centring_gain: 0.02            # k_l (25.1)
    centring_max: 0.5
    crosswind_scaling: integral    # (24.8)
    crosswind_gain: 0.05           # k_cw (25.1)
    crosswind_scale_initial: 1.0
    crosswind_scale_min: 0.5
    crosswind_scale_max: 3.0       # further clipped by (24.16)
    current_direction: 0.0         # rad, map: the current flows to -x, so it comes from +x
    current_speed: 0.05            # m/s (25.1)
    # (24.12) reads v = |u| m/s; |u| ~ 1.05 up-flow, so the literal law drives the leaders at
    # ~1 m/s and the AUV falls ~12 m behind (docs/deviations.md, row part_v_speed_gain_1).
    # 0.5 m/s per unit urge gives the 0.5 m/s leader speed of Part III (12.1, 12.2).
    speed_gain: 0.5                # m/s per unit urge
    max_speed: 1.0                 # m/s
    base_distance: 10.0            # d, m
    follower_depth: 0.5            # D, m (25.1 AUV profile at 0.5 m)
    park_until_odour: false

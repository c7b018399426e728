# Part V follower (24.3, 25): the Part III controller unchanged behind two tracer leaders in
# marine leader mode (config/params/tracer_marine.yaml, formation marine_triangle: d = 10 m),
# at depth D = 0.5 m, relaying its max-filtered freshness (24.1) in every ranging request.
/**/follower:
  ros__parameters:
    leader_ids: [leader_a, leader_b]   # marine_triangle: leader_a at -d/2 (right), leader_b +d/2
    leader_separation: 10.0            # m, d (base_distance of the tracer)
    desired_range: 10.0                # m
    depth: 0.5                         # m, D
    kp_speed: 0.2
    ki_speed: 0.005
    kp_heading: 0.1
    scale_adjustment: false            # true: d_f of (26.1) with s_cw from the replies
    variable_depth: false              # true: depth s_v D (26.2)
    odour_source: salinity
    control_period: 0.1                # s; set here because tracer_marine.yaml's /** sets 0.5
    # Part V is measured with the thesis's range filters (11.39-11.43); the robust estimator
    # and the silent-leader behaviour (range_follower README) are not measured on it yet
    estimator: thesis
    leader_timeout: 0.0                # s, off
    # S_max of (24.1), ppt: must be the tracers' value (tracer_marine.yaml, ambient 35 ppt).
    # With 50 the AUV relayed c ~ 15 outside the plume, (24.8)
    # shrank s_cw to its minimum within a second and the leaders' turn towards each other
    # threw the follower's heading filter (11.2.3) off: ranges grew to > 100 m.
    salinity_bound: 35.0

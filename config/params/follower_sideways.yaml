# Sideways formation of thesis 13 (Fig 13.1): in-line leaders (B 13 m behind A), follower
# 10 m to their right, along-track/cross-track laws (13.1-13.4).
/**/follower:
  ros__parameters:
    leader_ids: [leader_a, leader_b]   # front, back
    formation: along_cross
    leader_separation: 13.0            # m, L
    side: -1                           # right
    desired_cross: -10.0               # m
    kp_speed: 0.2
    ki_speed: 0.005
    kp_heading: 0.05
    # the thesis's range filters (11.39-11.43): the robust estimator's own-motion input is the
    # triangle's (11.5)-(11.7); the along/cross-track follower is not measured with it
    estimator: thesis
    leader_timeout: 0.0                # s, off (the silent-leader hold is the triangle's)
    ki_heading: 0.0005
    nominal_speed: 0.5                 # m/s, v_nom
    heading_correction_limit: 1.0471975511965976   # rad, pi/3
    odour_source: none
/**/leader:
  ros__parameters:
    arrangement: in_line
    leader_separation: 13.0

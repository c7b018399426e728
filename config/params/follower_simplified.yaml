# Simplified simulation of thesis 12.1: unicycle, continuous ranges, heading from range rates
# (11.37-11.38). Gains from 12.1. Continuous ranges need a range source at the control rate,
# which neither runner has (ranges come only through the modem, every 2 s): no mission runs
# these values as they are (lawnmower_simple.yaml overrides them; src/range_follower/README.md).
/**/follower:
  ros__parameters:
    leader_ids: [leader_a, leader_b]
    heading_source: range_rates
    continuous_ranges: true
    estimator: thesis              # 12.1 as printed (the robust estimator: range_follower README)
    leader_timeout: 0.0            # s, off
    outlier_gate: false
    range_sigma: 0.01              # m
    range_process_noise: 1.0       # m^2/s^3
    kp_speed: 1.0
    ki_speed: 0.1
    kp_heading: 1.0
    speed_max: 1.5                 # m/s
    odour_source: none

# Wind-tunnel trials (18.2): IR boards at 5 Hz; the wind error of the real thermistor board,
# which is directional, 5-8 deg normally distributed (5.3.1), instead of the Webots axis
# noise of (7.14). Load after drivers_sim.yaml.
/**/range_bearing_driver:
  ros__parameters:
    rate: 5.0                  # Hz, tunnel trials
/**/wind_driver:
  ros__parameters:
    sigma_axis: 0.0            # m/s, no (7.14) axis noise on the real board
    sigma_direction: 0.11      # rad, ~6.5 deg, middle of the measured 5-8 deg (5.3.1)

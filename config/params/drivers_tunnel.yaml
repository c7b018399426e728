# Wind-tunnel trials (18.2): IR boards at 5 Hz, real-board directional wind noise (5.3.1).
# Load after drivers_sim.yaml.
/**/range_bearing_driver:
  ros__parameters:
    rate: 5.0                  # Hz, tunnel trials
/**/wind_driver:
  ros__parameters:
    sigma_direction: 0.11      # rad, ~6.5 deg, middle of the measured 5-8 deg (5.3.1)

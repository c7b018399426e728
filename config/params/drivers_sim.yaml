# Simulated sensor drivers (sensor_drivers sim_*_node), thesis defaults. Units: SI, radians.
# Keys are the declared parameters of each node (src/sensor_drivers/README.md); node names
# are the drivers' names, so this file can be shared by every robot (/** matches any namespace).
/**/wind_driver:
  ros__parameters:
    rate: 10.0                 # Hz
    sigma_axis: 0.1            # m/s, sigma_a of (7.14)
    sigma_direction: 0.0       # rad, real board 5-8 deg (0.087-0.140 rad) when enabled
/**/odour_driver:
  ros__parameters:
    rate: 20.0                 # Hz
    rise_90: 0.13              # s, response to 90 % (5.3.2)
    decay_10: 0.41             # s, recovery to 10 % (5.3.2)
    baseline: 0.0              # sensor units, additive clean-air offset
    noise: 0.0                 # sensor units (7.2.2: transduction noise negligible)
    baseline_window: 0.0       # s, start-up baseline average (180 s on hardware)
/**/range_bearing_driver:
  ros__parameters:
    rate: 10.0                 # Hz (5.3.3)
    range_rel_sigma: 0.1       # 10 % range standard error (5.3.3)
    bearing_sigma: 0.15        # rad (5.3.3)
    max_range: 0.0             # m, 0 = unlimited (occlusion: the world's line of sight)
/**/salinity_driver:
  ros__parameters:
    rate: 10.0                 # Hz
    sigma: 0.1                 # ppt, half-normal sensor noise (25.1)
    noise: half_normal
    ambient: 35.0              # ppt
/**/gps_compass_driver:
  ros__parameters:
    rate: 5.0                  # Hz
    position_sigma: 0.02       # m (RTK; 24.1 treats GPS as error-free)
    heading_sigma: 0.01        # rad
/**/modem_driver:
  ros__parameters:
    sound_speed: 1500.0        # m/s, must match the world's acoustic.sound_speed
    reply_latency: 0.5         # s, must match acoustic.reply_latency
    frame_duration: 0.05       # s, must match acoustic.frame_duration
    bit_rate: 0.0              # bit/s, must match acoustic.bit_rate
    range_timeout: 6.0         # s

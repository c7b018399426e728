# Sensor boards of the real Khepera III wind-tunnel trials (18.2), for the wind_tunnel_trial
# scenario; load after drivers_sim.yaml. Every value, where it comes from and the figure it
# matches: docs/fidelity.md. Units: SI, radians; odour in MiCS board counts.
/**/odour_driver:
  ros__parameters:
    rate: 20.0                 # Hz, board stream (sample_interval_ms 50)
    rise_90: 0.13              # s, response to 90 % (5.3.2, Fig 5.5a)
    decay_10: 0.41             # s, recovery to 10 % (5.3.2, Fig 5.5b)
    gain: 10.0                 # counts per world unit: mean reading ~ k_l (rule of 17.9)
    exponent: 1.0              # linear response (no response calibration, 5.3.2)
    baseline: 18000.0          # counts, clean-air raw reading of the 16-bit converter
    noise: 60.0                # counts, read noise
    drift_std: 8.0             # counts/sqrt(s), baseline random walk
    drift_rate: 0.0            # counts/s
    saturation: 65535.0        # counts, 16-bit full scale
    quantum: 1.0               # counts, integer converter output
    baseline_window: 180.0     # s, three minutes of clean air before each trial (5.3.2)
    baseline_before_start: true
/**/wind_driver:
  ros__parameters:
    rate: 10.0                 # Hz
    sigma_axis: 0.0            # m/s, no (7.14) axis noise on the real board
    sigma_direction: 0.11      # rad, ~6.5 deg, middle of the measured 5-8 deg (5.3.1)
    direction_drift_sigma: 0.05  # rad, slow error left after the Kalman filter (Fig 18.12)
    direction_drift_tau: 20.0  # s
/k4/wind_driver:
  ros__parameters:
    direction_bias: 0.17       # rad, ~10 deg: the one biased board of Fig 18.12 (a five-robot
                               # run; k4 is only in the five-robot formations)
/**/range_bearing_driver:
  ros__parameters:
    rate: 5.0                  # Hz, tunnel trials (18.2)
    range_rel_sigma: 0.1       # 10 % range standard error (5.3.3)
    bearing_sigma: 0.15        # rad (5.3.3)
    emitter_bias_ids: [k1, k3]         # boards with a power difference (17.2.1)
    emitter_bias_factors: [0.9, 1.1]   # range factor: k1 seen 10 % closer, k3 10 % farther

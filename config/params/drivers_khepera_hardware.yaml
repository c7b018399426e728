# Serial hardware drivers on a Khepera III with the DISAL boards behind a serial bridge
# (src/sensor_drivers/PROTOCOLS.md). Ports are examples: use /dev/serial/by-id/... paths.
/**/wind_driver:
  ros__parameters:
    port: /dev/ttyS1
    baud_rate: 115200
    protocol: binary
    calibration_file: ''       # set to the board's 64-direction file (wind_calibration_node)
    sample_interval_ms: 50
/**/odour_driver:
  ros__parameters:
    port: /dev/ttyS2
    baud_rate: 115200
    protocol: binary
    sensor_index: 0
    baseline_window: 180.0     # s, three-minute start-up baseline (5.3.2)
    pump_id: 1
    pump_speed: 0              # fastest (0) .. off (4096)
/**/range_bearing_driver:
  ros__parameters:
    port: /dev/ttyS3
    baud_rate: 115200
    protocol: binary
    calibration_file: ''       # toolbox format, e.g. config/calibration/relativepositionboard.example
    rate: 10.0
/**/base_driver:
  ros__parameters:
    port: /dev/ttyS0
    platform: khepera
    axle_length: 0.0841        # m
    ticks_per_metre: 147816.0
    max_wheel_speed: 0.3       # m/s

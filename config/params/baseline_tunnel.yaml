# Single-robot baseline plume tracer, wind-tunnel replica (18.2): the gains the method
# comparison uses for its tunnel runs (formation_control.core.baselines.BaselineParams defaults).
# Units: SI, radians; odour in sensor units (the OdourReading.value of the driver).
# Keys are the declared parameters of formation_control/baseline_node (see its README table);
# scoped to the node named baseline, so the robot's other nodes do not see them.
/**/baseline:
  ros__parameters:
    method: surge_cast             # surge_cast | casting | upwind
    control_period: 0.1            # s, as the tracer's
    axle_length: 0.0841            # m, Khepera III wheel base (plume_sim)
    speed: 0.1                     # m/s, the tracer's tunnel linear_gain
    heading_gain: 2.0              # 1/s, omega = gain * heading error
    max_angular_speed: 1.0         # rad/s, as the tracer's
    odour_threshold: 50.0          # sensor units, the tracer's finding_threshold
    lost_time: 1.0                 # s without a detection = plume lost
    wind_time_constant: 1.0        # s, circular low-pass of the upwind heading
    cast_distance: 0.5             # m, first cast leg (0.5 m in the 3.5 m tunnel)
    cast_growth: 0.5               # fraction of cast_distance added per leg
    cast_max_amplitude: 1.5        # m, zig-zag cap (inside the tunnel from the plume axis)
    casting_angle: 0.7853981633974483   # rad, pi/4 (casting method only)

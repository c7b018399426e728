# Full-3D formation tracing (beyond the thesis): the 3D tracer of tracer_webots_3d.yaml for a
# formation of flyers only (square5_flyers), with the vertical centring urge (the (17.9)
# logistic of c_t - c_b on the vertical axis) and the crosswind centring over every layer.
# Load after tracer_webots_3d.yaml.
/**:
  ros__parameters:
    formation_file: square5_flyers
    finding_formation_file: ''
    axle_length: 0.1054            # m, the flyers are Khepera IV (20.2)
    vertical_centring_gain: 1.0    # k_z: (17.9) on the vertical axis, |u_z| <= u_c^max
    # fixed vertical spacing: (20.6) needs a ground layer (c_b), which this formation has not
    vertical_gain: 0.0
    vertical_scale_initial: 0.3    # m between the bottom and the top layer
    vertical_scale_min: 0.3
    vertical_scale_max: 0.3
    altitude_min: 0.1              # m, the flyers' vertical limits (mission z_limits)
    altitude_max: 1.9

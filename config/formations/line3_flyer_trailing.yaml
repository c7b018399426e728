# 3D formation of the wind-tunnel run of 20.2 (Figs 20.2-20.3): three ground robots in a
# crosswind line and the flying robot centred crosswind, trailing 1 m behind the line so as
# not to hide the ground robots from the overhead camera. Its height is s_v * 1 m (20.4).
formation:
  name: line3_flyer_trailing
  robots: [k1, k2, k3, f1]
  upwind_bias: [0.0, 0.0, 0.0, -1.0]
  crosswind_bias: [0.5, 0.0, -0.5, 0.0]
  vertical_bias: [0.0, 0.0, 0.0, 1.0]
  edges: [[k1, k2], [k2, k3], [k2, f1], [k1, f1], [k3, f1]]

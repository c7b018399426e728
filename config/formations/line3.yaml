# Three-robot crosswind line (18.1.1, Fig 18.2a / 18.13b): b_uw = [0 0 0], b_cw = [1 0 -1].
# Biases in metres in the wind frame (uw upwind, cw left of upwind), before scaling (17.6).
formation:
  name: line3
  robots: [k1, k2, k3]
  upwind_bias: [0.0, 0.0, 0.0]
  crosswind_bias: [0.5, 0.0, -0.5]
  edges: [[k1, k2], [k2, k3]]

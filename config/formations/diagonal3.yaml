# Plume-finding diagonal (19.1): b_uw = b_cw = [-1 0 1]; spacing from the wind-speed laws
# (19.2)-(19.3), so the biases are unit-less multiples of s_uw and s_cw (m).
formation:
  name: diagonal3
  robots: [k1, k2, k3]
  upwind_bias: [-1.0, 0.0, 1.0]
  crosswind_bias: [-1.0, 0.0, 1.0]
  edges: [[k1, k2], [k2, k3]]

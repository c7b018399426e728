# Three-robot inverted V (Fig 18.13c): apex upwind on the centre line.
formation:
  name: inverted_v3
  robots: [k1, k2, k3]
  upwind_bias: [0.0, 0.35, 0.0]
  crosswind_bias: [0.5, 0.0, -0.5]
  edges: [[k1, k2], [k2, k3], [k1, k3]]

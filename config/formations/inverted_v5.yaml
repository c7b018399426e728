# Five-robot inverted V (Fig 18.13a): apex upwind on the centre line, arms trailing downwind.
formation:
  name: inverted_v5
  robots: [k1, k2, k3, k4, k5]
  upwind_bias: [0.0, 0.25, 0.5, 0.25, 0.0]
  crosswind_bias: [0.5, 0.25, 0.0, -0.25, -0.5]
  edges: [[k1, k2], [k2, k3], [k3, k4], [k4, k5], [k2, k4]]

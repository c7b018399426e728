# Three-robot crosswind line of the Webots runs (18.1.1, Fig 18.3): b_cw = [1 0 -1] m.
formation:
  name: line3_webots
  robots: [k1, k2, k3]
  upwind_bias: [0.0, 0.0, 0.0]
  crosswind_bias: [1.0, 0.0, -1.0]
  edges: [[k1, k2], [k2, k3]]

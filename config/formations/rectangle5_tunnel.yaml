# Five-robot rectangle of the wind-tunnel trials (Fig 18.9): the centre robot moved to the
# middle of the rectangle so inter-robot distances are even; every corner is the end of three
# edges (two perimeter sides and the centre), the centre of four.
formation:
  name: rectangle5_tunnel
  robots: [k1, k2, k3, k4, k5]
  upwind_bias: [0.0, 0.5, 0.25, 0.5, 0.0]
  crosswind_bias: [0.5, 0.5, 0.0, -0.5, -0.5]
  edges: [[k1, k2], [k2, k4], [k4, k5], [k5, k1], [k1, k3], [k2, k3], [k4, k3], [k5, k3]]

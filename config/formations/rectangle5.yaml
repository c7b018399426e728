# Five-robot rectangle of the Webots runs (18.1.2, Fig 18.2b): four vertices and one robot at
# the centre of the rear edge, b_uw = [0 1 0 1 0], b_cw = [1 1 0 -1 -1] (x 0.5 m), each robot
# linked to its two closest neighbours along the perimeter.
formation:
  name: rectangle5
  robots: [k1, k2, k3, k4, k5]
  upwind_bias: [0.0, 0.5, 0.0, 0.5, 0.0]
  crosswind_bias: [0.5, 0.5, 0.0, -0.5, -0.5]
  edges: [[k1, k2], [k2, k4], [k4, k5], [k5, k3], [k3, k1]]

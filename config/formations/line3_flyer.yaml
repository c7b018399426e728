# 3D formation of Chapter 20: three ground robots in a crosswind line and one flying robot
# centred crosswind above the centre robot. The flyer's height is s_v * 1 m (20.4), bounded.
formation:
  name: line3_flyer
  robots: [k1, k2, k3, f1]
  upwind_bias: [0.0, 0.0, 0.0, 0.0]
  crosswind_bias: [0.5, 0.0, -0.5, 0.0]
  vertical_bias: [0.0, 0.0, 0.0, 1.0]
  edges: [[k1, k2], [k2, k3], [k2, f1], [k1, f1], [k3, f1]]

# Marine triangle (24.2-24.5, Fig 24.1): V = {1, 2, 3}, E = {(2, 3)}. Vehicle 1 is the AUV
# follower (its bias only classifies its relayed odour as centre), 2 and 3 the surface leaders
# at -d/2 and +d/2 cross-flow, with base distance d = 10 m.
formation:
  name: marine_triangle
  robots: [auv, leader_a, leader_b]
  follower: auv
  upwind_bias: [-1.0, 0.0, 0.0]
  crosswind_bias: [0.0, -5.0, 5.0]
  edges: [[leader_a, leader_b]]

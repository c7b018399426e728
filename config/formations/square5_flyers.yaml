# Full-3D formation (beyond the thesis; 20.2 names the need): five flying robots in a crosswind-
# vertical square with one at its centre, all in the same crosswind plane. Left-top f1, right-
# top f2, centre f3, left-bottom f4, right-bottom f5; the vertical biases are s_v * (0, 0.5, 1)
# m (20.4), so the formation has no ground layer and its height is free: the vertical
# centring urge (vertical_centring_gain) moves it to the plume's height, the crosswind
# centring (17.9) and scaling (20.5) take the left / centre / right flyers of every layer.
formation:
  name: square5_flyers
  robots: [f1, f2, f3, f4, f5]
  upwind_bias: [0.0, 0.0, 0.0, 0.0, 0.0]
  crosswind_bias: [0.5, -0.5, 0.0, 0.5, -0.5]
  vertical_bias: [1.0, 1.0, 0.5, 0.0, 0.0]
  edges: [[f1, f2], [f2, f5], [f5, f4], [f4, f1], [f1, f3], [f2, f3], [f4, f3], [f5, f3]]

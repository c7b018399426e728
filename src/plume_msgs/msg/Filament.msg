# One odour filament (puff) of the filament plume model (7.15-7.17).

geometry_msgs/Point position    # m, filament centre in the map frame
float64 width                   # m, filament width (standard deviation of the Gaussian kernel)

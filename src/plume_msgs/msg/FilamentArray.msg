# The plume state the world publishes for simulated odour sensors (and RViz/Foxglove).

std_msgs/Header header          # stamp: world time of the snapshot; frame_id: "map"
float64 molecules_per_filament  # molecules (arbitrary amount units) carried by each filament
float64 concentration_scale     # factor mapping kernel sums to sensor units
float64[] x                     # m, filament centres x (map frame)
float64[] y                     # m, filament centres y
float64[] z                     # m, filament centres z
float64[] width                 # m, filament widths

# One water salinity sample from a conductivity probe on a marine vehicle.

std_msgs/Header header          # stamp: sample time; frame_id: <robot>/salinity_probe
string robot_id                 # vehicle that carries the probe
float64 salinity                # ppt (practical salinity, g/kg), 0 = fresh, ~35 = ambient sea water
float64 salinity_variance       # ppt^2, measurement variance (0 if unknown)
float64 depth                   # m, probe depth below the surface (positive down)
float64 temperature             # degC, water temperature (NaN if not measured)
float64 conductivity            # S/m, raw conductivity (NaN if not measured)

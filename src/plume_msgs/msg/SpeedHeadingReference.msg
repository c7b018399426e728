# Speed-and-heading (and depth) reference for a MEDUSA-class vehicle's inner loops
# (24.12-24.13, 11.15, 11.20).

std_msgs/Header header          # stamp: reference time; frame_id: "map"
float64 speed                   # m/s, surge speed reference (>= 0)
float64 heading                 # rad, heading reference in the map frame, CCW from x (REP-103 ENU)
float64 depth                   # m, depth reference, positive down (0 for surface vehicles)

# Relative position of one neighbour as measured by the IR range-and-bearing board
# (or, in 3D, with elevation). Frame: the observer's <robot>/base_link.

std_msgs/Header header          # stamp: measurement time; frame_id: <observer>/base_link
string observer_id              # robot that made the measurement
string neighbour_id             # robot that was seen (emitter id)
uint8 neighbour_number          # numeric emitter id on the IR board (0..31)
float64 range                   # m, distance to the neighbour
float64 bearing                 # rad, azimuth of the neighbour in the observer frame, (-pi, pi], CCW+
float64 elevation               # rad, elevation above the observer's x-y plane (0 in 2D)
float64 range_variance          # m^2 (0 if unknown)
float64 bearing_variance        # rad^2 (0 if unknown)
float64 signal_strength         # board units, summed strength of the strongest sectors (0 if n/a)

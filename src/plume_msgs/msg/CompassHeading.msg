# Heading from a compass or the vehicle's attitude sensor.

std_msgs/Header header          # stamp: sample time; frame_id: <robot>/base_link
float64 heading                 # rad, heading in the map frame (ENU, CCW from east/x), (-pi, pi]
float64 heading_variance        # rad^2 (0 if unknown)

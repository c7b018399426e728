# Internal state of the acoustic range-based follower (Part III), published every control cycle.

std_msgs/Header header          # stamp: control cycle time
string robot_id                 # follower vehicle
float64 common_mode_error       # m, epsilon (11.1): mean range error to the two leaders
float64 differential_mode_error # m, delta (11.2): difference of the two ranges
float64 range_a                 # m, filtered range to leader A (11.39-11.41)
float64 range_b                 # m, filtered range to leader B
float64 range_rate_a            # m/s, filtered range rate to leader A
float64 range_rate_b            # m/s, filtered range rate to leader B
float64 desired_range           # m, d_f: desired range to each leader (26.1 scaled)
float64 formation_heading       # rad, formation (leaders') heading estimate, map frame
float64 commanded_speed         # m/s, speed reference sent to the inner loop (11.15)
float64 commanded_heading       # rad, heading reference sent to the inner loop (11.20)
float64 commanded_depth         # m, depth reference (26.2); 0 at the surface
uint32 outliers_rejected        # count of ranges rejected by the gate (11.42-11.43)
uint32 ranges_received          # count of accepted ranges
uint32 replies_missing          # count of ranging requests with no reply
float64 max_filtered_odour      # follower's own max-filtered odour sent in requests (24.1)

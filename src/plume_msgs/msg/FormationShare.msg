# Robot-to-robot radio broadcast (Khepera Wi-Fi, ASV radio) on the shared topic /formation/share.
# Carries what each robot contributes to the distributed tracer (17.2.1, 24.2).

std_msgs/Header header          # stamp: time of the broadcast; frame_id: "map" when position is set
string robot_id                 # sender
float64 max_filtered_odour      # sender's sliding-window maximum of its odour reading (sensor units)
string[] neighbour_ids          # neighbours the sender measured this cycle
float64[] neighbour_ranges      # m, range to each of neighbour_ids (same order)
bool has_position               # true when position/heading below are valid (ASVs with GPS)
geometry_msgs/Point position    # m, sender position in the map frame
float64 heading                 # rad, sender heading in the map frame, CCW from x
float64 crosswind_scale         # dimensionless, sender's current s_cw (0 if n/a)
float64 relayed_odour           # follower's odour relayed by a leader (24.1), sensor units; NaN if none

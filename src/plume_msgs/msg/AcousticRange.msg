# One completed acoustic ranging exchange, as seen by the requester (the follower).

std_msgs/Header header          # stamp: time the reply was received; frame_id: <requester>/base_link
string requester_id             # vehicle that asked (follower)
string responder_id             # vehicle that answered (leader)
float64 range                   # m, estimated distance from two-way travel time
float64 travel_time             # s, one-way acoustic travel time used for the range
float64 round_trip_time         # s, request send to reply receive, including responder latency
float64 sound_speed             # m/s, sound speed used to convert time to range
bool has_heading                # true when the reply carried the responder's heading (11.2.3)
float64 responder_heading       # rad, decoded responder heading, (-pi, pi]
bool has_crosswind_scale        # true when the reply carried s_cw (26.1)
float64 crosswind_scale         # dimensionless, decoded crosswind scale factor s_cw
bool has_vertical_scale         # true when the reply carried s_v / depth command (26.2)
float64 vertical_scale          # dimensionless, decoded vertical scale factor s_v
uint8[] payload                 # raw reply payload bytes

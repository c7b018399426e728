# Internal state of one formation plume tracer (Part IV), published every control cycle.

uint8 MODE_PARKED = 0           # waiting for the first non-zero odour reading
uint8 MODE_FINDING = 1          # plume finding with the diagonal formation (19.1-19.3)
uint8 MODE_TRACING = 2          # upwind formation tracing (17.5-17.13)
uint8 MODE_WINDLESS = 3         # windless tracing with compass heading (19.4-19.7)
uint8 MODE_SOURCE_DECLARED = 4  # source declared (19.2); formation stopped
uint8 MODE_STOPPED = 5          # stopped by the operator or end of mission

std_msgs/Header header          # stamp: control cycle time
string robot_id                 # robot running the tracer
uint8 mode                      # one of MODE_*
float64 upwind_scale            # s_uw, dimensionless (17.6)
float64 crosswind_scale         # s_cw, dimensionless (17.7 / 17.14)
float64 vertical_scale          # s_v, dimensionless (20.4-20.6); 1 in 2D
float64 mean_left               # c_l, mean max-filtered odour of left robots (sensor units)
float64 mean_centre             # c_c, mean of centre robots
float64 mean_right              # c_r, mean of right robots
float64 mean_front              # mean of front robots (19.2)
float64 mean_back               # mean of back robots (19.2)
float64 mean_top                # mean of top robots (20.x); NaN in 2D
float64 mean_bottom             # mean of bottom robots (20.x); NaN in 2D
float64 wind_direction          # rad, filtered wind-from direction in the robot frame (17.1-17.2)
float64 wind_direction_map      # rad, filtered wind-from direction in the map frame (NaN if unknown)
float64 wind_speed              # m/s, wind speed estimate
float64 max_filtered_odour      # own sliding-window maximum odour (sensor units)
float64 linear_velocity         # m/s, commanded v (17.12)
float64 angular_velocity        # rad/s, commanded omega (17.13)
float64 heading_reference       # rad, commanded heading (marine 24.13); NaN for Kheperas
string[] active_neighbours      # neighbours currently in the graph (static + transient, not stale)
bool source_declared            # true once the source is declared (19.2)

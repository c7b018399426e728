# Latched description of the simulated (or real) mission world. QoS: transient local, depth 1.

std_msgs/Header header          # stamp: world start; frame_id: "map"
string scenario                 # scenario name, e.g. "tunnel_rectangle5"
uint32 seed                     # random seed of the world
geometry_msgs/Point arena_min   # m, lower corner of the arena (map frame)
geometry_msgs/Point arena_max   # m, upper corner of the arena (map frame)
geometry_msgs/Point source_position  # m, odour source centre (map frame)
float64 source_radius           # m, radius of the source
geometry_msgs/Vector3 mean_flow # m/s, mean wind/current velocity (map frame, direction it blows TO)
string[] robot_ids              # robots in the mission
float64 time_step               # s, world integration step

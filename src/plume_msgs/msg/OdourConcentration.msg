# Noise-free odour concentration at one robot's odour sensor, from the world simulation (truth).
# Published by the world on <robot>/ground_truth/odour after every world step; the simulated
# odour driver turns it into an OdourReading with its sensor rig (response, baseline, noise).
# QoS: reliable, depth 10.

std_msgs/Header header                # stamp: world (sim) time of the evaluation; frame_id: "map"
string robot_id                       # robot that carries the sensor, e.g. "k1"
geometry_msgs/Point sensor_position   # m, map frame: where the concentration was evaluated
float64 concentration                 # world concentration units: (7.17) of the filament plume;
                                      # freshness ambient - salinity (ppt) in the freshwater world

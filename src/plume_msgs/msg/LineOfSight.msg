# Line of sight from one robot to every other robot, from the world simulation (truth).
# Published by the world on <robot>/ground_truth/line_of_sight with the ground-truth odometry;
# the simulated IR range-and-bearing driver measures only the neighbours visible here. A path
# is blocked when it crosses a third robot's body (a vertical cylinder of the vehicle's radius
# and height); the end points are the tops of the IR boards. QoS: reliable, depth 10.

std_msgs/Header header                # stamp: world (sim) time; frame_id: "map"
string observer_id                    # robot whose board looks, e.g. "k1"
string[] robot_ids                    # every other robot of the mission
bool[] visible                        # visible[i]: the path to robot_ids[i] is clear

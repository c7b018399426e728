# Wheel travel increments of a differential-drive robot (Khepera), used by odometry and by the
# wind Kalman filter's odometry input (17.1).

std_msgs/Header header          # stamp: end of the increment interval; frame_id: <robot>/base_link
float64 left_increment          # m, left wheel travel since the previous message
float64 right_increment         # m, right wheel travel since the previous message
float64 interval                # s, duration the increments cover
int64 left_ticks                # raw encoder count (absolute, hardware only; 0 in simulation)
int64 right_ticks               # raw encoder count (absolute, hardware only; 0 in simulation)

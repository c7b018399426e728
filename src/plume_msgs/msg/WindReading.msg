# One wind (or water-current) sample from an anemometer.
# Direction convention (17.1): the angle the flow COMES FROM, measured in the robot frame
# (<robot>/base_link, REP-103: x forward, y left, counter-clockwise positive), radians in (-pi, pi].

std_msgs/Header header          # stamp: sample time; frame_id: <robot>/base_link
string robot_id                 # robot that carries the sensor
float64 direction               # rad, direction the flow comes from, robot frame, (-pi, pi]
float64 direction_variance      # rad^2, variance of direction (0 if unknown)
float64 speed                   # m/s, flow speed magnitude (NaN if the sensor cannot measure it)
float64 speed_variance          # (m/s)^2, variance of speed (0 if unknown)
float64 log_likelihood          # log-likelihood of the chosen direction (thermistor board); 0 if n/a
uint16[] thermistor_raw         # raw NTC ADC values (6 on the DISAL board); empty when simulated

# All neighbours an observer measured in one IR board cycle.

std_msgs/Header header          # stamp: cycle time; frame_id: <observer>/base_link
string observer_id              # robot that made the measurements
RangeBearing[] measurements     # one per visible neighbour

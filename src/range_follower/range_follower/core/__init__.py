"""ROS-free core of the acoustic range-based follower (thesis Part III, 24.3, 26)."""

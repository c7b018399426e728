cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

# Only tf2_msgs/msg/TFMessage, with the upstream name and definition (geometry2, Jazzy), so
# that every ROS tool recognises /tf and /tf_static: no tf2_msgs wheel is served here.
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

# mimic's own messages (idl/*.idl) and the ROS 2 message types mimic speaks on the wire
# (idl/ros2/*.idl: ROS 2's DDS names and layouts; docs/ros2.md): one type system, one library.
mimic_idl_library(mimic_msgs IDL
  common.idl body.idl video.idl devices.idl robot.idl safety.idl
  ros2/builtin_interfaces.idl ros2/std_msgs.idl ros2/geometry_msgs.idl ros2/sensor_msgs.idl
  ros2/tf2_msgs.idl ros2/trajectory_msgs.idl ros2/rmw_dds_common.idl)

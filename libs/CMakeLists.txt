# Libraries: what processes link, never a process themselves (docs/architecture.md, "The tree").
#   core         DDS facade, runtime (CLI, config, logging, lifecycle, health), clock, e-stop latch, PNG
#   motion       BVH motion files, forward kinematics, the MVN-23 / BODY_25 body models (mimic_replay,
#                virtual_rgbd)
#   robot_model  robot profiles (URDF + limits + chains), the discrete motion limits
#   plot         line plots to PNG (the monitor's, the latency report's, the calibration report's)
#   video        the test pattern and its marker codec, JPEG (libjpeg-turbo), frame checks
#   security     DDS-Security files: CAs, identities, CRL, signed governance / permissions (OpenSSL)
#   ros2         ROS 2 names and time on the wire, joint-name maps (the types: idl/ros2/)
#   learning     the learned mapping of seed 000 / seed 004: datasets, models, inference, training
#   record       MCAP recordings, CDR payloads, IDL / .msg schemas, typed taps of any topic
add_subdirectory(security)
add_subdirectory(core)
add_subdirectory(ros2)
add_subdirectory(motion)
add_subdirectory(robot_model)
add_subdirectory(plot)
add_subdirectory(video)
add_subdirectory(learning)
add_subdirectory(record)

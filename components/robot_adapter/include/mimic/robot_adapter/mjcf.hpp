#pragma once
// URDF -> MJCF at run time. The MuJoCo model is built from the URDF's kinematics: one body per
// link (below the profile's base link), placed at the URDF joint origin; a hinge (or slide) joint
// with the URDF axis and limits for every profile joint; the URDF inertials; simple shapes because
// no meshes are shipped (a capsule from each link origin to each child joint origin, a sphere of
// equivalent volume at each link's centre of mass); a position actuator per profile joint; a floor
// plane; the base link as a mocap body (held in place, or moved kinematically by the walk
// command); the head camera at the profile's camera mount (an optical frame: z forward, y down).
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/robot_model/profile.hpp"

namespace mimic::robot_adapter {

struct MjcfOptions {
  double timestep_s = 0.002;
  double kp = 40.0;           // position actuator gain, N m / rad
  double damping = 0.3;       // joint damping, N m s / rad
  double armature = 0.01;     // rotor inertia reflected through the gears, kg m^2
  bool effort_limits = true;  // actuator force range = URDF effort limit
  bool floor_contact = true;  // robot geoms collide with the floor (never with each other)
  bool camera = true;         // add the head camera (when the profile has a mount)
  bool props = true;          // three coloured blocks 1.5-3 m in front of the robot
  int camera_width = 0;       // 0 = the profile's
  int camera_height = 0;
};

struct MjcfModel {
  std::string xml;
  std::string base_body;                   // the mocap body (profile base link)
  std::vector<std::string> joints;         // MJCF joints = profile joints, in profile order
  std::vector<std::string> frozen_joints;  // movable URDF joints not in the profile (rigid here)
  std::string camera;                      // MJCF camera name, "" when none
  std::string camera_link;
  int camera_width = 0, camera_height = 0;
  double camera_fovy_deg = 0;  // vertical field of view from the horizontal one
  int links = 0;               // bodies generated
};

// The geom group of shapes rigidly attached to the camera (hidden in the head camera's view).
constexpr int kCameraHiddenGroup = 3;
constexpr const char* kCameraName = "head_camera";

Expected<MjcfModel> build_mjcf(const robot_model::RobotProfile& profile,
                               const MjcfOptions& options = {});

// Vertical field of view (deg) of a pinhole camera with square pixels.
double vertical_fov_deg(double horizontal_fov_deg, int width, int height);

}  // namespace mimic::robot_adapter

#pragma once
// The MuJoCo backend: the robot as a MuJoCo 2.2 model generated from its URDF (mjcf.hpp),
// position actuators on every profile joint, physics substeps inside each control period, the
// base link a mocap body held in place or moved kinematically by the commanded base velocity
// (there is no balance controller), optional ideal gravity compensation (the joint servos of a
// geared robot hold their position against gravity), and the head camera on its own thread.
#include <mujoco/mujoco.h>

#include <functional>
#include <memory>
#include <string>

#include "mimic/robot_adapter/backend.hpp"
#include "mimic/robot_adapter/camera.hpp"
#include "mimic/robot_adapter/mjcf.hpp"

namespace mimic::robot_adapter {

struct MujocoOptions {
  MjcfOptions mjcf;
  // Joint servos: every joint's position gain and damping are set from its inertia in the start
  // posture (armature included) so that each behaves as a second-order system of this bandwidth
  // and damping ratio: kp = I w^2, kd = 2 zeta I w. 0 = keep MjcfOptions::kp / damping.
  double servo_bandwidth_hz = 12;
  double damping_ratio = 1.0;
  bool gravity_compensation = true;
  double base_clearance_m = 0.002;  // legged: lowest point above the floor in the start posture;
                                    // legless: above the floor in any posture (a pedestal)
  double camera_rate_hz = 15;       // 0 = no camera thread (the model still has the camera)
  std::string gl_api = "auto";      // auto | egl | osmesa
  CameraThread::Sink camera_sink;   // receives rendered frames (on the camera thread)
  std::string mjcf_dump_path;       // write the generated MJCF here ("" = don't)
};

class MujocoBackend final : public Backend {
 public:
  explicit MujocoBackend(MujocoOptions o = {});
  ~MujocoBackend() override;
  MujocoBackend(const MujocoBackend&) = delete;
  MujocoBackend& operator=(const MujocoBackend&) = delete;

  const char* name() const override { return "mujoco"; }
  void configure(const robot_model::RobotProfile& profile) override;
  void activate(const std::vector<double>& q0) override;
  void write_command(const BackendCommand& cmd) override;
  void advance(double dt_s) override;
  const BackendState& read_state() const override { return state_; }
  void deactivate() override;

  // For tests, benchmarks and diagnostics.
  const mjModel* model() const { return m_; }
  const mjData* data() const { return d_; }
  const MjcfModel& mjcf() const { return mjcf_; }
  bool legged() const { return legged_; }
  double base_height() const { return base_z_; }
  const CameraThread* camera() const { return camera_.get(); }
  int substeps_last() const { return substeps_last_; }
  uint64_t instability_resets() const { return instability_resets_; }

 private:
  void read_back();
  void set_base_pose();
  MujocoOptions opt_;
  MjcfModel mjcf_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::vector<int> qadr_, dadr_, act_;
  int mocap_ = -1;
  bool legged_ = false;
  double base_z_ = 0;
  BackendCommand cmd_;
  std::vector<double> prev_setpoint_;
  BackendState state_;
  std::vector<double> last_good_q_;
  int substeps_last_ = 0;
  uint64_t instability_resets_ = 0;
  double next_frame_s_ = 0;
  std::unique_ptr<CameraThread> camera_;
};

// MuJoCo calls mju_error on fatal errors and would exit the process: this makes them exceptions.
void install_mujoco_error_handlers();

}  // namespace mimic::robot_adapter

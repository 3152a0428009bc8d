#include "mimic/robot_adapter/mujoco_backend.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "mimic/core/clock.hpp"
#include "mimic/core/log.hpp"

namespace mimic::robot_adapter {
namespace {

void on_error(const char* msg) { throw std::runtime_error(std::string("MuJoCo: ") + msg); }
void on_warning(const char* msg) {
  static RateLimit rl(2.0);
  if (rl.ready()) log().warn("MuJoCo: {}", msg);
}

// Lowest z of a geom in world coordinates (sphere, capsule, box; others by their bounding radius).
double geom_bottom(const mjModel* m, const mjData* d, int g) {
  const mjtNum* p = d->geom_xpos + 3 * g;
  const mjtNum* R = d->geom_xmat + 9 * g;  // row-major; column k = local axis k in world
  const mjtNum* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: return p[2] - s[0];
    case mjGEOM_CAPSULE: return p[2] - std::abs(R[8]) * s[1] - s[0];
    case mjGEOM_BOX:
      return p[2] - std::abs(R[6]) * s[0] - std::abs(R[7]) * s[1] - std::abs(R[8]) * s[2];
    default: return p[2] - m->geom_rbound[g];
  }
}

}  // namespace

void install_mujoco_error_handlers() {
  mju_user_error = on_error;
  mju_user_warning = on_warning;
}

MujocoBackend::MujocoBackend(MujocoOptions o) : opt_(std::move(o)) {}

MujocoBackend::~MujocoBackend() {
  camera_.reset();  // the camera thread reads m_
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

void MujocoBackend::configure(const robot_model::RobotProfile& profile) {
  install_mujoco_error_handlers();
  auto gen = build_mjcf(profile, opt_.mjcf);
  if (!gen) throw std::runtime_error(gen.error().message);
  mjcf_ = std::move(*gen);
  if (!opt_.mjcf_dump_path.empty()) std::ofstream(opt_.mjcf_dump_path) << mjcf_.xml;

  // Loaded from MuJoCo's virtual file system: no temporary file.
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* fname = "robot.xml";
  char err[1024] = "";
  try {
    if (mj_makeEmptyFileVFS(&vfs, fname, static_cast<int>(mjcf_.xml.size())) != 0)
      throw std::runtime_error("VFS full");
    const int i = mj_findFileVFS(&vfs, fname);
    std::memcpy(vfs.filedata[i], mjcf_.xml.data(), mjcf_.xml.size());
    m_ = mj_loadXML(fname, &vfs, err, sizeof err);
  } catch (...) {
    mj_deleteVFS(&vfs);
    throw;
  }
  mj_deleteVFS(&vfs);
  if (!m_)
    throw std::runtime_error(std::string("MuJoCo could not load the generated model: ") + err);
  d_ = mj_makeData(m_);
  m_->vis.map.znear =
      static_cast<float>(0.005 / std::max(m_->stat.extent, 1e-3));  // 5 mm near plane

  legged_ = false;
  for (const auto& [name, chain] : profile.chains())
    legged_ = legged_ || name.find("leg") != std::string::npos;
  const size_t n = profile.joints().size();
  for (const auto& j : profile.joints()) {
    const int jid = mj_name2id(m_, mjOBJ_JOINT, j.name.c_str());
    const int aid = mj_name2id(m_, mjOBJ_ACTUATOR, j.name.c_str());
    if (jid < 0 || aid < 0)
      throw std::runtime_error("generated model lacks joint or actuator " + j.name);
    qadr_.push_back(m_->jnt_qposadr[jid]);
    dadr_.push_back(m_->jnt_dofadr[jid]);
    act_.push_back(aid);
  }
  const int bid = mj_name2id(m_, mjOBJ_BODY, mjcf_.base_body.c_str());
  if (bid < 0 || m_->body_mocapid[bid] < 0)
    throw std::runtime_error("generated model has no mocap base");
  mocap_ = m_->body_mocapid[bid];
  state_.positions.assign(n, 0.0);
  state_.velocities.assign(n, 0.0);
  state_.efforts.assign(n, 0.0);
  cmd_.positions.assign(n, 0.0);

  if (!mjcf_.camera.empty() && opt_.camera_rate_hz > 0) {
    const int cid = mj_name2id(m_, mjOBJ_CAMERA, mjcf_.camera.c_str());
    camera_ = std::make_unique<CameraThread>(m_, cid, mjcf_.camera_width, mjcf_.camera_height,
                                             opt_.gl_api, opt_.camera_sink);
  }
}

void MujocoBackend::set_base_pose() {
  d_->mocap_pos[3 * mocap_ + 0] = state_.base.x;
  d_->mocap_pos[3 * mocap_ + 1] = state_.base.y;
  d_->mocap_pos[3 * mocap_ + 2] = base_z_;
  d_->mocap_quat[4 * mocap_ + 0] = std::cos(0.5 * state_.base.yaw);
  d_->mocap_quat[4 * mocap_ + 1] = 0;
  d_->mocap_quat[4 * mocap_ + 2] = 0;
  d_->mocap_quat[4 * mocap_ + 3] = std::sin(0.5 * state_.base.yaw);
}

void MujocoBackend::activate(const std::vector<double>& q0) {
  if (q0.size() != qadr_.size()) throw std::invalid_argument("activate: wrong joint count");
  mj_resetData(m_, d_);
  for (size_t i = 0; i < q0.size(); ++i) {
    d_->qpos[qadr_[i]] = q0[i];
    d_->ctrl[act_[i]] = q0[i];
  }
  cmd_.positions = q0;
  prev_setpoint_ = q0;
  cmd_.base = {};
  state_.base = {};
  // Base height. A legged robot (a profile chain named *leg*) stands: its lowest point in the start
  // posture is just above the floor. A robot without legs is mounted on an (invisible) pedestal
  // high enough that no posture reaches the floor: the bound is the longest path from the base
  // through the joint offsets to the far side of any shape.
  base_z_ = 0;
  set_base_pose();
  mj_kinematics(m_, d_);
  double bottom = 1e9;
  for (int g = 0; g < m_->ngeom; ++g) {
    if (m_->geom_bodyid[g] == 0) continue;  // the floor and the props
    if (legged_) {
      bottom = std::min(bottom, geom_bottom(m_, d_, g));
    } else {
      double reach = mju_norm3(m_->geom_pos + 3 * g) + m_->geom_rbound[g];
      for (int b = m_->geom_bodyid[g]; b > 0 && m_->body_parentid[b] > 0;
           b = m_->body_parentid[b]) {
        reach += mju_norm3(m_->body_pos + 3 * b);
      }
      bottom = std::min(bottom, -reach);
    }
  }
  base_z_ = bottom < 1e8 ? opt_.base_clearance_m - bottom : 0.0;
  set_base_pose();
  mj_forward(m_, d_);
  if (opt_.servo_bandwidth_hz > 0) {
    // servo gains from the joint-space inertia in the start posture
    const double w = 2.0 * M_PI * opt_.servo_bandwidth_hz;
    for (size_t i = 0; i < act_.size(); ++i) {
      const int dof = dadr_[i];
      const double inertia = d_->qM[m_->dof_Madr[dof]];
      const double kp = inertia * w * w;
      m_->actuator_gainprm[act_[i] * mjNGAIN + 0] = kp;
      m_->actuator_biasprm[act_[i] * mjNBIAS + 1] = -kp;
      m_->dof_damping[dof] = 2.0 * opt_.damping_ratio * inertia * w;
    }
    mj_forward(m_, d_);
  }
  last_good_q_.assign(d_->qpos, d_->qpos + m_->nq);
  state_.time_s = 0;
  next_frame_s_ = 0;
  read_back();
}

void MujocoBackend::write_command(const BackendCommand& cmd) {
  if (cmd.positions.size() != act_.size())
    throw std::invalid_argument("write_command: wrong joint count");
  for (double q : cmd.positions) {
    if (!std::isfinite(q)) throw std::invalid_argument("write_command: non-finite setpoint");
  }
  prev_setpoint_ = cmd.hold ? cmd.positions : cmd_.positions;
  cmd_ = cmd;
}

void MujocoBackend::advance(double dt) {
  if (!(dt > 0)) return;
  const int steps = std::max(1, static_cast<int>(std::lround(dt / m_->opt.timestep)));
  const double h = dt / steps;
  // The setpoint moves from the previous one to the new one during this period: the position
  // actuators follow it interpolated per substep, with its velocity as a feed-forward through the
  // joint damping (damping * (v_ref - v)), so a ramp is tracked without lag.
  const size_t n = act_.size();
  if (prev_setpoint_.size() != n) prev_setpoint_ = cmd_.positions;
  for (int k = 0; k < steps; ++k) {
    integrate_base(state_.base, cmd_.base, h);
    set_base_pose();
    const double a = static_cast<double>(k + 1) / steps;
    for (size_t i = 0; i < n; ++i) {
      d_->ctrl[act_[i]] = prev_setpoint_[i] + a * (cmd_.positions[i] - prev_setpoint_[i]);
    }
    mj_step1(m_, d_);
    if (opt_.gravity_compensation) {
      mju_copy(d_->qfrc_applied, d_->qfrc_bias, m_->nv);
    } else {
      mju_zero(d_->qfrc_applied, m_->nv);
    }
    for (size_t i = 0; i < n; ++i) {
      const int dof = dadr_[i];
      d_->qfrc_applied[dof] += m_->dof_damping[dof] * (cmd_.positions[i] - prev_setpoint_[i]) / dt;
    }
    mj_step2(m_, d_);
  }
  prev_setpoint_ = cmd_.positions;
  substeps_last_ = steps;
  // MuJoCo resets mjData on a diverging simulation; never let that become a jump to qpos0.
  bool finite = true;
  for (int i = 0; i < m_->nq; ++i) finite = finite && std::isfinite(d_->qpos[i]);
  if (!finite || d_->warning[mjWARN_BADQACC].number > 0) {
    ++instability_resets_;
    d_->warning[mjWARN_BADQACC].number = 0;
    std::copy(last_good_q_.begin(), last_good_q_.end(), d_->qpos);
    mju_zero(d_->qvel, m_->nv);
    mj_forward(m_, d_);
    log().error("MuJoCo simulation diverged: restored the last good state");
  } else {
    last_good_q_.assign(d_->qpos, d_->qpos + m_->nq);
  }
  state_.time_s += dt;
  read_back();
  if (camera_ && opt_.camera_rate_hz > 0 && state_.time_s + 1e-9 >= next_frame_s_) {
    next_frame_s_ = std::max(next_frame_s_ + 1.0 / opt_.camera_rate_hz, state_.time_s);
    camera_->submit(d_, wall_now_ns());
  }
}

void MujocoBackend::read_back() {
  for (size_t i = 0; i < qadr_.size(); ++i) {
    state_.positions[i] = d_->qpos[qadr_[i]];
    state_.velocities[i] = d_->qvel[dadr_[i]];
    state_.efforts[i] = d_->actuator_force[act_[i]];
  }
}

void MujocoBackend::deactivate() {
  // hold where it is
  for (size_t i = 0; i < act_.size(); ++i) d_->ctrl[act_[i]] = d_->qpos[qadr_[i]];
  cmd_.base = {};
  camera_.reset();
}

}  // namespace mimic::robot_adapter

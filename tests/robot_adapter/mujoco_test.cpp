// The MuJoCo backend: the URDF -> MJCF model of every robot (joints, ranges, actuators, camera),
// the start posture, tracking with the adapter's limits in the loop, the kinematically moved
// base, bad input, and the head camera (skipped with the reason when no GL context can be made).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <thread>

#include "mimic/core/clock.hpp"
#include "mimic/robot_adapter/camera.hpp"
#include "mimic/robot_adapter/logic.hpp"
#include "mimic/robot_adapter/mjcf.hpp"
#include "mimic/robot_adapter/mujoco_backend.hpp"

namespace mimic::robot_adapter {
namespace {

constexpr double kDt = 0.01;

robot_model::RobotProfile load(const std::string& id) {
  auto p = robot_model::RobotProfile::load_by_id(id);
  if (!p) throw std::runtime_error(p.error().message);
  return *p;
}

MujocoOptions no_camera() {
  MujocoOptions o;
  o.camera_rate_hz = 0;
  return o;
}

class PerRobot : public testing::TestWithParam<const char*> {};

TEST_P(PerRobot, GeneratedModelHasTheProfileJointsRangesAndActuators) {
  const auto profile = load(GetParam());
  auto gen = build_mjcf(profile);
  ASSERT_TRUE(gen.has_value()) << gen.error().message;
  MujocoBackend b(no_camera());
  ASSERT_NO_THROW(b.configure(profile));
  const mjModel* m = b.model();
  ASSERT_EQ(m->njnt, static_cast<int>(profile.joints().size()));
  ASSERT_EQ(m->nu, m->njnt);
  EXPECT_EQ(m->nmocap, 1);
  for (const auto& j : profile.joints()) {
    const int id = mj_name2id(m, mjOBJ_JOINT, j.name.c_str());
    ASSERT_GE(id, 0) << j.name;
    EXPECT_TRUE(m->jnt_limited[id]) << j.name;
    EXPECT_NEAR(m->jnt_range[2 * id], j.lower_rad, 1e-9) << j.name;
    EXPECT_NEAR(m->jnt_range[2 * id + 1], j.upper_rad, 1e-9) << j.name;
    const int a = mj_name2id(m, mjOBJ_ACTUATOR, j.name.c_str());
    ASSERT_GE(a, 0);
    EXPECT_EQ(m->actuator_trnid[2 * a], id);
    EXPECT_NEAR(m->actuator_ctrlrange[2 * a], j.lower_rad, 1e-9);
    EXPECT_NEAR(m->actuator_ctrlrange[2 * a + 1], j.upper_rad, 1e-9);
    const int body = m->jnt_bodyid[id];
    EXPECT_GT(m->body_mass[body], 0.0) << j.name;
  }
  // with a camera
  MjcfOptions mo;
  auto with_cam = build_mjcf(profile, mo);
  ASSERT_TRUE(with_cam.has_value());
  EXPECT_EQ(with_cam->camera, kCameraName);
  EXPECT_NEAR(with_cam->camera_fovy_deg,
              vertical_fov_deg(profile.camera().horizontal_fov_deg, profile.camera().width,
                               profile.camera().height),
              1e-9);
  EXPECT_LT(with_cam->camera_fovy_deg, profile.camera().horizontal_fov_deg);
}

TEST_P(PerRobot, StartsInTheNeutralPostureAboveTheFloor) {
  const auto profile = load(GetParam());
  MujocoBackend b(no_camera());
  b.configure(profile);
  const auto q0 = *profile.posture();
  b.activate(q0);
  for (size_t i = 0; i < q0.size(); ++i) EXPECT_NEAR(b.read_state().positions[i], q0[i], 1e-12);
  // neutral held for 1 s: no sagging, nothing falls through the floor
  BackendCommand c;
  c.positions = q0;
  for (int k = 0; k < 100; ++k) {
    b.write_command(c);
    b.advance(kDt);
  }
  for (size_t i = 0; i < q0.size(); ++i) EXPECT_NEAR(b.read_state().positions[i], q0[i], 0.01) << i;
  EXPECT_EQ(b.substeps_last(), 5);
  // legged (NAO): stands, feet just above the floor; legless: mounted out of the floor's reach
  const mjModel* m = b.model();
  const mjData* d = b.data();
  double lowest_centre = 1e9;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == 0) continue;
    lowest_centre = std::min(lowest_centre, d->geom_xpos[3 * g + 2] - m->geom_rbound[g]);
  }
  EXPECT_EQ(b.legged(), std::string(GetParam()) == "nao_v5");
  if (b.legged()) {
    EXPECT_GT(lowest_centre, -0.05);
    EXPECT_GT(b.base_height(), 0.25);
    EXPECT_LT(b.base_height(), 0.45) << "NAO's torso is about 0.33 m above its soles";
  } else {
    EXPECT_GT(lowest_centre, 0.0);
  }
  EXPECT_EQ(b.instability_resets(), 0u);
}

TEST_P(PerRobot, TracksCommandsWithinTheLimitsWithTheAdapterLogicInTheLoop) {
  const auto profile = load(GetParam());
  MujocoBackend b(no_camera());
  b.configure(profile);
  b.activate(*profile.posture());
  AdapterLogic logic(profile, {});
  logic.reset(b.read_state().positions);
  msg::EStop enable;  // the operator's enable (the logic starts disabled)
  enable.enable(true);
  enable.header().publish_stamp_ns(1);
  logic.on_estop(enable, b.read_state().positions);
  msg::JointCommand c;
  c.robot(profile.id());
  c.names(profile.joint_names());
  std::vector<double> target;
  // half way from the start posture to the middle of each range: large moves that stay clear of
  // the floor (the base is held; legs pushed into the floor would be stopped by it, as they should)
  const auto q0 = *profile.posture();
  for (size_t i = 0; i < q0.size(); ++i) {
    const auto& j = profile.joints()[i];
    target.push_back(q0[i] + 0.5 * (0.5 * (j.lower_rad + j.upper_rad) - q0[i]));
  }
  c.positions(target);
  int64_t now = 1'000'000'000;
  double max_speed_ratio = 0, start_speed_ratio = 0, max_accel_ratio = 0;
  std::string fastest, hardest;
  std::vector<double> prev_q = b.read_state().positions, prev_v(prev_q.size(), 0.0);
  for (int k = 0; k < 300; ++k) {
    now += 10'000'000;
    c.header().publish_stamp_ns(now);  // a simulated clock: monotonic = wall, published just now
    logic.on_joint_command(c, now, now);
    b.write_command(logic.tick(now, kDt));
    b.advance(kDt);
    const auto& s = b.read_state();
    ASSERT_TRUE(profile.within_limits(s.positions, 0.02)) << "step " << k;
    for (size_t i = 0; i < target.size(); ++i) {
      // finite differences of the simulated positions, as `mimic monitor` sees robot/joint_state
      const double v_fd = (s.positions[i] - prev_q[i]) / kDt;
      const double a_ratio =
          std::abs(v_fd - prev_v[i]) / kDt / profile.joints()[i].acceleration_radps2;
      if (a_ratio > max_accel_ratio) {
        max_accel_ratio = a_ratio;
        hardest = profile.joints()[i].name + " at step " + std::to_string(k);
      }
      prev_q[i] = s.positions[i];
      prev_v[i] = v_fd;
      const double ratio = std::abs(s.velocities[i]) / profile.joints()[i].velocity_radps;
      if (k < 10) start_speed_ratio = std::max(start_speed_ratio, ratio);
      if (k >= 10 && ratio > max_speed_ratio) {
        max_speed_ratio = ratio;
        fastest = profile.joints()[i].name + " at step " + std::to_string(k);
      }
    }
  }
  const auto& s = b.read_state();
  for (size_t i = 0; i < target.size(); ++i)
    EXPECT_NEAR(s.positions[i], target[i], 0.02) << profile.joints()[i].name;
  // The setpoint moves within v_max and a_max (the adapter's last line of defence); the simulated
  // joints follow it with their servos (interpolated setpoint, velocity feed-forward): within
  // v_max, and by finite differences of their positions within 2 a_max (the servo overshoots a
  // change of the setpoint's acceleration, and a neighbour's acceleration pushes a joint through
  // the chain's inertia; seen: 1.5 on the NAO's LHipYawPitch, 1.2 on the bimanual's shoulder).
  EXPECT_LT(max_speed_ratio, 1.05) << fastest;
  EXPECT_LT(start_speed_ratio, 1.05);
  EXPECT_LT(max_accel_ratio, 2.0) << hardest;
  RecordProperty("max_speed_over_vmax", std::to_string(max_speed_ratio));
  RecordProperty("start_speed_over_vmax", std::to_string(start_speed_ratio));
  RecordProperty("max_accel_over_amax", std::to_string(max_accel_ratio));
}

TEST_P(PerRobot, WalkCommandMovesTheBaseKinematically) {
  const auto profile = load(GetParam());
  MujocoBackend b(no_camera());
  b.configure(profile);
  const auto q0 = *profile.posture();
  b.activate(q0);
  const int body = mj_name2id(b.model(), mjOBJ_BODY, profile.base_link().c_str());
  const double z0 = b.data()->xpos[3 * body + 2];
  BackendCommand c;
  c.positions = q0;
  c.base = {0.2, 0.0, 0.5};
  for (int k = 0; k < 100; ++k) {
    b.write_command(c);
    b.advance(kDt);
  }
  const auto& base = b.read_state().base;
  EXPECT_NEAR(base.yaw, 0.5, 1e-9);
  // an arc of 0.2 m at 0.5 rad/s: chord 2 r sin(yaw/2), r = 0.4
  EXPECT_NEAR(std::hypot(base.x, base.y), 2 * 0.4 * std::sin(0.25), 1e-4);
  EXPECT_NEAR(b.data()->xpos[3 * body + 0], base.x, 1e-9);
  EXPECT_NEAR(b.data()->xpos[3 * body + 1], base.y, 1e-9);
  EXPECT_NEAR(b.data()->xpos[3 * body + 2], z0, 1e-9) << "height is held";
}

INSTANTIATE_TEST_SUITE_P(Robots, PerRobot, testing::Values("nao_v5", "head_2dof", "bimanual"));

TEST(MujocoBackend, NaoBodyCountAndFrozenFingerJoints) {
  const auto profile = load("nao_v5");
  auto gen = build_mjcf(profile);
  ASSERT_TRUE(gen.has_value());
  EXPECT_EQ(gen->frozen_joints.size(), 16u) << "the finger joints mimic LHand/RHand: rigid here";
  EXPECT_EQ(gen->joints.size(), 26u);
  EXPECT_NE(gen->xml.find("mocap=\"true\""), std::string::npos);
}

TEST(MujocoBackend, RefusesBadInputWithoutMoving) {
  const auto profile = load("head_2dof");
  MujocoBackend b(no_camera());
  b.configure(profile);
  b.activate({0.0, 0.0});
  BackendCommand c;
  c.positions = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  EXPECT_THROW(b.write_command(c), std::invalid_argument);
  c.positions = {0.1};
  EXPECT_THROW(b.write_command(c), std::invalid_argument);
  EXPECT_THROW(b.activate({0.0}), std::invalid_argument);
  for (int k = 0; k < 50; ++k) b.advance(kDt);
  EXPECT_NEAR(b.read_state().positions[0], 0.0, 1e-6);
}

TEST(MujocoBackend, MuJoCoErrorsBecomeExceptionsNotExits) {
  install_mujoco_error_handlers();
  EXPECT_THROW(mju_error("test error"), std::runtime_error);
}

// ---- camera ----

struct CameraRig {
  explicit CameraRig(const std::string& id, int w = 0, int h = 0) : profile(load(id)) {
    MjcfOptions mo;
    mo.camera_width = w;
    mo.camera_height = h;
    auto gen = build_mjcf(profile, mo);
    if (!gen) throw std::runtime_error(gen.error().message);
    mjcf = *gen;
    MujocoOptions o;
    o.mjcf = mo;
    o.camera_rate_hz = 0;  // no camera thread: the test renders itself
    backend = std::make_unique<MujocoBackend>(o);
    backend->configure(profile);
    backend->activate(*profile.posture());
  }
  robot_model::RobotProfile profile;
  MjcfModel mjcf;
  std::unique_ptr<MujocoBackend> backend;
};

// With MIMIC_SNAPSHOT_DIR set, camera tests save what they rendered there (PPM) to look at.
void snapshot(const CameraFrame& f, const std::string& name) {
  const char* dir = std::getenv("MIMIC_SNAPSHOT_DIR");
  if (dir == nullptr || *dir == '\0') return;
  FILE* out = std::fopen((std::string(dir) + "/" + name + ".ppm").c_str(), "wb");
  if (out == nullptr) return;
  std::fprintf(out, "P6 %d %d 255\n", f.width, f.height);
  std::fwrite(f.rgb.data(), 1, f.rgb.size(), out);
  std::fclose(out);
}

// Share of pixels that are "red" (the red block in front of the robot).
double red_share(const CameraFrame& f) {
  size_t red = 0;
  for (size_t i = 0; i + 2 < f.rgb.size(); i += 3) {
    if (f.rgb[i] > 120 && f.rgb[i + 1] < 80 && f.rgb[i + 2] < 80) ++red;
  }
  return static_cast<double>(red) / static_cast<double>(f.width * f.height);
}

// Mean column of the red pixels (-1 when none).
double red_centroid_x(const CameraFrame& f) {
  double sx = 0;
  size_t n = 0;
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      const uint8_t* p = &f.rgb[3 * (static_cast<size_t>(y) * f.width + x)];
      if (p[0] > 120 && p[1] < 80 && p[2] < 80) {
        sx += x;
        ++n;
      }
    }
  }
  return n == 0 ? -1.0 : sx / static_cast<double>(n);
}

double luminance_stddev(const CameraFrame& f) {
  double s = 0, s2 = 0;
  const double n = static_cast<double>(f.width * f.height);
  for (size_t i = 0; i + 2 < f.rgb.size(); i += 3) {
    const double y = 0.299 * f.rgb[i] + 0.587 * f.rgb[i + 1] + 0.114 * f.rgb[i + 2];
    s += y;
    s2 += y * y;
  }
  return std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n)));
}

TEST(Camera, HeadCameraRendersANonBlankImageOfTheScene) {
  CameraRig rig("nao_v5");
  const mjModel* m = rig.backend->model();
  const int cam = mj_name2id(m, mjOBJ_CAMERA, kCameraName);
  ASSERT_GE(cam, 0);
  auto r = CameraRenderer::create(m, cam, rig.mjcf.camera_width, rig.mjcf.camera_height, "auto");
  if (!r) GTEST_SKIP() << "no headless GL context on this machine: " << r.error().message;
  CameraFrame f;
  (*r)->render(rig.backend->data(), f);
  snapshot(f, "nao_v5_head_camera");
  ASSERT_EQ(f.width, 640);
  ASSERT_EQ(f.height, 480);
  ASSERT_EQ(f.rgb.size(), 640u * 480u * 3u);
  EXPECT_GT(luminance_stddev(f), 10.0) << "blank image";
  EXPECT_GT(red_share(f), 0.002) << "the red block 1.5 m ahead, 0.6 m to the left, is in view";
  // it is on the left: more red in the left half than in the right
  size_t left = 0, right = 0;
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      const uint8_t* p = &f.rgb[3 * (static_cast<size_t>(y) * f.width + x)];
      if (p[0] > 120 && p[1] < 80 && p[2] < 80) (x < f.width / 2 ? left : right)++;
    }
  }
  EXPECT_GT(left, 10 * (right + 1)) << "image not mirrored";
  // the floor is below the horizon: the bottom rows differ from the sky at the top
  EXPECT_NE(f.rgb[3 * 5 * 640 + 3 * 320], f.rgb[3 * 470 * 640 + 3 * 320]);
  // intrinsics from the field of view: fx = (w/2) / tan(hfov/2)
  const double hfov = rig.profile.camera().horizontal_fov_deg * M_PI / 180.0;
  EXPECT_NEAR(f.fx, 320.0 / std::tan(hfov / 2), 0.5);
  EXPECT_NEAR(f.fy, f.fx, 1e-6);
  EXPECT_DOUBLE_EQ(f.cx, 320.0);
  EXPECT_DOUBLE_EQ(f.cy, 240.0);
  RecordProperty("render_ms", std::to_string(f.render_ms));
  RecordProperty("gl_api", (*r)->gl_api());
}

TEST(Camera, TurningTheHeadMovesTheView) {
  CameraRig rig("head_2dof", 160, 120);
  const mjModel* m = rig.backend->model();
  auto r = CameraRenderer::create(m, mj_name2id(m, mjOBJ_CAMERA, kCameraName), 160, 120, "auto");
  if (!r) GTEST_SKIP() << "no headless GL context on this machine: " << r.error().message;
  CameraFrame a, b;
  (*r)->render(rig.backend->data(), a);
  BackendCommand c;
  c.positions = {0.59, 0.0};  // yaw left
  for (int k = 0; k < 100; ++k) {
    rig.backend->write_command(c);
    rig.backend->advance(kDt);
  }
  ASSERT_NEAR(rig.backend->read_state().positions[0], 0.59, 0.02);
  (*r)->render(rig.backend->data(), b);
  snapshot(a, "head_2dof_center");
  snapshot(b, "head_2dof_yaw_left");
  const double xa = red_centroid_x(a), xb = red_centroid_x(b);
  ASSERT_GE(xa, 0) << "red block not in view";
  ASSERT_GE(xb, 0) << "red block not in view after turning";
  EXPECT_LT(xa, 80) << "left of the image centre";
  EXPECT_GT(xb, xa + 20) << "turning left moves the block to the right in the image";
  EXPECT_NE(a.rgb, b.rgb);
}

TEST(Camera, CameraThreadDeliversFramesAtTheConfiguredRateWithoutBlockingTheLoop) {
  const auto profile = load("bimanual");
  std::mutex mu;
  std::vector<CameraFrame> frames;
  MujocoOptions o;
  o.mjcf.camera_width = 160;
  o.mjcf.camera_height = 120;
  o.camera_rate_hz = 20;
  o.camera_sink = [&](const CameraFrame& f) {
    std::lock_guard<std::mutex> l(mu);
    frames.push_back(f);
  };
  MujocoBackend b(o);
  b.configure(profile);
  ASSERT_NE(b.camera(), nullptr);
  b.activate(*profile.posture());
  ASSERT_TRUE(b.camera()->wait_started(10000));
  if (b.camera()->failed()) GTEST_SKIP() << "no headless GL context: " << b.camera()->stats().error;
  // one simulated second: 20 snapshots submitted
  for (int k = 0; k < 100; ++k) {
    b.advance(kDt);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const int64_t deadline = mono_now_ns() + 5'000'000'000LL;
  while (mono_now_ns() < deadline) {
    const auto s = b.camera()->stats();
    if (s.frames + s.replaced >= 20) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto s = b.camera()->stats();
  EXPECT_NEAR(static_cast<double>(s.frames + s.replaced), 20.0, 1.0)
      << "one snapshot per 1/20 s of robot time";
  EXPECT_GE(s.frames, 5u);
  std::lock_guard<std::mutex> l(mu);
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.back().width, 160);
  EXPECT_GT(luminance_stddev(frames.back()), 5.0);
  snapshot(frames.back(), "bimanual_camera_thread");
  EXPECT_GT(frames.back().stamp_ns, 0);
}

TEST(Camera, AnUnavailableGlLibraryIsAClearErrorNotACrash) {
  CameraRig rig("head_2dof", 64, 48);
  const mjModel* m = rig.backend->model();
  auto r = CameraRenderer::create(m, 99, 64, 48, "auto");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("no camera"), std::string::npos) << r.error().message;
  auto big = CameraRenderer::create(m, 0, 4000, 3000, "auto");
  ASSERT_FALSE(big.has_value());
  EXPECT_NE(big.error().message.find("offscreen"), std::string::npos) << big.error().message;
  auto bad = GlContext::create("vulkan", 64, 48);
  ASSERT_FALSE(bad.has_value());
}

}  // namespace
}  // namespace mimic::robot_adapter

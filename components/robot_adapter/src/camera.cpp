#include "mimic/robot_adapter/camera.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

#include "mimic/core/clock.hpp"
#include "mimic/core/log.hpp"

namespace mimic::robot_adapter {

Expected<std::unique_ptr<CameraRenderer>> CameraRenderer::create(const mjModel* m, int camera_id,
                                                                 int width, int height,
                                                                 const std::string& gl_api) {
  if (camera_id < 0 || camera_id >= m->ncam)
    return fail("the model has no camera " + std::to_string(camera_id));
  if (width > m->vis.global.offwidth || height > m->vis.global.offheight) {
    return fail("camera " + std::to_string(width) + "x" + std::to_string(height) +
                " exceeds the model's offscreen buffer");
  }
  auto gl = GlContext::create(gl_api, width, height);
  if (!gl) return fail(gl.error().message);
  std::unique_ptr<CameraRenderer> r(new CameraRenderer());
  r->gl_ = std::move(*gl);
  r->m_ = m;
  r->width_ = width;
  r->height_ = height;
  mjv_defaultScene(&r->scene_);
  mjv_defaultCamera(&r->cam_);
  mjv_defaultOption(&r->opt_);
  mjr_defaultContext(&r->con_);
  try {
    mjv_makeScene(m, &r->scene_, 2000);
    r->scene_made_ = true;
    mjr_makeContext(m, &r->con_, mjFONTSCALE_100);
    r->con_made_ = true;
  } catch (const std::exception& e) {
    return fail(std::string("MuJoCo renderer: ") + e.what());
  }
  if (r->con_.offWidth < width || r->con_.offHeight < height)
    return fail("MuJoCo offscreen buffer too small");
  mjr_setBuffer(mjFB_OFFSCREEN, &r->con_);
  if (r->con_.currentBuffer != mjFB_OFFSCREEN)
    return fail("MuJoCo offscreen framebuffer not supported");
  r->cam_.type = mjCAMERA_FIXED;
  r->cam_.fixedcamid = camera_id;
  // groups 0..2 are drawn; 3 (shapes rigidly attached to the camera) is not
  for (int g = 0; g < mjNGROUP; ++g) r->opt_.geomgroup[g] = g < 3 ? 1 : 0;
  const double fovy = m->cam_fovy[camera_id] * M_PI / 180.0;
  r->fy_ = 0.5 * height / std::tan(0.5 * fovy);
  r->fx_ = r->fy_;  // MuJoCo cameras have square pixels
  r->raw_.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 3);
  return r;
}

CameraRenderer::~CameraRenderer() {
  if (con_made_) mjr_freeContext(&con_);
  if (scene_made_) mjv_freeScene(&scene_);
}

void CameraRenderer::render(const mjData* d, CameraFrame& f) {
  const int64_t t0 = mono_now_ns();
  mjv_updateScene(m_, const_cast<mjData*>(d), &opt_, nullptr, &cam_, mjCAT_ALL, &scene_);
  const mjrRect vp{0, 0, width_, height_};
  mjr_render(vp, &scene_, &con_);
  mjr_readPixels(raw_.data(), nullptr, vp, &con_);
  f.width = width_;
  f.height = height_;
  f.rgb.resize(raw_.size());
  const size_t row = static_cast<size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y) {  // OpenGL rows are bottom to top
    std::memcpy(f.rgb.data() + static_cast<size_t>(y) * row,
                raw_.data() + static_cast<size_t>(height_ - 1 - y) * row, row);
  }
  f.fx = fx_;
  f.fy = fy_;
  f.cx = 0.5 * width_;
  f.cy = 0.5 * height_;
  f.render_ms = static_cast<double>(mono_now_ns() - t0) / 1e6;
}

CameraThread::CameraThread(const mjModel* m, int camera_id, int width, int height,
                           std::string gl_api, Sink sink)
    : m_(m),
      camera_id_(camera_id),
      width_(width),
      height_(height),
      gl_api_(std::move(gl_api)),
      sink_(std::move(sink)) {
  thread_ = std::thread([this] { run(); });
}

CameraThread::~CameraThread() {
  {
    std::lock_guard<std::mutex> l(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void CameraThread::submit(const mjData* d, int64_t stamp_ns) {
  if (state_.load() == 3) return;
  {
    std::lock_guard<std::mutex> l(mutex_);
    if (pending_) ++replaced_;
    qpos_.assign(d->qpos, d->qpos + m_->nq);
    mocap_pos_.assign(d->mocap_pos, d->mocap_pos + 3 * m_->nmocap);
    mocap_quat_.assign(d->mocap_quat, d->mocap_quat + 4 * m_->nmocap);
    stamp_ns_ = stamp_ns;
    pending_ = true;
  }
  cv_.notify_one();
}

bool CameraThread::wait_started(int timeout_ms) const {
  const int64_t deadline = mono_now_ns() + static_cast<int64_t>(timeout_ms) * 1'000'000;
  while (state_.load() == 1) {
    if (mono_now_ns() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

CameraStats CameraThread::stats() const {
  std::lock_guard<std::mutex> l(mutex_);
  CameraStats s;
  const int st = state_.load();
  s.state = st == 1 ? "starting" : st == 2 ? "running" : "failed";
  s.error = error_;
  s.gl_api = api_used_;
  s.frames = frames_;
  s.replaced = replaced_;
  s.render_ms_last = last_ms_;
  s.render_ms_max = max_ms_;
  s.render_ms_mean = frames_ > 0 ? sum_ms_ / static_cast<double>(frames_) : 0.0;
  return s;
}

void CameraThread::run() {
  // Rendering yields to the control loop: this thread, and the rasteriser threads the GL
  // library starts from it (they inherit it), run at a lower priority (nice +10).
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
  std::unique_ptr<CameraRenderer> renderer;
  mjData* d = nullptr;
  try {
    auto r = CameraRenderer::create(m_, camera_id_, width_, height_, gl_api_);
    if (!r) {
      std::lock_guard<std::mutex> l(mutex_);
      error_ = r.error().message;
      state_.store(3);
      return;
    }
    renderer = std::move(*r);
    d = mj_makeData(m_);
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> l(mutex_);
    error_ = e.what();
    state_.store(3);
    return;
  }
  {
    std::lock_guard<std::mutex> l(mutex_);
    api_used_ = renderer->gl_api();
  }
  state_.store(2);
  CameraFrame frame;
  while (true) {
    {
      std::unique_lock<std::mutex> l(mutex_);
      cv_.wait(l, [this] { return stop_ || pending_; });
      if (stop_) break;
      std::copy(qpos_.begin(), qpos_.end(), d->qpos);
      std::copy(mocap_pos_.begin(), mocap_pos_.end(), d->mocap_pos);
      std::copy(mocap_quat_.begin(), mocap_quat_.end(), d->mocap_quat);
      frame.stamp_ns = stamp_ns_;
      pending_ = false;
    }
    try {
      mj_kinematics(m_, d);
      mj_comPos(m_, d);
      mj_camlight(m_, d);
      renderer->render(d, frame);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> l(mutex_);
      error_ = std::string("render failed: ") + e.what();
      state_.store(3);
      break;
    }
    {
      std::lock_guard<std::mutex> l(mutex_);
      ++frames_;
      last_ms_ = frame.render_ms;
      max_ms_ = std::max(max_ms_, frame.render_ms);
      sum_ms_ += frame.render_ms;
    }
    if (sink_) sink_(frame);
  }
  renderer.reset();  // GL resources go while the context is current
  if (d) mj_deleteData(d);
}

}  // namespace mimic::robot_adapter

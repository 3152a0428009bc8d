#pragma once
// The simulated head camera: MuJoCo's offscreen renderer in a headless GL context (EGL or
// OSMesa), on a thread of its own so rendering (tens of ms on a CPU) never delays the 100 Hz
// control loop. The loop submits a pose snapshot (qpos + base pose, a few hundred bytes); the
// camera thread renders the newest one and hands the frame to a sink. Snapshots submitted while
// a frame is being rendered replace each other: the newest wins, none queue.
#include <mujoco/mujoco.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/robot_adapter/gl_context.hpp"

namespace mimic::robot_adapter {

struct CameraFrame {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // rgb8, rows top to bottom
  int64_t stamp_ns = 0;      // CLOCK_REALTIME of the pose snapshot rendered
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double render_ms = 0;
};

// Synchronous renderer: lives on (and must be used from) the thread that created it.
class CameraRenderer {
 public:
  static Expected<std::unique_ptr<CameraRenderer>> create(const mjModel* m, int camera_id,
                                                          int width, int height,
                                                          const std::string& gl_api);
  ~CameraRenderer();
  CameraRenderer(const CameraRenderer&) = delete;
  CameraRenderer& operator=(const CameraRenderer&) = delete;
  // Renders the camera for the poses in d (kinematics must be current) into frame.rgb.
  void render(const mjData* d, CameraFrame& frame);
  const char* gl_api() const { return gl_->api(); }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  CameraRenderer() = default;
  std::unique_ptr<GlContext> gl_;
  const mjModel* m_ = nullptr;
  int width_ = 0, height_ = 0;
  mjvScene scene_{};
  mjvCamera cam_{};
  mjvOption opt_{};
  mjrContext con_{};
  bool scene_made_ = false, con_made_ = false;
  std::vector<uint8_t> raw_;
  double fx_ = 0, fy_ = 0;
};

struct CameraStats {
  std::string state;  // "off", "starting", "running", "failed"
  std::string error;  // why it failed
  std::string gl_api;
  uint64_t frames = 0;    // rendered and handed to the sink
  uint64_t replaced = 0;  // snapshots superseded before they were rendered
  double render_ms_last = 0, render_ms_max = 0, render_ms_mean = 0;
};

class CameraThread {
 public:
  using Sink = std::function<void(const CameraFrame&)>;
  // m must outlive the thread and not change while it runs.
  CameraThread(const mjModel* m, int camera_id, int width, int height, std::string gl_api,
               Sink sink);
  ~CameraThread();
  CameraThread(const CameraThread&) = delete;
  CameraThread& operator=(const CameraThread&) = delete;
  // Copies the pose part of d (qpos, mocap) for the next frame; never blocks on rendering.
  void submit(const mjData* d, int64_t stamp_ns);
  CameraStats stats() const;
  bool failed() const { return state_.load() == 3; }
  bool running() const { return state_.load() == 2; }
  // Waits until the context is up (running) or failed; false on timeout.
  bool wait_started(int timeout_ms) const;

 private:
  void run();
  const mjModel* m_;
  int camera_id_, width_, height_;
  std::string gl_api_;
  Sink sink_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  bool pending_ = false;
  std::vector<mjtNum> qpos_, mocap_pos_, mocap_quat_;
  int64_t stamp_ns_ = 0;
  std::atomic<int> state_{1};  // 1 starting, 2 running, 3 failed
  std::string error_, api_used_;
  uint64_t frames_ = 0, replaced_ = 0;
  double last_ms_ = 0, max_ms_ = 0, sum_ms_ = 0;
  std::thread thread_;
};

}  // namespace mimic::robot_adapter

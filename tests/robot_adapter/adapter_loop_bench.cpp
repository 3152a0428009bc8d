// Benchmark (prints figures, asserts nothing): the adapter's 100 Hz control loop, as the node runs
// it (absolute-deadline ticker, command logic, backend write / advance / read), for the kinematic
// backend and the MuJoCo backend with and without the head camera; period jitter p50/p99/max and
// the process CPU share of each; then MuJoCo step, control-cycle and render times.
//
//   adapter_loop_bench [seconds per loop run, default 10] [robot, default nao_v5]
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mimic/core/clock.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/robot_adapter/camera.hpp"
#include "mimic/robot_adapter/kinematic_backend.hpp"
#include "mimic/robot_adapter/logic.hpp"
#include "mimic/robot_adapter/loop_stats.hpp"
#include "mimic/robot_adapter/mujoco_backend.hpp"

using namespace mimic;
using namespace mimic::robot_adapter;

namespace {

double cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
}

double ms(int64_t ns) { return static_cast<double>(ns) / 1e6; }
double us(int64_t ns) { return static_cast<double>(ns) / 1e3; }

void loop_run(const char* label, Backend& b, const robot_model::RobotProfile& p, double seconds) {
  b.configure(p);
  b.activate(*p.posture());
  AdapterLogic logic(p, {});
  logic.reset(b.read_state().positions);
  msg::JointCommand c;
  c.robot(p.id());
  c.names(p.joint_names());
  const auto q0 = *p.posture();
  Ticker ticker(10'000'000);
  Samples period(100000), jitter(100000), work(100000);
  if (auto* mb = dynamic_cast<MujocoBackend*>(&b); mb && mb->camera())
    mb->camera()->wait_started(10000);
  ticker.start(mono_now_ns() + ticker.period_ns());
  const int64_t t_start = mono_now_ns();
  const double c_start = cpu_s();
  int64_t last = t_start;
  const int cycles = static_cast<int>(seconds * 100);
  for (int k = 0; k < cycles;) {
    if (!ticker.wait()) continue;
    const int64_t t0 = mono_now_ns();
    if (k > 0) {
      period.add(t0 - last);
      jitter.add(std::llabs(t0 - last - 10'000'000));
    }
    last = t0;
    auto q = q0;
    for (size_t i = 0; i < q.size(); ++i) {
      const auto& j = p.joints()[i];
      q[i] = j.clamp(q0[i] + 0.2 * j.range() *
                                 std::sin(2.0 * M_PI * 0.5 * k * 0.01 + static_cast<double>(i)));
    }
    c.positions(q);
    const int64_t wall = wall_now_ns();
    c.header().publish_stamp_ns(wall);
    logic.on_joint_command(c, t0, wall);
    b.write_command(logic.tick(t0, 0.01));
    b.advance(0.01);
    work.add(mono_now_ns() - t0);
    ++k;
  }
  const double wall = static_cast<double>(mono_now_ns() - t_start) / 1e9;
  const double cpu = cpu_s() - c_start;
  std::printf(
      "%-34s period p50 %7.3f ms | jitter p50 %6.1f us p99 %7.1f us max %7.1f us | cycle work p50 "
      "%6.1f us p99 %7.1f us | overruns %llu | CPU %5.1f %%\n",
      label, ms(period.percentile(0.5)), us(jitter.percentile(0.5)), us(jitter.percentile(0.99)),
      us(jitter.max()), us(work.percentile(0.5)), us(work.percentile(0.99)),
      static_cast<unsigned long long>(ticker.overruns()), 100.0 * cpu / wall);
  if (auto* mb = dynamic_cast<MujocoBackend*>(&b); mb && mb->camera()) {
    const auto s = mb->camera()->stats();
    std::printf(
        "%-34s camera %s via %s: %llu frames in %.1f s (%.1f fps), %llu superseded, render mean "
        "%.1f ms max %.1f ms\n",
        "", s.state.c_str(), s.gl_api.c_str(), static_cast<unsigned long long>(s.frames), wall,
        static_cast<double>(s.frames) / wall, static_cast<unsigned long long>(s.replaced),
        s.render_ms_mean, s.render_ms_max);
    if (!s.error.empty()) std::printf("%-34s camera error: %s\n", "", s.error.c_str());
  }
  b.deactivate();
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  const std::string robot = argc > 2 ? argv[2] : "nao_v5";
  auto p = robot_model::RobotProfile::load_by_id(robot);
  if (!p) {
    std::fprintf(stderr, "%s\n", p.error().message.c_str());
    return 2;
  }
  std::printf("robot %s, %zu joints, 100 Hz loop, %.0f s per run, %ld CPUs\n", robot.c_str(),
              p->joints().size(), seconds, sysconf(_SC_NPROCESSORS_ONLN));
  {
    KinematicBackend b;
    loop_run("kinematic", b, *p, seconds);
  }
  {
    MujocoOptions o;
    o.camera_rate_hz = 0;
    MujocoBackend b(o);
    loop_run("mujoco, no camera", b, *p, seconds);
  }
  for (double rate : {15.0, 30.0}) {
    MujocoOptions o;
    o.camera_rate_hz = rate;
    uint64_t delivered = 0;
    o.camera_sink = [&delivered](const CameraFrame&) { ++delivered; };
    MujocoBackend b(o);
    char label[64];
    std::snprintf(label, sizeof label, "mujoco, camera %dx%d @ %.0f Hz", p->camera().width,
                  p->camera().height, rate);
    loop_run(label, b, *p, seconds);
  }
  // MuJoCo step and render times
  {
    MujocoOptions o;
    o.camera_rate_hz = 0;
    MujocoBackend b(o);
    b.configure(*p);
    b.activate(*p->posture());
    Samples adv(2000);
    for (int k = 0; k < 2000; ++k) {
      const int64_t t0 = mono_now_ns();
      b.advance(0.01);
      adv.add(mono_now_ns() - t0);
    }
    std::printf(
        "MuJoCo advance(10 ms) = %d substeps of %.1f ms: p50 %.1f us p99 %.1f us (%.1f us per "
        "mj_step)\n",
        b.substeps_last(), b.model()->opt.timestep * 1e3, us(adv.percentile(0.5)),
        us(adv.percentile(0.99)), us(adv.percentile(0.5)) / b.substeps_last());
  }
  for (auto [w, h] : {std::pair{p->camera().width, p->camera().height}, std::pair{320, 240}}) {
    // the model with its camera, no camera thread: render synchronously on this thread
    MujocoOptions o;
    o.mjcf.camera_width = w;
    o.mjcf.camera_height = h;
    o.camera_rate_hz = 0;
    MujocoBackend b(o);
    b.configure(*p);
    b.activate(*p->posture());
    const mjModel* m = b.model();
    auto r = CameraRenderer::create(m, mj_name2id(m, mjOBJ_CAMERA, kCameraName), w, h, "auto");
    if (!r) {
      std::printf("render %dx%d: no GL context (%s)\n", w, h, r.error().message.c_str());
      continue;
    }
    CameraFrame f;
    Samples t(200);
    const double c0 = cpu_s();
    const int64_t w0 = mono_now_ns();
    for (int k = 0; k < 65; ++k) {
      (*r)->render(b.data(), f);
      if (k >= 5) t.add(static_cast<int64_t>(f.render_ms * 1e6));
    }
    const double wall = static_cast<double>(mono_now_ns() - w0) / 1e9;
    std::printf(
        "render %dx%d via %s: p50 %.1f ms p99 %.1f ms per frame; %.2f CPU-s per wall-s while "
        "rendering back to back\n",
        w, h, (*r)->gl_api(), ms(t.percentile(0.5)), ms(t.percentile(0.99)), (cpu_s() - c0) / wall);
  }
  return 0;
}

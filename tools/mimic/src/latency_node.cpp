// `mimic latency`: per-hop latency of a running deployment (docs/latency.md, "Per-hop latency").
//
// Attaches to the stage topics of the control path (operator/body_pose -> robot/joint_target ->
// robot/joint_command -> robot/joint_state) and of the video path (robot/camera ->
// operator/stereo_view -> operator/view_presented), matches the samples of consecutive stages by
// their source stamp (the first sample of each source stamp, as `mimic monitor` does) and reports
// p50/p90/p99/max per hop and end to end. Stamps taken on the other host are moved onto this
// host's clock by an offset measured against a `mimic pong` there (NTP-style, min-RTT samples).
// Optionally runs `ddsperf ping` against a `ddsperf pong` on the peer as the raw DDS baseline.
// Writes a table (stdout), JSON, a CDF PNG and a time-series PNG.
//
// This file is the DDS side (readers, probes) and the output files; the statistics, the hop
// matching, the clock-offset arithmetic and the ddsperf runner are mimic_latency
// (tools/mimic/latency).
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "latency_config.hpp"
#include "mimic/core/clock.hpp"
#include "mimic/core/log.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/core/wakeup.hpp"
#include "mimic/latency/clock_offset.hpp"
#include "mimic/latency/ddsperf.hpp"
#include "mimic/latency/hops.hpp"
#include "mimic/latency/stages.hpp"
#include "mimic/latency/summary.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/plot/plot.hpp"

namespace mimic::cli {
namespace {

using latency::fmt_num;
using latency::Hop;
using latency::kStageCount;
using latency::kStages;
using latency::OffsetEstimate;
using latency::stage_index;
using latency::StageSamples;
using nlohmann::json;

std::string hostname_str() {
  char h[256] = {0};
  if (gethostname(h, sizeof h - 1) != 0) return "?";
  return h;
}
std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[64];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

// the facade's own Cyclone configuration for these interfaces and peers (no multicast), so the
// baseline runs over the same transport settings as the pipeline's Cyclone participants
std::string ddsperf_xml(const DdsperfConfig& c) {
  dds::DdsConfig d;
  d.domain_id = c.domain_id;
  d.interfaces = c.interfaces;
  d.peers = c.peers;
  d.multicast = false;
  return dds::cyclone_config_xml(d);
}

// ---- stage readers ------------------------------------------------------------------------------

struct StageReader {
  virtual ~StageReader() = default;
  // Calls f(source_stamp_ns, stage_stamp_ns) for every sample taken.
  virtual void drain(const std::function<void(int64_t, int64_t)>& f) = 0;
  virtual uint64_t gaps() const = 0;
  virtual void attach(Wakeup& w) = 0;
};
template <class T>
struct TypedReader : StageReader {
  std::unique_ptr<dds::Reader<T>> r;
  void drain(const std::function<void(int64_t, int64_t)>& f) override {
    T m;
    while (r->take_next(m)) {
      if constexpr (std::is_same_v<T, msg::FramePresented>)
        f(m.header().source_stamp_ns(), m.presented_ns());
      else
        f(m.header().source_stamp_ns(), m.header().publish_stamp_ns());
    }
  }
  uint64_t gaps() const override { return r->gaps(); }
  void attach(Wakeup& w) override { w.attach(*r); }
};
template <class T>
std::unique_ptr<StageReader> make_reader(dds::Participant& p, const std::string& topic,
                                         const dds::Qos& q) {
  auto s = std::make_unique<TypedReader<T>>();
  s->r = p.reader<T>(topic, q);
  return s;
}

class LatencyNode {
 public:
  static constexpr const char* kName = "latency";
  static constexpr const char* kDescription =
      "mimic latency: per-hop latency of a running pipeline (control: body_pose -> joint_target -> "
      "joint_command -> "
      "joint_state; video: camera -> stereo_view -> presented), matched by source stamp, with the "
      "clock offset to the "
      "other host measured against `mimic pong` and an optional ddsperf baseline; table, JSON, CDF "
      "and time-series PNG. "
      "`mimic latency compare a.json b.json ...` compares runs.";
  using Config = LatencyConfig;

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    const auto on = latency::select_stages(cfg.stages);
    if (!on) throw config::ConfigError(on.error().message);
    auto& part = ctx.participant();
    const dds::Qos deep{"latency", dds::Qos::Reliability::best_effort,
                        dds::Qos::Durability::volatile_, 4096};
    const dds::Qos video_deep{"latency_video", dds::Qos::Reliability::best_effort,
                              dds::Qos::Durability::volatile_, 32};
    for (size_t i = 0; i < kStageCount; ++i) {
      if (!(*on)[i]) continue;
      StageSamples s;
      s.def = i;
      s.topic = cfg.topics.of(i);
      s.host = cfg.hosts.of(i);
      if (s.topic.empty())
        throw config::ConfigError(std::string("topics.") + kStages[i].name + ": empty");
      std::unique_ptr<StageReader> r;
      switch (i) {
        case 0: r = make_reader<msg::BodyPose>(part, s.topic, deep); break;
        case 1: r = make_reader<msg::JointTarget>(part, s.topic, deep); break;
        case 2: r = make_reader<msg::JointCommand>(part, s.topic, deep); break;
        case 3: r = make_reader<msg::JointState>(part, s.topic, deep); break;
        case 4: r = make_reader<msg::ColorImage>(part, s.topic, video_deep); break;
        case 5: r = make_reader<msg::CompressedImage>(part, s.topic, video_deep); break;
        default: r = make_reader<msg::FramePresented>(part, s.topic, deep); break;
      }
      r->attach(wakeup_);
      stages_.push_back(std::move(s));
      readers_.push_back(std::move(r));
    }
    remote_ = false;
    for (const auto& s : stages_) remote_ = remote_ || s.host != cfg.local_host;
    for (const char* first : {"body_pose", "camera"})
      remote_ = remote_ || cfg.hosts.of(*stage_index(first)) != cfg.local_host;
    if (cfg.clock.probes > 0 && remote_) {
      auto q = dds::Qos::by_name(cfg.clock.qos);
      if (!q) throw config::ConfigError("clock.qos: " + q.error().message);
      const std::string suffix = cfg.clock.channel.empty() ? "" : "/" + cfg.clock.channel;
      ping_ = part.writer<msg::Probe>("mimic/probe/ping" + suffix, *q);
      pong_ = part.reader<msg::Probe>("mimic/probe/pong" + suffix, *q);
    }
    label_ = !cfg.label.empty() ? cfg.label
                                : (cfg.summary_json.empty()
                                       ? std::string("run")
                                       : std::filesystem::path(cfg.summary_json).stem().string());
    origin_ = ctx.instance() + "." + std::to_string(getpid());
  }

  void activate(Context& ctx) {
    started_utc_ = utc_now();
    if (ping_) {
      if (wait_for_pong()) {
        start_offset_ = measure_offset(ctx);
      } else {
        clock_note_ = "no `mimic pong` answered within " + fmt_num(cfg_.clock.discovery_timeout_s) +
                      " s: stamps of the other host are NOT corrected";
        log().warn("clock offset: {}", clock_note_);
      }
    } else if (!remote_) {
      clock_note_ = "every stage on the local host: no correction needed";
    } else {
      clock_note_ = "clock.probes = 0: stamps of the other host are NOT corrected";
    }
    if (start_offset_.ok)
      log().info(
          "clock offset (other host - this host): {:+.1f} us +- {:.1f} us (min RTT {:.1f} us, {} "
          "of {} answered)",
          start_offset_.offset_ns / 1e3, start_offset_.uncertainty_ns / 1e3,
          start_offset_.rtt_min_ns / 1e3, start_offset_.answered, start_offset_.sent);
    if (cfg_.ddsperf.enabled) {
      const DdsperfConfig& c = cfg_.ddsperf;
      const double d =
          c.duration_s > 0 ? c.duration_s : (cfg_.duration_s > 0 ? cfg_.duration_s : 10);
      ddsperf_.start({c.exe, c.domain_id, c.rate_hz, c.size, d, ddsperf_xml(c)});
    }
    // what arrived during the clock probes / discovery is not part of the measuring window
    for (auto& r : readers_) r->drain([](int64_t, int64_t) {});
    start_ = mono_now_ns();
    std::printf("measuring %s\n",
                cfg_.duration_s > 0 ? (fmt_num(cfg_.duration_s) + " s").c_str() : "until stopped");
    std::fflush(stdout);
  }

  StepResult step(Context& ctx) {
    wakeup_.wait_for(std::chrono::milliseconds(50));
    const int64_t now = mono_now_ns();
    for (size_t i = 0; i < stages_.size(); ++i) {
      StageSamples& s = stages_[i];
      readers_[i]->drain([&](int64_t src, int64_t stamp) {
        last_sample_ = now;
        s.add(src, stamp, static_cast<size_t>(cfg_.max_samples));
      });
    }
    uint64_t n = 0;
    for (const auto& s : stages_) n += s.samples;
    ctx.set_counter("samples", n);
    if (cfg_.duration_s > 0 && now - start_ >= seconds_to_ns(cfg_.duration_s)) return finish(ctx);
    if (cfg_.idle_exit_s > 0 && last_sample_ != 0 &&
        now - last_sample_ > seconds_to_ns(cfg_.idle_exit_s))
      return finish(ctx);
    return StepResult::running;
  }
  void deactivate(Context& ctx) {
    if (!finished_) finish(ctx);
  }

 private:
  bool wait_for_pong() {
    const auto timeout =
        std::chrono::milliseconds(static_cast<int64_t>(cfg_.clock.discovery_timeout_s * 1000));
    if (!ping_->wait_for_readers(1, timeout)) return false;
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
    while (pong_->matched_writers() == 0) {
      if (mono_now_ns() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }
  // Probes the pong at clock.rate_hz; the estimate is latency::estimate_offset's (NTP-style).
  OffsetEstimate measure_offset(Context& ctx) {
    int sent = 0;
    std::vector<latency::OffsetSample> got;
    const int64_t period = seconds_to_ns(1.0 / cfg_.clock.rate_hz);
    int64_t next = mono_now_ns();
    msg::Probe p, r;
    p.origin(origin_);
    for (int i = 0; i < cfg_.clock.probes && !ctx.stop_requested(); ++i) {
      const uint64_t id = ++probe_id_;
      p.id(id);
      const int64_t t1 = wall_now_ns();
      const int64_t m1 = mono_now_ns();
      p.header().source_stamp_ns(t1);
      p.origin_stamp_ns(t1);
      ping_->write(p);
      ++sent;
      const int64_t deadline = m1 + seconds_to_ns(cfg_.clock.reply_timeout_s);
      bool answered = false;
      while (!answered && mono_now_ns() < deadline) {
        if (!pong_->wait(std::chrono::nanoseconds(std::max<int64_t>(1, deadline - mono_now_ns()))))
          break;
        while (pong_->take_next(r)) {
          if (r.id() != id || r.origin() != origin_) continue;
          const int64_t t4 = wall_now_ns();
          const int64_t m4 = mono_now_ns();
          got.push_back(latency::offset_sample(
              t1, static_cast<double>(r.header().publish_stamp_ns()), t4, m4 - m1));
          answered = true;
        }
      }
      next += period;
      const int64_t wait = next - mono_now_ns();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    }
    return latency::estimate_offset(std::move(got), sent, cfg_.clock.keep_fraction, mono_now_ns());
  }

  StepResult finish(Context& ctx) {
    finished_ = true;
    const double measured_s = ns_to_seconds(mono_now_ns() - start_);
    json dp = cfg_.ddsperf.enabled ? ddsperf_.finish()
                                   : json{{"enabled", false},
                                          {"ran", false},
                                          {"note", "not run (ddsperf.enabled = false)"}};
    if (ping_ && start_offset_.ok && cfg_.clock.at_end && !ctx.stop_requested())
      end_offset_ = measure_offset(ctx);
    const latency::ClockCorrection clock = latency::combine_offsets(start_offset_, end_offset_);
    const bool have_offset = clock.measured();
    latency::HopOptions ho;
    ho.local_host = cfg_.local_host;
    ho.control_source_host = cfg_.hosts.body_pose;
    ho.video_source_host = cfg_.hosts.camera;
    ho.skip_s = cfg_.skip_s;
    ho.offset_ns = have_offset ? clock.offset_ns : 0.0;
    ho.corrected = have_offset;
    const std::vector<Hop> hops = latency::compute_hops(stages_, ho);

    // ---- table
    std::printf("== mimic latency: %s (%.1f s measured, this host = %s)\n", label_.c_str(),
                measured_s, cfg_.local_host.c_str());
    if (have_offset)
      std::printf(
          "clock offset (other host - this host): %+.1f us +- %.1f us (min RTT %.1f us; drift %s "
          "us/s)\n",
          clock.offset_ns / 1e3, clock.uncertainty_ns / 1e3, start_offset_.rtt_min_ns / 1e3,
          latency::fmt_us(clock.drift_us_per_s).c_str());
    else
      std::printf("clock offset: not measured (%s)\n", clock_note_.c_str());
    std::fputs(latency::hop_table(hops).c_str(), stdout);
    std::printf("stages:");
    bool any = false;
    for (size_t i = 0; i < stages_.size(); ++i) {
      const StageSamples& s = stages_[i];
      std::printf(" %s %llu samples (%zu sources, %llu gaps)%s", kStages[s.def].name,
                  static_cast<unsigned long long>(s.samples), s.sources.size(),
                  static_cast<unsigned long long>(readers_[i]->gaps()),
                  i + 1 == stages_.size() ? "" : ";");
      any = any || s.samples > 0;
    }
    std::printf("\n");
    if (!any)
      std::printf(
          "no data: no stage topic had a sample (is the pipeline running on this "
          "domain/namespace?)\n");
    if (dp.value("ran", false))
      std::printf(
          "ddsperf baseline (%d B, %s): round trip p50 %.1f us, p90 %.1f, p99 %.1f, max %.1f us "
          "(%ld round trips)\n",
          cfg_.ddsperf.size,
          cfg_.ddsperf.rate_hz > 0 ? (fmt_num(cfg_.ddsperf.rate_hz) + " Hz").c_str()
                                   : "back to back",
          latency::jnum(dp["rtt_us"], "p50"), latency::jnum(dp["rtt_us"], "p90"),
          latency::jnum(dp["rtt_us"], "p99"), latency::jnum(dp["rtt_us"], "max"),
          dp.value("roundtrips", 0L));
    else
      std::printf("ddsperf baseline: %s\n", dp.value("note", std::string("not run")).c_str());

    if (!cfg_.summary_json.empty()) write_json(hops, dp, measured_s, clock, any);
    if (!cfg_.cdf_png.empty()) write_cdf(hops);
    if (!cfg_.timeseries_png.empty()) write_timeseries(hops);
    std::fflush(stdout);
    return StepResult::done;
  }

  void write_json(const std::vector<Hop>& hops, const json& dp, double measured_s,
                  const latency::ClockCorrection& clock, bool any) {
    using latency::num;
    json j;
    j["tool"] = "mimic latency";
    j["label"] = label_;
    j["note"] = cfg_.note;
    j["host"] = hostname_str();
    j["local_host"] = cfg_.local_host;
    j["started_utc"] = started_utc_;
    j["duration_s"] = measured_s;
    j["skip_s"] = cfg_.skip_s;
    j["data"] = any;
    json c;
    c["measured"] = clock.measured();
    c["offset_us"] = num(clock.offset_ns / 1e3);
    c["uncertainty_us"] = num(clock.uncertainty_ns / 1e3);
    c["drift_us_per_s"] = num(clock.drift_us_per_s);
    c["note"] = clock_note_;
    c["start"] = latency::to_json(start_offset_);
    c["end"] = latency::to_json(end_offset_);
    j["clock"] = c;
    j["stages"] = json::array();
    for (size_t i = 0; i < stages_.size(); ++i) {
      const StageSamples& s = stages_[i];
      j["stages"].push_back({{"name", kStages[s.def].name},
                             {"path", kStages[s.def].path},
                             {"topic", s.topic},
                             {"host", s.host},
                             {"stamp", kStages[s.def].label},
                             {"samples", s.samples},
                             {"sources", s.sources.size()},
                             {"gaps", readers_[i]->gaps()},
                             {"overflow", s.overflow}});
    }
    j["hops"] = json::array();
    for (const auto& h : hops) j["hops"].push_back(latency::to_json(h));
    j["ddsperf"] = dp;
    std::ofstream f(cfg_.summary_json);
    f << j.dump(2) << "\n";
    if (!f)
      log().error("cannot write {}", cfg_.summary_json);
    else
      std::printf("summary: %s\n", cfg_.summary_json.c_str());
  }

  void write_cdf(const std::vector<Hop>& hops) {
    std::vector<plot::Raster> panels;
    for (const char* path : {"control", "video"}) {
      plot::Plot p(1000, 380);
      double hi = 0;
      for (const auto& h : hops) {
        if (h.path != path || h.ms.empty()) continue;
        std::vector<double> x = h.ms;
        std::sort(x.begin(), x.end());
        std::vector<double> y;
        for (size_t i = 0; i < x.size(); ++i)
          y.push_back(static_cast<double>(i + 1) / static_cast<double>(x.size()));
        hi = std::max(hi, latency::percentile(x, 99.5));
        plot::SeriesStyle st;
        if (h.kind == "end_to_end") st.line = plot::LineStyle::dashed;
        p.add_series(h.name + (h.kind == "end_to_end" ? " (end to end)" : ""), x, y, st);
      }
      if (p.series_count() == 0) continue;
      p.set_title(label_ + ": " + path + " path, latency CDF (x to the largest p99.5)")
          .set_x_label("latency [ms]")
          .set_y_label("fraction")
          .set_y_range(0, 1.02)
          .set_x_range(0, hi > 0 ? hi * 1.05 : 1);
      append_panel(p, panels);
    }
    write_panels(panels, cfg_.cdf_png, "CDF");
  }

  void write_timeseries(const std::vector<Hop>& hops) {
    std::vector<plot::Raster> panels;
    for (const auto& h : hops) {
      if (h.kind != "hop" || h.ms.empty()) continue;
      plot::Plot p(1000, 240);
      plot::SeriesStyle st;
      st.line = plot::LineStyle::markers;
      st.thickness = 1;
      p.set_title(label_ + ": " + h.name)
          .set_x_label("time [s] (source stamp)")
          .set_y_label("ms")
          .set_legend(false);
      p.add_series(h.name, h.t_s, h.ms, st);
      append_panel(p, panels);
    }
    write_panels(panels, cfg_.timeseries_png, "time series");
  }

  static void append_panel(const plot::Plot& p, std::vector<plot::Raster>& panels) {
    auto r = p.render();
    if (!r) {
      log().warn("latency plot: {}", r.error().message);
      return;
    }
    panels.push_back(std::move(*r));
  }
  static void write_panels(const std::vector<plot::Raster>& panels, const std::string& file,
                           const char* what) {
    if (panels.empty()) {
      std::printf("%s: no data to plot, %s not written\n", what, file.c_str());
      return;
    }
    if (auto ok = plot::write_png_column(file, panels))
      std::printf("%s: %s\n", what, file.c_str());
    else
      log().error("{}", ok.error().message);
  }

  Config cfg_;
  std::vector<StageSamples> stages_;
  std::vector<std::unique_ptr<StageReader>> readers_;  // one per stage, same order
  Wakeup wakeup_;
  std::unique_ptr<dds::Writer<msg::Probe>> ping_;
  std::unique_ptr<dds::Reader<msg::Probe>> pong_;
  OffsetEstimate start_offset_, end_offset_;
  std::string clock_note_, label_, origin_, started_utc_;
  uint64_t probe_id_ = 0;
  bool remote_ = false, finished_ = false;
  int64_t start_ = 0, last_sample_ = 0;
  latency::DdsperfRun ddsperf_;
};

}  // namespace

int latency_run_main(int argc, char** argv) { return run<LatencyNode>(argc, argv); }

}  // namespace mimic::cli

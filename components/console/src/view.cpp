#include "mimic/console/view.hpp"

#include <algorithm>
#include <cmath>

namespace mimic::console {
namespace {

using nlohmann::json;

double age_s(int64_t now, int64_t then) {
  return then == 0 ? -1 : static_cast<double>(now - then) * 1e-9;
}
json finite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Nearest-rank percentile (as `mimic monitor` / `mimic latency` count it); NaN when empty.
double nearest_rank(std::vector<double>& v, double p) {
  if (v.empty()) return NAN;
  const auto k = static_cast<std::ptrdiff_t>(std::min(
      v.size() - 1, static_cast<size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<size_t>(k)];
}

const char* status_name(uint8_t s) {
  switch (s) {
    case msg::STATUS_OK: return "OK";
    case msg::STATUS_DEGRADED: return "DEGRADED";
    case msg::STATUS_STALE: return "STALE";
    case msg::STATUS_ERROR: return "ERROR";
  }
  return "?";
}
const char* lifecycle_name(uint8_t s) {
  switch (s) {
    case msg::LIFECYCLE_UNCONFIGURED: return "unconfigured";
    case msg::LIFECYCLE_INACTIVE: return "inactive";
    case msg::LIFECYCLE_ACTIVE: return "active";
    case msg::LIFECYCLE_FINALIZED: return "finalized";
  }
  return "?";
}

}  // namespace

const char* ConsoleView::safety_code_name(uint8_t code) {
  static const char* names[] = {"OK",    "LIMITED", "REJECTED", "HOLDING",
                                "STALE", "DEADMAN", "ESTOPPED", "FAULT"};
  return code < 8 ? names[code] : "?";
}

const char* ConsoleView::mode_name(uint8_t mode) {
  switch (mode) {
    case msg::MODE_IDLE: return "idle";
    case msg::MODE_GAMEPAD: return "gamepad";
    case msg::MODE_FULL_BODY: return "full_body";
    case msg::MODE_CALIBRATION: return "calibration";
  }
  return "?";
}

void ConsoleView::on_health(const msg::Health& h, int64_t now) {
  const std::string key = h.instance().empty() ? h.node_name() : h.instance();
  auto it = components_.find(key);
  if (it == components_.end()) {
    if (components_.size() >= opt_.max_components) {
      ++unlisted_health_;
      return;
    }
    it = components_.emplace(key, Component{}).first;
  }
  Component& c = it->second;
  if (c.seen_mono != 0) {
    const double dt = static_cast<double>(now - c.seen_mono) * 1e-9;
    c.interval_s = c.interval_s == 0 ? dt : 0.8 * c.interval_s + 0.2 * dt;
  }
  c.health = h;
  c.seen_mono = now;
}

double ConsoleView::timeout_s(const Component& c) const {
  return std::max(opt_.alive_timeout_s, 1.5 * c.interval_s);
}

bool ConsoleView::alive(const std::string& instance, int64_t now) const {
  auto it = components_.find(instance);
  if (it == components_.end()) return false;
  const Component& c = it->second;
  return age_s(now, c.seen_mono) <= timeout_s(c) && c.health.state() != msg::LIFECYCLE_FINALIZED;
}

void ConsoleView::on_stage(size_t i, int64_t source_ns, int64_t recv_wall_ns, int64_t now) {
  if (i >= stages_.size()) return;
  Stage& s = stages_[i];
  ++s.samples;
  // holding / periodic samples repeat the newest source stamp: only the first one is latency
  if (source_ns <= s.last_source || source_ns <= 0) return;
  s.last_source = source_ns;
  s.window.emplace_back(now, static_cast<double>(recv_wall_ns - source_ns) * 1e-6);
  if (s.window.size() > 100000) s.window.pop_front();
}

void ConsoleView::on_safety(const msg::SafetyStatus& s, int64_t now) {
  safety_ = s;
  safety_mono_ = now;
}
void ConsoleView::on_walk(const msg::WalkCommand& w, int64_t now) {
  walk_ = w;
  walk_mono_ = now;
}
void ConsoleView::on_mode(uint8_t mode, int64_t now) {
  mode_ = mode;
  mode_mono_ = now;
}
void ConsoleView::on_speech(const std::string& text, int64_t now) {
  speech_ = text;
  speech_mono_ = now;
}

void ConsoleView::set_plot_joints(std::vector<std::string> joints) {
  plot_joints_ = std::move(joints);
  for (auto& p : plot_) p = Plot{};
}

void ConsoleView::on_joints(Series series, const std::vector<std::string>& names,
                            const std::vector<double>& positions, int64_t stamp_wall_ns) {
  Plot& p = plot_[static_cast<int>(series)];
  if (plot_joints_.empty() || p.stamp.size() >= opt_.max_plot_samples) return;
  if (p.values.size() != plot_joints_.size()) p.values.assign(plot_joints_.size(), {});
  p.stamp.push_back(stamp_wall_ns);
  for (size_t j = 0; j < plot_joints_.size(); ++j) {
    double v = NAN;
    for (size_t k = 0; k < names.size() && k < positions.size(); ++k)
      if (names[k] == plot_joints_[j]) v = positions[k];
    p.values[j].push_back(v);
  }
}

void ConsoleView::on_video(int channel, uint32_t width, uint32_t height, int64_t now) {
  if (channel < 0 || channel > 1) return;
  Video& v = video_[channel];
  ++v.frames;
  v.width = width;
  v.height = height;
  v.mono = now;
}

json ConsoleView::state(int64_t now, int64_t now_wall) {
  json j;
  j["stamp_ns"] = now_wall;
  json comps = json::array();
  // a process that ended cleanly (lifecycle finalized: a tool after its job) is listed as exited
  // for a while, then dropped; one that went silent stays, dead, until it comes back
  std::erase_if(components_, [&](const auto& kv) {
    return kv.second.health.state() == msg::LIFECYCLE_FINALIZED &&
           age_s(now, kv.second.seen_mono) > opt_.exited_keep_s;
  });
  for (const auto& [key, c] : components_) {
    const msg::Health& h = c.health;
    json counters = json::object();
    for (const auto& k : h.counters()) counters[k.name()] = k.value();
    const double age = age_s(now, c.seen_mono);
    comps.push_back({{"instance", key},
                     {"node", h.node_name()},
                     {"host", h.host()},
                     {"pid", h.pid()},
                     {"state", lifecycle_name(h.state())},
                     {"status", h.status()},
                     {"status_name", status_name(h.status())},
                     {"last_error", h.last_error()},
                     {"age_s", age},
                     {"alive", alive(key, now)},
                     {"exited", h.state() == msg::LIFECYCLE_FINALIZED},
                     {"timeout_s", timeout_s(c)},
                     {"uptime_s", static_cast<double>(h.uptime_ns()) * 1e-9},
                     {"counters", counters}});
  }
  j["components"] = comps;
  j["unlisted_health"] = unlisted_health_;
  json stages = json::array();
  const int64_t window_ns = static_cast<int64_t>(opt_.latency_window_s * 1e9);
  for (size_t i = 0; i < stages_.size(); ++i) {
    Stage& s = stages_[i];
    while (!s.window.empty() && now - s.window.front().first > window_ns) s.window.pop_front();
    std::vector<double> v;
    v.reserve(s.window.size());
    for (const auto& x : s.window) v.push_back(x.second);
    stages.push_back({{"topic", stage_topics()[i]},
                      {"samples", s.samples},
                      {"rate_hz", static_cast<double>(v.size()) / opt_.latency_window_s},
                      {"p50_ms", finite(nearest_rank(v, 50))},
                      {"p99_ms", finite(nearest_rank(v, 99))}});
  }
  j["stages"] = stages;
  if (safety_) {
    j["safety"] = {{"code", safety_->code()},
                   {"code_name", safety_code_name(safety_->code())},
                   {"reason", safety_->reason()},
                   {"estop_latched", safety_->estop_latched()},
                   {"enabled", safety_->enabled()},
                   {"robot", safety_->robot()},
                   {"interventions", safety_->interventions()},
                   {"age_s", age_s(now, safety_mono_)}};
  } else {
    j["safety"] = nullptr;
  }
  if (walk_) {
    j["walk"] = {{"forward_mps", walk_->forward_mps()},
                 {"side_mps", walk_->side_mps()},
                 {"turn_radps", walk_->turn_radps()},
                 {"age_s", age_s(now, walk_mono_)}};
  } else {
    j["walk"] = nullptr;
  }
  if (mode_) {
    j["mode"] = {
        {"mode", *mode_}, {"mode_name", mode_name(*mode_)}, {"age_s", age_s(now, mode_mono_)}};
  } else {
    j["mode"] = nullptr;
  }
  j["speech"] = speech_mono_ == 0 ? json(nullptr)
                                  : json{{"text", speech_}, {"age_s", age_s(now, speech_mono_)}};
  json plot{{"joints", plot_joints_}};
  const char* names[] = {"target", "command", "state"};
  for (int s = 0; s < 3; ++s) {
    Plot& p = plot_[s];
    json t = json::array();
    for (int64_t st : p.stamp) t.push_back(static_cast<double>(st - now_wall) * 1e-9);
    json vals = json::array();
    for (const auto& series : p.values) {
      json a = json::array();
      for (double v : series) a.push_back(finite(v));
      vals.push_back(a);
    }
    plot[names[s]] = {{"t", t}, {"values", vals}};
    p = Plot{};
  }
  j["plot"] = plot;
  json video;
  const char* vnames[] = {"camera", "stereo"};
  for (int c = 0; c < 2; ++c) {
    video[vnames[c]] = {{"frames", video_[c].frames},
                        {"width", video_[c].width},
                        {"height", video_[c].height},
                        {"age_s", age_s(now, video_[c].mono)}};
  }
  j["video"] = video;
  return j;
}

}  // namespace mimic::console

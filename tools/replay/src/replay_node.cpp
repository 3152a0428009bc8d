#include "replay_node.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>

#include "mimic/core/log.hpp"
#include "mimic/core/ticker.hpp"

namespace mimic::replay {

namespace {
constexpr int64_t kMaxBlockNs = 100'000'000;  // a step blocks at most ~100 ms
constexpr int kRecordPollMs = 50;
}  // namespace

void ReplayNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  position_scale_ = cfg.position_unit == "cm" ? 100.0 : 1.0;
  if (cfg.mode == "record") {
    mode_ = Mode::record;
    if (cfg.capture_file.empty())
      throw config::ConfigError("capture_file: record mode needs a file to write");
    auto sock = mvn_gateway::UdpSocket::bind(cfg.record_bind_address, cfg.record_port,
                                             cfg.receive_buffer_bytes);
    if (!sock) throw StartError(sock.error().message);
    socket_.emplace(std::move(*sock));
    batch_ = std::make_unique<mvn_gateway::ReceiveBatch>();
    auto w = CaptureWriter::create(cfg.capture_file, wall_now_ns());
    if (!w) throw StartError(w.error().message);
    writer_.emplace(std::move(*w));
    ctx.set_counter("port", socket_->port());
    log().info("recording UDP {}:{} into {}", cfg.record_bind_address, socket_->port(),
               cfg.capture_file);
    return;
  }

  auto dest = mvn_gateway::ipv4_endpoint(cfg.destination_address, cfg.destination_port);
  if (!dest) throw config::ConfigError("destination_address: " + dest.error().message);
  destination_ = *dest;
  auto sock = mvn_gateway::UdpSocket::sender(4 << 20);
  if (!sock) throw StartError(sock.error().message);
  socket_.emplace(std::move(*sock));

  if (!cfg.capture_file.empty()) {
    mode_ = Mode::capture;
    auto r = CaptureReader::open(cfg.capture_file);
    if (!r) throw StartError(r.error().message);
    reader_.emplace(std::move(*r));
    log().info("replaying capture {} to {} at speed {}", cfg.capture_file,
               mvn_gateway::to_string(destination_), cfg.speed);
    return;
  }

  mode_ = Mode::bvh;
  for (const auto& s : cfg.sources) {
    if (s == "mvn") {
      send_mvn_ = true;
    } else if (s == "skeleton") {
      send_skeleton_ = true;
    } else if (s == "rgbd_camera") {
      throw config::ConfigError(
          "sources: 'rgbd_camera' (the virtual RGB-D camera) is not part of mimic_replay yet: it "
          "is built in "
          "components/pose_estimator");
    } else {
      throw config::ConfigError("sources: '" + s +
                                "' is not one of mvn, skeleton (rgbd_camera reserved)");
    }
  }
  if (!send_mvn_ && !send_skeleton_)
    throw config::ConfigError("sources: nothing to play (use mvn and/or skeleton)");

  auto bvh = motion::Bvh::load(cfg.bvh_file);
  if (!bvh) throw StartError("bvh_file: " + bvh.error().message);
  const auto n = static_cast<int>(bvh->frame_count());
  const int last = cfg.end_frame < 0 ? n - 1 : cfg.end_frame;
  if (cfg.start_frame >= n || last >= n || last < cfg.start_frame) {
    throw config::ConfigError("start_frame/end_frame: " + std::to_string(cfg.start_frame) + ".." +
                              std::to_string(last) + " is not a range of the " + std::to_string(n) +
                              " frames of " + cfg.bvh_file);
  }
  frame_time_s_ = bvh->frame_time_s();
  if (!(frame_time_s_ > 0)) throw StartError("bvh_file: frame time is not positive");
  frames_.reserve(static_cast<size_t>(last - cfg.start_frame + 1));
  for (int f = cfg.start_frame; f <= last; ++f) {
    auto seg = motion::mvn_segments(*bvh, bvh->pose(static_cast<size_t>(f)));
    if (!seg) throw StartError("bvh_file: " + seg.error().message);
    frames_.push_back(*seg);
  }
  items_.resize(23);
  if (send_skeleton_) {
    skeleton_writer_ =
        ctx.participant().writer<msg::Skeleton>(cfg.skeleton_topic, dds::Qos::sensor_stream());
    skeleton_.joint_set("MVN_23");
    skeleton_.header().frame_id("mvn_world");
    skeleton_.person_id(static_cast<uint32_t>(cfg.character_id));
    skeleton_.persons_in_view(1);
    skeleton_.joints().resize(23);
  }
  log().info("playing {} frames {}..{} ({:.0f} Hz x {}) as{}{}{}", cfg.bvh_file, cfg.start_frame,
             last, 1.0 / frame_time_s_, cfg.speed,
             send_mvn_ ? " MVN to " + mvn_gateway::to_string(destination_) : "",
             send_mvn_ && send_skeleton_ ? " and" : "",
             send_skeleton_ ? " " + skeleton_writer_->topic() : "");
}

void ReplayNode::activate(Context& ctx) {
  if (skeleton_writer_ && cfg_.wait_for_readers_s > 0) {
    const auto ms = static_cast<int64_t>(cfg_.wait_for_readers_s * 1000);
    if (!skeleton_writer_->wait_for_readers(1, std::chrono::milliseconds(ms))) {
      log().warn("no reader of {} after {} s; playing anyway", skeleton_writer_->topic(),
                 cfg_.wait_for_readers_s);
    }
  }
  t0_mono_ns_ = mono_now_ns();
  if (mode_ == Mode::record && cfg_.record_duration_s > 0) {
    record_until_mono_ns_ = t0_mono_ns_ + seconds_to_ns(cfg_.record_duration_s);
  }
  counters(ctx);
}

StepResult ReplayNode::step(Context& ctx) {
  StepResult r = StepResult::running;
  switch (mode_) {
    case Mode::bvh: r = step_bvh(ctx); break;
    case Mode::capture: r = step_capture(ctx); break;
    case Mode::record: r = step_record(ctx); break;
  }
  counters(ctx);
  return r;
}

void ReplayNode::sleep_until(int64_t due_mono_ns) const {
  sleep_until_mono_ns(std::min(due_mono_ns, mono_now_ns() + kMaxBlockNs));
}

void ReplayNode::send_frame(uint64_t i) {
  const auto& seg = frames_[static_cast<size_t>(i % frames_.size())];
  // sample counter = BVH frame number (+ whole loops), time code = its time in the recording
  const uint64_t counter = static_cast<uint64_t>(cfg_.start_frame) + i;
  if (send_mvn_) {
    for (size_t s = 0; s < 23; ++s) {
      auto& it = items_[s];
      it.id = static_cast<int32_t>(motion::kMvnSegments[s].id);
      for (int k = 0; k < 3; ++k) {
        it.position[static_cast<size_t>(k)] =
            static_cast<float>(seg[s].position_m[k] * position_scale_);
      }
      const auto& q = seg[s].orientation;
      it.orientation = {static_cast<float>(q.w()), static_cast<float>(q.x()),
                        static_cast<float>(q.y()), static_cast<float>(q.z())};
    }
    mvn_gateway::SampleHeader h;
    h.sample_counter = static_cast<uint32_t>(counter);
    h.time_code_ms =
        static_cast<uint32_t>(std::llround(static_cast<double>(counter) * frame_time_s_ * 1000.0));
    h.character_id = static_cast<uint8_t>(cfg_.character_id);
    mvn_gateway::encode_quaternion_pose(h, items_, static_cast<size_t>(cfg_.max_datagram_bytes),
                                        datagrams_);
    for (const auto& d : datagrams_) {
      if (socket_->send_to(destination_, d.data(), d.size())) {
        ++datagrams_sent_;
      } else {
        ++send_errors_;
      }
    }
  }
  if (send_skeleton_) {
    skeleton_.header().source_stamp_ns(wall_now_ns());
    for (size_t s = 0; s < 23; ++s) {
      auto& j = skeleton_.joints()[s];
      j.id(static_cast<uint32_t>(s));  // index in MVN_23 = MVN segment id - 1
      j.present(true);
      j.confidence(1.0f);
      j.position().x(seg[s].position_m.x());
      j.position().y(seg[s].position_m.y());
      j.position().z(seg[s].position_m.z());
    }
    skeleton_writer_->write(skeleton_);
    ++skeletons_;
  }
  ++frames_sent_;
}

StepResult ReplayNode::step_bvh(Context& ctx) {
  const uint64_t total = frames_.size();
  const double period_ns = frame_time_s_ * 1e9 / cfg_.speed;
  auto due = [&](uint64_t i) {
    return t0_mono_ns_ + static_cast<int64_t>(std::llround(static_cast<double>(i) * period_ns));
  };
  const int64_t now = mono_now_ns();
  while ((cfg_.loop || next_ < total) && due(next_) <= now && !ctx.stop_requested()) {
    max_lateness_ns_ = std::max(max_lateness_ns_, mono_now_ns() - due(next_));
    send_frame(next_);
    ++next_;
    if (next_ % total == 0) ++loops_;
    if (mono_now_ns() - now > kMaxBlockNs) break;  // far behind: let the runtime breathe
  }
  if (!cfg_.loop && next_ >= total) {
    log().info("played {} frames ({} datagrams, {} send errors, max lateness {:.2f} ms)",
               frames_sent_, datagrams_sent_, send_errors_,
               static_cast<double>(max_lateness_ns_) / 1e6);
    return StepResult::done;
  }
  sleep_until(due(next_));
  return StepResult::running;
}

StepResult ReplayNode::step_capture(Context& ctx) {
  for (;;) {
    if (ctx.stop_requested()) return StepResult::running;
    if (!have_record_) {
      auto r = reader_->next(record_);
      if (!r) throw std::runtime_error(r.error().message);
      if (!*r) {
        if (reader_->truncated()) log().warn("{}: the last record is truncated", cfg_.capture_file);
        if (!cfg_.loop || recorded_ == 0) {
          log().info("replayed {} datagrams ({} send errors, max lateness {:.2f} ms)",
                     datagrams_sent_, send_errors_, static_cast<double>(max_lateness_ns_) / 1e6);
          return StepResult::done;
        }
        ++loops_;
        loop_offset_ns_ +=
            last_record_t_ns_ - first_record_t_ns_ + 1'000'000;  // next round: 1 ms after the last
        have_first_ = false;
        if (!reader_->rewind()) throw std::runtime_error("cannot rewind " + cfg_.capture_file);
        continue;
      }
      have_record_ = true;
      if (!have_first_) {  // timing is relative to the first datagram, not to the recorder's start
        first_record_t_ns_ = record_.t_ns;
        have_first_ = true;
      }
    }
    const auto t =
        static_cast<double>(loop_offset_ns_ + (record_.t_ns - first_record_t_ns_)) / cfg_.speed;
    const int64_t due = t0_mono_ns_ + static_cast<int64_t>(t);
    const int64_t now = mono_now_ns();
    if (due > now) {
      sleep_until(due);
      return StepResult::running;
    }
    max_lateness_ns_ = std::max(max_lateness_ns_, now - due);
    if (socket_->send_to(destination_, record_.bytes.data(), record_.bytes.size())) {
      ++datagrams_sent_;
    } else {
      ++send_errors_;
    }
    last_record_t_ns_ = record_.t_ns;
    ++recorded_;  // records replayed
    have_record_ = false;
  }
}

StepResult ReplayNode::step_record(Context& ctx) {
  if (socket_->wait_readable(kRecordPollMs)) {
    for (int b = 0; b < 64 && !ctx.stop_requested(); ++b) {
      const size_t n = socket_->receive_batch(*batch_);
      if (n == 0) break;
      const int64_t wall = wall_now_ns();
      for (size_t i = 0; i < n; ++i) {
        const int64_t stamp = batch_->stamp_ns[i] != 0 ? batch_->stamp_ns[i] : wall;
        const auto t =
            static_cast<uint64_t>(std::max<int64_t>(0, stamp - writer_->start_wall_ns()));
        if (!writer_->write(t, batch_->data(i), batch_->size[i]))
          throw std::runtime_error("cannot write " + cfg_.capture_file);
        ++recorded_;
        if (cfg_.record_count > 0 && recorded_ >= static_cast<uint64_t>(cfg_.record_count)) {
          writer_->flush();
          log().info("recorded {} datagrams into {}", recorded_, cfg_.capture_file);
          return StepResult::done;
        }
      }
    }
    writer_->flush();
  }
  if (record_until_mono_ns_ != 0 && mono_now_ns() >= record_until_mono_ns_) {
    writer_->flush();
    log().info("recorded {} datagrams into {}", recorded_, cfg_.capture_file);
    return StepResult::done;
  }
  return StepResult::running;
}

void ReplayNode::counters(Context& ctx) {
  ctx.set_counter("frames", frames_sent_);
  ctx.set_counter("datagrams_sent", datagrams_sent_);
  ctx.set_counter("send_errors", send_errors_);
  ctx.set_counter("skeletons", skeletons_);
  ctx.set_counter("loops", loops_);
  ctx.set_counter(mode_ == Mode::record ? "recorded" : "replayed", recorded_);
  ctx.set_counter("max_lateness_us", static_cast<uint64_t>(max_lateness_ns_ / 1000));
}

void ReplayNode::deactivate(Context& ctx) {
  if (writer_) writer_->flush();
  if (skeleton_writer_ && skeletons_ > 0 && !ctx.stop_requested() && cfg_.end_linger_s > 0) {
    // the stream ended (not stopped): the participant outlives the last frame by end_linger_s
    skeleton_writer_->flush(
        std::chrono::milliseconds(static_cast<int64_t>(cfg_.end_linger_s * 1000)));
    const int64_t until = mono_now_ns() + seconds_to_ns(cfg_.end_linger_s);
    while (mono_now_ns() < until && !ctx.stop_requested()) sleep_until(until);
  }
  counters(ctx);
}

}  // namespace mimic::replay

#pragma once
// One WebSocket client's outgoing frames: bounded, and newest-wins for what may be dropped.
// A frame pushed with a slot (the console state, a video channel, one Foxglove subscription)
// replaces that slot's frame if it is still waiting, so a client that reads slower than mimic
// publishes gets the newest state and the newest frame, never a backlog; frames without a slot
// (replies, channel advertisements) queue in order. The bound is on bytes and on frame count:
// a frame that would exceed it is dropped (slotted) or reported (unslotted: the caller closes a
// client that does not read even its replies). No I/O, no locking (one io thread owns it).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

namespace mimic::console {

struct Frame {
  std::shared_ptr<const std::string> data;  // shared by every client it goes to
  bool binary = false;
  uint64_t slot = 0;  // 0: queued in order, never replaced
};

class Outbox {
 public:
  enum class Push { queued, replaced, dropped, overflow };
  Outbox(size_t max_bytes, size_t max_frames) : max_bytes_(max_bytes), max_frames_(max_frames) {}

  Push push(Frame f) {
    const size_t n = f.data ? f.data->size() : 0;
    if (f.slot != 0) {
      for (auto& q : queue_) {
        if (q.slot == f.slot) {
          const size_t old = q.data ? q.data->size() : 0;
          if (bytes_ - old + n > max_bytes_) {
            ++dropped_;
            return Push::dropped;
          }
          bytes_ = bytes_ - old + n;
          q = std::move(f);
          ++replaced_;
          return Push::replaced;
        }
      }
    }
    if (bytes_ + n > max_bytes_ || queue_.size() >= max_frames_) {
      ++dropped_;
      return f.slot != 0 ? Push::dropped : Push::overflow;
    }
    bytes_ += n;
    queue_.push_back(std::move(f));
    return Push::queued;
  }
  bool empty() const { return queue_.empty(); }
  // The oldest waiting frame, removed (the caller writes it; it no longer counts as waiting).
  Frame pop() {
    Frame f = std::move(queue_.front());
    queue_.pop_front();
    bytes_ -= f.data ? f.data->size() : 0;
    return f;
  }
  size_t bytes() const { return bytes_; }
  size_t size() const { return queue_.size(); }
  uint64_t dropped() const { return dropped_; }
  uint64_t replaced() const { return replaced_; }

 private:
  size_t max_bytes_, max_frames_;
  std::deque<Frame> queue_;
  size_t bytes_ = 0;
  uint64_t dropped_ = 0, replaced_ = 0;
};

}  // namespace mimic::console

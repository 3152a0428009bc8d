#pragma once
// Text to speech through espeak-ng, on a thread of its own with a bounded queue, so speaking never
// blocks the control loop. Output: the audio device when there is one, else one WAV file per
// utterance (speech_<seq>.wav, written to a temporary name and renamed when complete).
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

namespace mimic::robot_adapter {

struct SpeechOptions {
  std::string output = "auto";  // auto | audio | wav | off
  std::string dir;              // where WAV files go (the node resolves "" to <state dir>/speech)
  std::string voice = "en";     // default voice when a request names none
  size_t queue_size = 8;        // requests waiting; more are dropped (counted)
  size_t max_chars = 500;       // longer texts are cut
};

struct SpeechStats {
  std::string mode;  // "audio", "wav", "off", "failed"
  std::string error;
  uint64_t requested = 0, spoken = 0, dropped = 0, errors = 0, truncated = 0, files = 0;
  std::string last_file;
};

class SpeechEngine {
 public:
  explicit SpeechEngine(SpeechOptions o);
  ~SpeechEngine();
  SpeechEngine(const SpeechEngine&) = delete;
  SpeechEngine& operator=(const SpeechEngine&) = delete;
  // Queues a request; false when it was dropped (queue full, engine off or failed, empty text).
  bool say(const std::string& text, const std::string& voice, float rate_wpm, uint64_t seq);
  SpeechStats stats() const;
  // Waits until the queue is empty and nothing is being spoken; false on timeout.
  bool wait_idle(int timeout_ms) const;
  // True when an audio output device (ALSA playback device or a PulseAudio/PipeWire socket) exists.
  static bool audio_device_present();

 private:
  struct Request {
    std::string text, voice;
    float rate_wpm = 0;
    uint64_t seq = 0;
  };
  void run();
  bool init(const std::string& mode);
  void speak(const Request& r);
  SpeechOptions opt_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::deque<Request> queue_;
  bool busy_ = false, stop_ = false;
  SpeechStats stats_;
  int sample_rate_ = 0;
  std::string current_mode_;
  std::thread thread_;
};

}  // namespace mimic::robot_adapter

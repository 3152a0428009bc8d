#include "mimic/robot_adapter/speech.hpp"

#include <espeak-ng/speak_lib.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "mimic/core/clock.hpp"
#include "mimic/core/log.hpp"

namespace mimic::robot_adapter {
namespace {

namespace fs = std::filesystem;

// espeak-ng is one global engine per process, and espeak_Terminate followed by a new
// espeak_Initialize deadlocks in 1.51 (its fifo thread): initialise once, never terminate, and
// let one engine at a time use it.
std::mutex g_espeak_mutex;
std::string g_espeak_mode;  // "" = not initialised
int g_espeak_rate = 0;

struct Collect {
  std::vector<short> samples;
};

int synth_callback(short* wav, int n, espeak_EVENT* events) {
  if (wav != nullptr && n > 0 && events != nullptr && events->user_data != nullptr) {
    auto* c = static_cast<Collect*>(events->user_data);
    c->samples.insert(c->samples.end(), wav, wav + n);
  }
  return 0;  // continue
}

// speech_dir: created mode 0700 if missing; refused if it is a symbolic link or belongs to another
// user (a directory someone else made in a shared place such as /tmp). "" if usable, else why not.
std::string prepare_dir(const std::string& dir) {
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0) {
    std::error_code ec;
    fs::create_directories(fs::path(dir).parent_path(), ec);
    if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
      return "speech_dir '" + dir + "': cannot create it: " + std::strerror(errno);
    if (::lstat(dir.c_str(), &st) != 0) return "speech_dir '" + dir + "': " + std::strerror(errno);
  }
  if (S_ISLNK(st.st_mode)) return "speech_dir '" + dir + "' is a symbolic link (not followed)";
  if (!S_ISDIR(st.st_mode)) return "speech_dir '" + dir + "' is not a directory";
  if (st.st_uid != ::geteuid())
    return "speech_dir '" + dir + "' belongs to another user (uid " + std::to_string(st.st_uid) +
           ")";
  if (::access(dir.c_str(), W_OK) != 0) return "speech_dir '" + dir + "' is not writable";
  return "";
}

// The WAV file is written to "<name>.part", created new (never through a symbolic link), mode
// 0600, then renamed over the name (a link there is replaced, not followed).
bool write_wav(const fs::path& path, const std::vector<short>& s, int rate) {
  std::string b;
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  auto u16 = [&](uint16_t v) {
    b.push_back(static_cast<char>(v & 0xff));
    b.push_back(static_cast<char>(v >> 8));
  };
  const uint32_t data_bytes = static_cast<uint32_t>(s.size() * 2);
  b += "RIFF";
  u32(36 + data_bytes);
  b += "WAVEfmt ";
  u32(16);
  u16(1);  // PCM
  u16(1);  // mono
  u32(static_cast<uint32_t>(rate));
  u32(static_cast<uint32_t>(rate) * 2);
  u16(2);
  u16(16);
  b += "data";
  u32(data_bytes);
  for (short v : s) u16(static_cast<uint16_t>(v));  // little endian
  const std::string tmp = path.string() + ".part";
  ::unlink(tmp.c_str());  // a leftover (or a planted link) is removed, never written through
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) return false;
  size_t done = 0;
  while (done < b.size()) {
    const ssize_t n = ::write(fd, b.data() + done, b.size() - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  ::close(fd);
  if (done != b.size()) {
    ::unlink(tmp.c_str());
    return false;
  }
  return ::rename(tmp.c_str(), path.c_str()) == 0;
}

}  // namespace

bool SpeechEngine::audio_device_present() {
  if (const char* p = std::getenv("PULSE_SERVER"); p != nullptr && *p != '\0') return true;
  std::error_code ec;
  if (const char* x = std::getenv("XDG_RUNTIME_DIR"); x != nullptr && *x != '\0') {
    if (fs::exists(fs::path(x) / "pulse" / "native", ec)) return true;
  }
  if (fs::is_directory("/dev/snd", ec)) {
    for (const auto& e : fs::directory_iterator("/dev/snd", ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("pcmC", 0) == 0 && !n.empty() && n.back() == 'p')
        return true;  // a playback device
    }
  }
  return false;
}

SpeechEngine::SpeechEngine(SpeechOptions o) : opt_(std::move(o)) {
  stats_.mode = opt_.output == "off" ? "off" : "starting";
  if (opt_.output != "off") thread_ = std::thread([this] { run(); });
}

SpeechEngine::~SpeechEngine() {
  {
    std::lock_guard<std::mutex> l(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool SpeechEngine::say(const std::string& text, const std::string& voice, float rate_wpm,
                       uint64_t seq) {
  std::lock_guard<std::mutex> l(mutex_);
  ++stats_.requested;
  if (stats_.mode == "off" || stats_.mode == "failed" || text.empty() ||
      queue_.size() >= opt_.queue_size) {
    ++stats_.dropped;
    return false;
  }
  Request r{text, voice, rate_wpm, seq};
  if (r.text.size() > opt_.max_chars) {
    r.text.resize(opt_.max_chars);
    ++stats_.truncated;
  }
  queue_.push_back(std::move(r));
  cv_.notify_all();
  return true;
}

SpeechStats SpeechEngine::stats() const {
  std::lock_guard<std::mutex> l(mutex_);
  return stats_;
}

bool SpeechEngine::wait_idle(int timeout_ms) const {
  std::unique_lock<std::mutex> l(mutex_);
  return cv_.wait_for(l, std::chrono::milliseconds(timeout_ms),
                      [this] { return queue_.empty() && !busy_; });
}

bool SpeechEngine::init(const std::string& mode) {
  std::lock_guard<std::mutex> l(g_espeak_mutex);
  if (g_espeak_mode != mode) {
    const auto out = mode == "audio" ? AUDIO_OUTPUT_SYNCH_PLAYBACK : AUDIO_OUTPUT_SYNCHRONOUS;
    g_espeak_rate = espeak_Initialize(out, 200, nullptr, espeakINITIALIZE_DONT_EXIT);
    g_espeak_mode = g_espeak_rate > 0 ? mode : "";
  }
  sample_rate_ = g_espeak_rate;
  if (sample_rate_ <= 0) return false;
  if (espeak_SetVoiceByName(opt_.voice.c_str()) != EE_OK) {
    log().warn("speech: espeak-ng has no voice '{}', using its default", opt_.voice);
  }
  current_mode_ = mode;
  return true;
}

void SpeechEngine::run() {
  std::string mode = opt_.output;
  if (mode == "auto") mode = audio_device_present() ? "audio" : "wav";
  std::string error;
  if (mode == "wav") error = prepare_dir(opt_.dir);
  if (error.empty() && !init(mode)) {
    if (mode == "audio" && opt_.output == "auto" && init("wav")) {
      mode = "wav";
    } else {
      error = "espeak-ng initialisation failed (" + mode + ")";
    }
  }
  {
    std::lock_guard<std::mutex> l(mutex_);
    stats_.mode = error.empty() ? mode : "failed";
    stats_.error = error;
    if (!error.empty()) {
      stats_.dropped += queue_.size();
      queue_.clear();
    }
  }
  cv_.notify_all();
  if (!error.empty()) {
    log().error("speech: {}", error);
    return;
  }
  log().info("speech: espeak-ng ready, output {}{}", mode,
             mode == "wav" ? " (" + opt_.dir + ")" : "");
  while (true) {
    Request r;
    {
      std::unique_lock<std::mutex> l(mutex_);
      cv_.wait(l, [this] { return stop_ || !queue_.empty(); });
      if (stop_) break;
      r = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    speak(r);
    {
      std::lock_guard<std::mutex> l(mutex_);
      busy_ = false;
    }
    cv_.notify_all();
  }
}

void SpeechEngine::speak(const Request& r) {
  std::unique_lock<std::mutex> engine(g_espeak_mutex);
  const std::string voice = r.voice.empty() ? opt_.voice : r.voice;
  espeak_SetSynthCallback(synth_callback);
  bool voice_ok = espeak_SetVoiceByName(voice.c_str()) == EE_OK;
  if (!voice_ok) espeak_SetVoiceByName(opt_.voice.c_str());
  const int rate = r.rate_wpm > 0 ? std::clamp(static_cast<int>(r.rate_wpm), espeakRATE_MINIMUM,
                                               espeakRATE_MAXIMUM)
                                  : espeakRATE_NORMAL;
  espeak_SetParameter(espeakRATE, rate, 0);
  Collect c;
  const espeak_ERROR e = espeak_Synth(r.text.c_str(), r.text.size() + 1, 0, POS_CHARACTER, 0,
                                      espeakCHARS_UTF8, nullptr, &c);
  engine.unlock();
  std::string file;
  bool ok = e == EE_OK;
  if (ok && current_mode_ == "wav") {
    const fs::path p = fs::path(opt_.dir) / ("speech_" + std::to_string(r.seq) + ".wav");
    ok = !c.samples.empty() && write_wav(p, c.samples, sample_rate_);
    if (ok) file = p.string();
  }
  std::lock_guard<std::mutex> l(mutex_);
  if (ok) {
    ++stats_.spoken;
    if (!file.empty()) {
      ++stats_.files;
      stats_.last_file = file;
    }
  } else {
    ++stats_.errors;
    static RateLimit rl(2.0);
    if (rl.ready())
      log().warn("speech: espeak-ng failed to speak seq {} (error {})", r.seq, static_cast<int>(e));
  }
  if (!voice_ok) {
    static RateLimit rl2(5.0);
    if (rl2.ready()) log().warn("speech: no voice '{}', used '{}'", voice, opt_.voice);
  }
}

}  // namespace mimic::robot_adapter

// Speech through espeak-ng to WAV files (this machine has no audio device): a file per request,
// named by sequence number, a valid RIFF/WAVE header with samples; a full queue drops (counted);
// "off" speaks nothing; an unwritable directory is a clear failure.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "mimic/robot_adapter/speech.hpp"
#include "temp_dir.hpp"

namespace mimic::robot_adapter {
namespace {

namespace fs = std::filesystem;

// <a private mkdtemp directory>/<tag> (not created: the engine makes it)
fs::path temp_dir(const std::string& tag) {
  static test::TempDir root("mimic-speech-test");
  return fs::path(root.path()) / tag;
}

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

uint32_t u32(const std::string& s, size_t at) {
  return static_cast<uint32_t>(static_cast<uint8_t>(s[at])) |
         static_cast<uint32_t>(static_cast<uint8_t>(s[at + 1])) << 8 |
         static_cast<uint32_t>(static_cast<uint8_t>(s[at + 2])) << 16 |
         static_cast<uint32_t>(static_cast<uint8_t>(s[at + 3])) << 24;
}

TEST(Speech, WritesOneWavFilePerRequestNamedBySequence) {
  const auto dir = temp_dir("wav");
  SpeechOptions o;
  o.output = "wav";
  o.dir = dir.string();
  {
    SpeechEngine e(o);
    EXPECT_TRUE(e.say("Hello, I am the robot.", "en", 0, 41));
    EXPECT_TRUE(e.say("Bonjour.", "fr", 220, 42));
    ASSERT_TRUE(e.wait_idle(20000));
    const auto s = e.stats();
    EXPECT_EQ(s.mode, "wav");
    EXPECT_EQ(s.spoken, 2u);
    EXPECT_EQ(s.files, 2u);
    EXPECT_EQ(s.errors, 0u);
  }
  for (int seq : {41, 42}) {
    const fs::path f = dir / ("speech_" + std::to_string(seq) + ".wav");
    ASSERT_TRUE(fs::exists(f)) << f;
    const std::string b = read_all(f);
    ASSERT_GT(b.size(), 44u + 2000u) << "at least a few thousand samples of speech";
    EXPECT_EQ(b.substr(0, 4), "RIFF");
    EXPECT_EQ(b.substr(8, 8), "WAVEfmt ");
    EXPECT_EQ(u32(b, 4), b.size() - 8);
    EXPECT_EQ(u32(b, 40), b.size() - 44);
    EXPECT_GE(u32(b, 24), 8000u) << "sample rate";
    // not silence
    int peak = 0;
    for (size_t i = 44; i + 1 < b.size(); i += 2) {
      const int v =
          static_cast<int16_t>(static_cast<uint8_t>(b[i]) | static_cast<uint8_t>(b[i + 1]) << 8);
      peak = std::max(peak, std::abs(v));
    }
    EXPECT_GT(peak, 1000);
  }
  EXPECT_FALSE(fs::exists(dir / "speech_41.wav.part"));
  fs::remove_all(dir);
}

TEST(Speech, AFullQueueDropsRequestsAndNeverBlocks) {
  const auto dir = temp_dir("queue");
  SpeechOptions o;
  o.output = "wav";
  o.dir = dir.string();
  o.queue_size = 2;
  SpeechEngine e(o);
  int accepted = 0;
  for (int i = 0; i < 50; ++i)
    accepted += e.say("This is a rather long sentence to keep the engine busy.", "", 0, i) ? 1 : 0;
  EXPECT_LE(accepted, 4);
  EXPECT_GE(e.stats().dropped, 46u);
  EXPECT_FALSE(e.say("", "", 0, 99)) << "empty text";
  ASSERT_TRUE(e.wait_idle(60000));
  fs::remove_all(dir);
}

TEST(Speech, OffSpeaksNothingAndAnUnwritableDirectoryFailsClearly) {
  SpeechOptions o;
  o.output = "off";
  SpeechEngine off(o);
  EXPECT_FALSE(off.say("hello", "", 0, 1));
  EXPECT_EQ(off.stats().mode, "off");

  o.output = "wav";
  o.dir = "/proc/no_such_dir/speech";
  SpeechEngine bad(o);
  for (int i = 0; i < 200 && bad.stats().mode == "starting"; ++i) usleep(10000);
  EXPECT_EQ(bad.stats().mode, "failed");
  EXPECT_NE(bad.stats().error.find("cannot create it"), std::string::npos) << bad.stats().error;
  EXPECT_FALSE(bad.say("hello", "", 0, 2));
}

// Nothing is written through a symbolic link: a speech_dir that is one is refused, and a link
// planted where the next file's temporary goes is replaced, its target untouched.
TEST(Speech, SymbolicLinksAreNeverFollowed) {
  const auto target = temp_dir("target");
  fs::create_directories(target);
  const auto link = temp_dir("link");
  fs::create_directory_symlink(target, link);
  SpeechOptions o;
  o.output = "wav";
  o.dir = link.string();
  SpeechEngine linked(o);
  for (int i = 0; i < 200 && linked.stats().mode == "starting"; ++i) usleep(10000);
  EXPECT_EQ(linked.stats().mode, "failed");
  EXPECT_NE(linked.stats().error.find("symbolic link"), std::string::npos) << linked.stats().error;

  const auto dir = temp_dir("planted");
  fs::create_directories(dir);
  const auto victim = temp_dir("victim.txt");
  std::ofstream(victim) << "untouched";
  fs::create_symlink(victim, dir / "speech_7.wav.part");
  o.dir = dir.string();
  {
    SpeechEngine e(o);
    EXPECT_TRUE(e.say("Hello.", "en", 0, 7));
    ASSERT_TRUE(e.wait_idle(20000));
    EXPECT_EQ(e.stats().files, 1u);
  }
  EXPECT_EQ(read_all(victim), "untouched");
  EXPECT_EQ(read_all(dir / "speech_7.wav").substr(0, 4), "RIFF");
  EXPECT_EQ(fs::status(dir / "speech_7.wav").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
}

TEST(Speech, LongTextIsCut) {
  const auto dir = temp_dir("long");
  SpeechOptions o;
  o.output = "wav";
  o.dir = dir.string();
  o.max_chars = 20;
  SpeechEngine e(o);
  EXPECT_TRUE(e.say(std::string(5000, 'a'), "", 0, 5));
  ASSERT_TRUE(e.wait_idle(20000));
  EXPECT_EQ(e.stats().truncated, 1u);
  EXPECT_TRUE(fs::exists(dir / "speech_5.wav"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mimic::robot_adapter

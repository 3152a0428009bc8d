// The gateway's SDL poller and publish loop driven in-process through SDL's virtual joysticks
// (the virtual device exists only inside the process that created it). States go out through a
// real DDS writer and are asserted on a probe participant's operator/gamepad reader.
#include <SDL2/SDL.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <map>
#include <thread>

#include "mimic/core/dds.hpp"
#include "mimic/gamepad_gateway/estop_button.hpp"
#include "mimic/gamepad_gateway/gateway.hpp"
#include "mimic/gamepad_gateway/sdl_gamepads.hpp"
#include "mimic/gamepad_gateway/virtual_pad.hpp"
#include "mimic/msg/all.hpp"

#include "domain.hpp"

namespace mimic::gamepad_gateway {
namespace {

using std::chrono::milliseconds;
constexpr int64_t kMs = 1'000'000;

// Domain: test::domain_for(); each test has its own topic namespace.
std::string unique_namespace() {
  static int n = 0;
  return "gp" + std::to_string(getpid()) + "_" + std::to_string(++n);
}
std::string unique_name(const std::string& what) {
  return "test " + what + " " + std::to_string(getpid());
}

uint32_t bit(uint32_t b) { return 1u << b; }

class GamepadSdlTest : public testing::Test {
 protected:
  void start(SdlOptions o = {}, int64_t period_ns = 10 * kMs) {
    auto p = SdlGamepads::open(o);
    ASSERT_TRUE(p.has_value()) << p.error().message;
    pads = std::move(*p);
    dds::DdsConfig cfg;
    cfg.vendor = "fast";
    cfg.domain_id = test::domain_for();
    cfg.topic_namespace = unique_namespace();
    auto gw = dds::Participant::create(cfg, "gateway_under_test");
    auto pr = dds::Participant::create(cfg, "probe");
    ASSERT_TRUE(gw && pr);
    gateway_side = *gw;
    probe = *pr;
    writer = gateway_side->writer<msg::GamepadState>("operator/gamepad", dds::Qos::sensor_stream());
    reader = probe->reader<msg::GamepadState>("operator/gamepad", dds::Qos::sensor_stream());
    // Both sides matched: a best-effort sample reaches only a reader that knows its writer.
    ASSERT_TRUE(writer->wait_for_readers(1, milliseconds(10000)));
    const int64_t deadline = mono_now_ns() + 10'000 * kMs;
    while (reader->matched_writers() == 0 && mono_now_ns() < deadline)
      std::this_thread::sleep_for(milliseconds(5));
    ASSERT_EQ(reader->matched_writers(), 1u);
    ScheduleOptions s;
    s.period_ns = period_ns;
    sut.emplace(*pads, s, [this](const PadState& st) {
      msg::GamepadState m;
      to_msg(st, m);
      writer->write(m);
      if (estop.pressed(st)) ++estop_engages;  // what the node does with every published state
    });
  }
  void TearDown() override {
    sut.reset();
    pads.reset();
  }
  // Steps the gateway (real clock, ~4 ms polls) until a received message satisfies pred;
  // every received message is also handed to `seen`.
  std::optional<msg::GamepadState> step_until(
      const std::function<bool(const msg::GamepadState&)>& pred,
      milliseconds timeout = milliseconds(10000)) {
    const int64_t deadline = mono_now_ns() + timeout.count() * kMs;
    while (mono_now_ns() < deadline) {
      sut->step(mono_now_ns(), wall_now_ns());
      if (reader->wait(milliseconds(4))) {
        for (auto& m : reader->take_all()) {
          received.push_back(m);
          if (pred(m)) return m;
        }
      }
    }
    return std::nullopt;
  }
  static std::function<bool(const msg::GamepadState&)> named(const std::string& n) {
    return [n](const msg::GamepadState& m) { return m.name() == n && m.connected(); };
  }
  VirtualPad attach(PadKind k, const std::string& name) {
    auto v = VirtualPad::attach(k, name);
    EXPECT_TRUE(v.has_value()) << v.error().message;
    return std::move(*v);
  }

  std::unique_ptr<SdlGamepads> pads;
  std::shared_ptr<dds::Participant> gateway_side, probe;
  std::unique_ptr<dds::Writer<msg::GamepadState>> writer;
  std::unique_ptr<dds::Reader<msg::GamepadState>> reader;
  std::optional<GamepadGateway> sut;
  std::vector<msg::GamepadState> received;
  EStopButton estop{msg::BUTTON_GUIDE};  // the node's default estop_button
  int estop_engages = 0;
};

TEST_F(GamepadSdlTest, AJoyConAppearsWithItsKindNameAndNeutralState) {
  start();
  const std::string name = unique_name("joycon L");
  VirtualPad v = attach(PadKind::joycon_left, name);
  const auto m = step_until(named(name));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->kind(), "joycon_left");
  EXPECT_EQ(m->pad_id(), v.instance_id());
  EXPECT_EQ(m->buttons(), 0u);
  EXPECT_FLOAT_EQ(m->left_x(), 0);
  EXPECT_FLOAT_EQ(m->left_y(), 0);
  EXPECT_FLOAT_EQ(m->left_trigger(), 0);
  EXPECT_FALSE(m->has_imu()) << "SDL 2.26 virtual joysticks have no sensors";
  EXPECT_EQ(m->header().frame_id(), "gamepad");
  EXPECT_LT(std::llabs(m->header().source_stamp_ns() - wall_now_ns()), 10'000'000'000LL);
  EXPECT_GE(m->header().seq(), 1u);
}

TEST_F(GamepadSdlTest, ButtonsSticksAndTriggersAreMappedAndNormalised) {
  start();
  const std::string name = unique_name("pro");
  VirtualPad v = attach(PadKind::pro, name);
  ASSERT_TRUE(step_until(named(name)));
  ASSERT_TRUE(v.set_button(msg::BUTTON_A, true));
  ASSERT_TRUE(v.set_button(msg::BUTTON_DPAD_LEFT, true));
  ASSERT_TRUE(v.set_button(msg::BUTTON_LEFT_SHOULDER, true));
  ASSERT_TRUE(v.set_button(msg::BUTTON_PADDLE2, true));
  ASSERT_TRUE(v.set_axis(PadAxis::left_y, -32768));  // SDL: up
  ASSERT_TRUE(v.set_axis(PadAxis::right_x, 16384));  // half right
  ASSERT_TRUE(v.set_axis(PadAxis::right_y, 32767));  // SDL: down
  ASSERT_TRUE(v.set_axis(PadAxis::left_trigger, 32767));
  ASSERT_TRUE(v.set_axis(PadAxis::right_trigger, 16384));
  const uint32_t want = bit(msg::BUTTON_A) | bit(msg::BUTTON_DPAD_LEFT) |
                        bit(msg::BUTTON_LEFT_SHOULDER) | bit(msg::BUTTON_PADDLE2);
  const auto m = step_until([&](const msg::GamepadState& x) {
    return x.name() == name && x.buttons() == want && x.right_trigger() > 0;
  });
  ASSERT_TRUE(m.has_value());
  EXPECT_FLOAT_EQ(m->left_x(), 0);
  EXPECT_FLOAT_EQ(m->left_y(), 1.0f) << "up is +1";
  // right stick (0.5, -1) -> radial dead zone 0.125: magnitude min(1, (1.118-0.125)/0.875) = 1
  EXPECT_NEAR(m->right_x(), 0.5 / std::hypot(0.5, 1.0), 1e-3);
  EXPECT_NEAR(m->right_y(), -1.0 / std::hypot(0.5, 1.0), 1e-3) << "down is negative";
  EXPECT_NEAR(m->left_trigger(), 1.0, 1e-4);
  EXPECT_NEAR(m->right_trigger(), 0.5, 1e-3);
  // release everything: all back to neutral
  for (uint32_t b :
       {msg::BUTTON_A, msg::BUTTON_DPAD_LEFT, msg::BUTTON_LEFT_SHOULDER, msg::BUTTON_PADDLE2}) {
    v.set_button(b, false);
  }
  v.set_axis(PadAxis::left_y, 0);
  v.set_axis(PadAxis::right_x, 6000);  // 0.18 -> inside nothing: (0.183-0.125)/0.875
  v.set_axis(PadAxis::right_y, 0);
  v.set_axis(PadAxis::left_trigger, 0);
  v.set_axis(PadAxis::right_trigger, 0);
  const auto r = step_until([&](const msg::GamepadState& x) {
    return x.name() == name && x.buttons() == 0 && x.left_trigger() == 0;
  });
  ASSERT_TRUE(r.has_value());
  EXPECT_FLOAT_EQ(r->left_y(), 0);
  EXPECT_NEAR(r->right_x(), (6000.0 / 32767 - 0.125) / 0.875, 1e-3);
}

TEST_F(GamepadSdlTest, EveryKindIsReportedAsTheIdlNamesIt) {
  // Four pads at once: one burst of four messages fits sensor_stream's history depth of 4 on a
  // reader (the topic is keyless: all pads share that history; see the README).
  start();
  const std::map<PadKind, std::string> together{{PadKind::pro, "pro"},
                                                {PadKind::joycon_left, "joycon_left"},
                                                {PadKind::joycon_right, "joycon_right"},
                                                {PadKind::joycon_pair, "joycon_pair"}};
  std::map<std::string, std::string> kind_by_name;
  auto all_seen = [&](const std::map<PadKind, std::string>& want) {
    return [&kind_by_name, want](const msg::GamepadState& m) {
      kind_by_name[m.name()] = m.kind();
      for (const auto& [k, s] : want) {
        if (kind_by_name.count(unique_name(s)) == 0) return false;
      }
      return true;
    };
  };
  {
    std::vector<VirtualPad> devs;
    for (const auto& [k, s] : together) devs.push_back(attach(k, unique_name(s)));
    step_until(all_seen(together));
  }
  const std::map<PadKind, std::string> generic{{PadKind::generic, "generic"}};
  VirtualPad g = attach(PadKind::generic, unique_name("generic"));
  step_until(all_seen(generic));
  for (const auto& [k, s] : together) EXPECT_EQ(kind_by_name[unique_name(s)], s);
  EXPECT_EQ(kind_by_name[unique_name("generic")], "generic");
}

TEST_F(GamepadSdlTest, AnUnpluggedPadPublishesConnectedFalseExactlyOnce) {
  start();
  const std::string a_name = unique_name("unplugged"), b_name = unique_name("stays");
  VirtualPad a = attach(PadKind::generic, a_name);
  VirtualPad b = attach(PadKind::joycon_right, b_name);
  ASSERT_TRUE(step_until(named(a_name)));
  ASSERT_TRUE(step_until(named(b_name)));
  const uint32_t a_id = a.instance_id();
  ASSERT_TRUE(a.set_button(msg::BUTTON_START, true));  // held while unplugged
  ASSERT_TRUE(step_until(
      [&](const msg::GamepadState& m) { return m.pad_id() == a_id && m.buttons() != 0; }));
  a.detach();
  const auto gone =
      step_until([&](const msg::GamepadState& m) { return m.pad_id() == a_id && !m.connected(); });
  ASSERT_TRUE(gone.has_value());
  EXPECT_EQ(gone->buttons(), 0u) << "a disconnected pad holds nothing";
  EXPECT_EQ(gone->name(), a_name);
  EXPECT_FLOAT_EQ(gone->left_y(), 0);
  // The other pad keeps publishing periodically (10 ms); the unplugged one is never heard of again.
  const size_t mark = received.size();
  int b_after = 0;
  step_until(
      [&](const msg::GamepadState& m) { return m.pad_id() == b.instance_id() && ++b_after >= 20; });
  ASSERT_GE(b_after, 20);
  for (size_t i = mark; i < received.size(); ++i) EXPECT_NE(received[i].pad_id(), a_id);
  int disconnects = 0;
  for (const auto& m : received) disconnects += (m.pad_id() == a_id && !m.connected()) ? 1 : 0;
  EXPECT_EQ(disconnects, 1);
  EXPECT_EQ(pads->counters().disconnects, 1u);
  // Plugged in again: a new pad id.
  VirtualPad again = attach(PadKind::generic, a_name);
  const auto back = step_until(named(a_name));
  ASSERT_TRUE(back.has_value());
  EXPECT_NE(back->pad_id(), a_id);
  EXPECT_EQ(back->pad_id(), again.instance_id());
}

TEST_F(GamepadSdlTest, ChangesGoOutOnTheNextPollAndOtherwiseOncePerPeriod) {
  // Schedule time is what the gateway is told: 1 s period, polls 1 ms apart.
  start({}, 1000 * kMs);
  const std::string name = unique_name("schedule");
  VirtualPad v = attach(PadKind::pro, name);
  auto present = [&] {
    for (const auto& p : pads->pads()) {
      if (p.name == name) return true;
    }
    return false;
  };
  int64_t t = mono_now_ns();
  const int64_t deadline = t + 10'000 * kMs;
  while (!present() && mono_now_ns() < deadline) {
    sut->step(t += kMs, wall_now_ns());
    std::this_thread::sleep_for(milliseconds(1));  // poll pacing
  }
  ASSERT_TRUE(present());
  const uint64_t first = sut->published();
  sut->step(t += kMs, wall_now_ns());
  sut->step(t += kMs, wall_now_ns());
  EXPECT_EQ(sut->published(), first) << "no change, period not over";
  v.set_button(msg::BUTTON_Y, true);
  sut->step(t += kMs, wall_now_ns());
  EXPECT_EQ(sut->published(), first + 1) << "the change goes out on this poll";
  std::optional<msg::GamepadState> got;
  for (int64_t end = mono_now_ns() + 5000 * kMs; !got && mono_now_ns() < end;) {
    if (reader->wait(milliseconds(20))) {
      for (auto& x : reader->take_all()) {
        if (x.name() == name && x.buttons() == bit(msg::BUTTON_Y)) got = x;
      }
    }
  }
  ASSERT_TRUE(got.has_value()) << "and reaches the reader";
  sut->step(t += 1000 * kMs, wall_now_ns());
  EXPECT_EQ(sut->published(), first + 2) << "periodic";
}

TEST_F(GamepadSdlTest, APressAndReleaseBetweenTwoPollsIsStillSeen) {
  start();
  const std::string name = unique_name("tap");
  VirtualPad v = attach(PadKind::joycon_right, name);
  ASSERT_TRUE(step_until(named(name)));
  // What SDL's drivers queue for a short tap: a button-down and a button-up event before the
  // next poll; the state read at the poll is "released".
  for (Uint32 type : {SDL_CONTROLLERBUTTONDOWN, SDL_CONTROLLERBUTTONUP}) {
    SDL_Event e;
    SDL_zero(e);
    e.type = type;
    e.cbutton.which = static_cast<SDL_JoystickID>(v.instance_id());
    e.cbutton.button = SDL_CONTROLLER_BUTTON_X;
    e.cbutton.state = type == SDL_CONTROLLERBUTTONDOWN ? SDL_PRESSED : SDL_RELEASED;
    ASSERT_EQ(SDL_PushEvent(&e), 1);
  }
  const auto tap =
      step_until([&](const msg::GamepadState& m) { return m.name() == name && m.buttons() != 0; });
  ASSERT_TRUE(tap.has_value());
  EXPECT_EQ(tap->buttons(), bit(msg::BUTTON_X));
  EXPECT_TRUE(step_until([&](const msg::GamepadState& m) {
    return m.name() == name && m.buttons() == 0;
  })) << "and released on the next message";
}

// The e-stop button through the real SDL path: a press of Home (guide) on a Joy-Con is one
// engage; holding it, other buttons and the release are none; a second press is a second engage.
TEST_F(GamepadSdlTest, TheEStopButtonEngagesOncePerPress) {
  start();
  const std::string name = unique_name("estop");
  VirtualPad v = attach(PadKind::joycon_right, name);
  ASSERT_TRUE(step_until(named(name)));
  ASSERT_TRUE(v.set_button(msg::BUTTON_A, true));
  ASSERT_TRUE(
      step_until([&](const msg::GamepadState& m) { return m.name() == name && m.buttons() != 0; }));
  EXPECT_EQ(estop_engages, 0) << "another button";
  for (int press = 1; press <= 2; ++press) {
    ASSERT_TRUE(v.set_button(msg::BUTTON_GUIDE, true));
    ASSERT_TRUE(step_until([&](const msg::GamepadState& m) {
      return m.name() == name && (m.buttons() & bit(msg::BUTTON_GUIDE)) != 0;
    }));
    EXPECT_EQ(estop_engages, press);
    // held for a few periodic messages: still one engage per press
    const size_t seen = received.size();
    ASSERT_TRUE(step_until([&](const msg::GamepadState&) { return received.size() >= seen + 5; }));
    EXPECT_EQ(estop_engages, press);
    ASSERT_TRUE(v.set_button(msg::BUTTON_GUIDE, false));
    ASSERT_TRUE(step_until([&](const msg::GamepadState& m) {
      return m.name() == name && (m.buttons() & bit(msg::BUTTON_GUIDE)) == 0;
    }));
    EXPECT_EQ(estop_engages, press) << "the release engages nothing";
  }
  EXPECT_EQ(estop.presses(), 2u);
}

// A raw SDL virtual joystick that is not a game controller (no layout SDL could map).
int attach_plain_joystick(const char* name) {
  SDL_VirtualJoystickDesc d;
  SDL_zero(d);
  d.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
  d.type = SDL_JOYSTICK_TYPE_UNKNOWN;
  d.naxes = 2;
  d.nbuttons = 4;
  d.vendor_id = 0x1234;
  d.product_id = 0x0042;
  d.name = name;
  return SDL_JoystickAttachVirtualEx(&d);
}

TEST_F(GamepadSdlTest, AJoystickWithoutMappingIsCountedAndNotPublished) {
  start();
  const std::string plain = unique_name("plain stick"), pad_name = unique_name("real pad");
  ASSERT_GE(attach_plain_joystick(plain.c_str()), 0) << SDL_GetError();
  VirtualPad v = attach(PadKind::generic, pad_name);
  ASSERT_TRUE(step_until(named(pad_name)));
  int later = 0;
  step_until([&](const msg::GamepadState& m) { return m.name() == pad_name && ++later >= 10; });
  for (const auto& m : received) EXPECT_NE(m.name(), plain);
  EXPECT_EQ(pads->counters().unmapped_joysticks, 1u);
  EXPECT_NE(pads->last_unmapped().find(plain), std::string::npos);
  EXPECT_NE(pads->last_unmapped().find("GUID"), std::string::npos);
}

TEST_F(GamepadSdlTest, AMappingsFileTurnsAPlainJoystickIntoAGamepad) {
  // The GUID SDL derives for the plain joystick goes into a gamecontrollerdb-style file.
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  ASSERT_EQ(SDL_InitSubSystem(SDL_INIT_JOYSTICK), 0);
  const std::string plain = unique_name("mapped stick");
  const int index = attach_plain_joystick(plain.c_str());
  ASSERT_GE(index, 0);
  char guid[64];
  SDL_JoystickGetGUIDString(SDL_JoystickGetDeviceGUID(index), guid, sizeof guid);
  const std::string path = testing::TempDir() + "/mappings_" + std::to_string(getpid()) + ".txt";
  std::ofstream(path)
      << "# test mapping\n"
      << guid << ",Mapped Test Stick,a:b0,b:b1,x:b2,y:b3,leftx:a0,lefty:a1,platform:Linux,\n";
  SdlOptions o;
  o.mappings_file = path;
  start(o);
  const auto m = step_until(named("Mapped Test Stick"));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->kind(), "generic");
  SDL_Joystick* j = SDL_JoystickOpen(index);
  ASSERT_NE(j, nullptr);
  ASSERT_EQ(SDL_JoystickSetVirtualButton(j, 2, 1), 0);     // b2 is "x"
  ASSERT_EQ(SDL_JoystickSetVirtualAxis(j, 1, -32768), 0);  // a1 is lefty: up
  const auto x =
      step_until([](const msg::GamepadState& s) { return s.buttons() == bit(msg::BUTTON_X); });
  ASSERT_TRUE(x.has_value());
  EXPECT_FLOAT_EQ(x->left_y(), 1.0f);
  EXPECT_EQ(pads->counters().unmapped_joysticks, 0u);
  SDL_JoystickClose(j);
  SDL_JoystickDetachVirtual(index);
  SDL_QuitSubSystem(SDL_INIT_JOYSTICK);
}

TEST(GamepadSdlOpenTest, AnUnreadableMappingsFileIsAnErrorNamingIt) {
  SdlOptions o;
  o.mappings_file = "/nonexistent/gamecontrollerdb.txt";
  const auto p = SdlGamepads::open(o);
  ASSERT_FALSE(p.has_value());
  EXPECT_NE(p.error().message.find("/nonexistent/gamecontrollerdb.txt"), std::string::npos);
  EXPECT_TRUE(SdlGamepads::open({}).has_value()) << "a failed open leaves SDL usable";
}

TEST(GamepadSdlOpenTest, OnlyOneInstancePerProcess) {
  auto first = SdlGamepads::open({});
  ASSERT_TRUE(first.has_value());
  EXPECT_FALSE(SdlGamepads::open({}).has_value());
  first->reset();
  EXPECT_TRUE(SdlGamepads::open({}).has_value());
}

}  // namespace
}  // namespace mimic::gamepad_gateway

#include "mimic/gamepad_gateway/sdl_gamepads.hpp"

#include <SDL2/SDL.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <set>

#include "mimic/core/log.hpp"

namespace mimic::gamepad_gateway {
namespace {

std::atomic<bool> g_instance_alive{false};

struct Pad {
  SDL_GameController* gc = nullptr;
  SDL_JoystickID id = -1;
  uint32_t tapped = 0;  // buttons that went down during this poll (SDL events)
  SDL_SensorType accel = SDL_SENSOR_INVALID;
  SDL_SensorType gyro = SDL_SENSOR_INVALID;
};

std::string guid_string(int device_index) {
  char buf[64] = {};
  SDL_JoystickGetGUIDString(SDL_JoystickGetDeviceGUID(device_index), buf, sizeof buf);
  return buf;
}

const char* str_or(const char* s, const char* fallback) { return s != nullptr ? s : fallback; }

}  // namespace

struct SdlGamepads::Impl {
  SdlOptions opt;
  std::vector<Pad> pads;  // same order as states
  std::vector<PadState> states;
  std::set<SDL_JoystickID> unmapped;  // joysticks already reported as unmapped
  SdlCounters counters;
  std::string last_unmapped;
  bool first_poll = true;

  ~Impl() {
    for (auto& p : pads) SDL_GameControllerClose(p.gc);
    SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
    g_instance_alive.store(false);
  }

  size_t find(SDL_JoystickID id) const {
    for (size_t i = 0; i < pads.size(); ++i) {
      if (pads[i].id == id) return i;
    }
    return SIZE_MAX;
  }

  void enable_imu(Pad& pad, PadState& st) {
    if (!opt.imu) return;
    SDL_SensorType a = SDL_SENSOR_ACCEL, g = SDL_SENSOR_GYRO;
    if (!SDL_GameControllerHasSensor(pad.gc, a) || !SDL_GameControllerHasSensor(pad.gc, g)) {
      // Combined Joy-Cons carry one IMU per Joy-Con.
      a = opt.pair_imu_right ? SDL_SENSOR_ACCEL_R : SDL_SENSOR_ACCEL_L;
      g = opt.pair_imu_right ? SDL_SENSOR_GYRO_R : SDL_SENSOR_GYRO_L;
      if (!SDL_GameControllerHasSensor(pad.gc, a) || !SDL_GameControllerHasSensor(pad.gc, g))
        return;
    }
    if (SDL_GameControllerSetSensorEnabled(pad.gc, a, SDL_TRUE) != 0 ||
        SDL_GameControllerSetSensorEnabled(pad.gc, g, SDL_TRUE) != 0) {
      ++counters.sensor_failures;
      log().warn("gamepad '{}': cannot enable its IMU: {}", st.name, SDL_GetError());
      return;
    }
    pad.accel = a;
    pad.gyro = g;
    st.has_imu = true;
  }

  // Opens every game controller not open yet; reports joysticks without a mapping once.
  void scan() {
    const int n = SDL_NumJoysticks();
    for (int i = 0; i < n; ++i) {
      const SDL_JoystickID id = SDL_JoystickGetDeviceInstanceID(i);
      if (id < 0 || find(id) != SIZE_MAX || unmapped.count(id) != 0) continue;
      if (!SDL_IsGameController(i)) {
        unmapped.insert(id);
        ++counters.unmapped_joysticks;
        last_unmapped = std::string("'") + str_or(SDL_JoystickNameForIndex(i), "?") + "' (GUID " +
                        guid_string(i) + ")";
        log().warn(
            "joystick {} has no game-controller mapping: ignored (add one with mappings_file)",
            last_unmapped);
        continue;
      }
      SDL_GameController* gc = SDL_GameControllerOpen(i);
      if (gc == nullptr) {
        ++counters.open_failures;
        log().warn("cannot open game controller {}: {}", i, SDL_GetError());
        continue;
      }
      Pad pad;
      pad.gc = gc;
      pad.id = id;
      PadState st;
      st.pad_id = static_cast<uint32_t>(id);
      st.name = str_or(SDL_GameControllerName(gc), "");
      st.kind = kind_from_sdl_type(SDL_GameControllerGetType(gc));
      enable_imu(pad, st);
      ++counters.connects;
      log().info("gamepad connected: id {} '{}' kind {}{}", id, st.name, to_string(st.kind),
                 st.has_imu ? " with IMU" : "");
      pads.push_back(pad);
      states.push_back(std::move(st));
    }
  }

  void remove(size_t i, std::vector<PadState>& removed, int64_t wall_ns) {
    PadState gone;
    gone.pad_id = states[i].pad_id;
    gone.name = states[i].name;
    gone.kind = states[i].kind;
    gone.connected = false;
    gone.stamp_ns = wall_ns;
    log().info("gamepad disconnected: id {} '{}'", gone.pad_id, gone.name);
    removed.push_back(std::move(gone));
    SDL_GameControllerClose(pads[i].gc);
    pads.erase(pads.begin() + static_cast<std::ptrdiff_t>(i));
    states.erase(states.begin() + static_cast<std::ptrdiff_t>(i));
    ++counters.disconnects;
  }

  void read(Pad& pad, PadState& st, int64_t wall_ns) {
    uint32_t buttons = pad.tapped;
    for (int b = 0; b < SDL_CONTROLLER_BUTTON_MAX; ++b) {
      if (SDL_GameControllerGetButton(pad.gc, static_cast<SDL_GameControllerButton>(b)) != 0) {
        if (const auto bit = button_bit(b)) buttons |= 1u << *bit;
      }
    }
    st.buttons = buttons;
    auto axis = [&](SDL_GameControllerAxis a) { return SDL_GameControllerGetAxis(pad.gc, a); };
    st.left = radial_deadzone({stick_axis(axis(SDL_CONTROLLER_AXIS_LEFTX), false),
                               stick_axis(axis(SDL_CONTROLLER_AXIS_LEFTY), true)},
                              opt.stick_deadzone);
    st.right = radial_deadzone({stick_axis(axis(SDL_CONTROLLER_AXIS_RIGHTX), false),
                                stick_axis(axis(SDL_CONTROLLER_AXIS_RIGHTY), true)},
                               opt.stick_deadzone);
    st.left_trigger = trigger_axis(axis(SDL_CONTROLLER_AXIS_TRIGGERLEFT));
    st.right_trigger = trigger_axis(axis(SDL_CONTROLLER_AXIS_TRIGGERRIGHT));
    if (st.has_imu) {
      float a[3] = {0, 0, 0}, g[3] = {0, 0, 0};
      if (SDL_GameControllerGetSensorData(pad.gc, pad.accel, a, 3) == 0 &&
          SDL_GameControllerGetSensorData(pad.gc, pad.gyro, g, 3) == 0) {
        st.accel_mps2 = sdl_sensor_to_pad_frame(a);
        st.gyro_radps = sdl_sensor_to_pad_frame(g);
      } else {
        ++counters.sensor_failures;
      }
    }
    st.stamp_ns = wall_ns;
  }
};

SdlGamepads::SdlGamepads(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SdlGamepads::~SdlGamepads() = default;

Expected<std::unique_ptr<SdlGamepads>> SdlGamepads::open(const SdlOptions& options) {
  if (g_instance_alive.exchange(true))
    return fail("SdlGamepads: one instance per process (SDL is global)");
  // Headless: only the game-controller subsystem (joystick + events), never video. mimic's
  // runtime owns SIGINT/SIGTERM, so SDL must not install handlers. Background events: a
  // gateway has no window and never has focus.
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  SDL_SetHint(SDL_HINT_JOYSTICK_HIDAPI_COMBINE_JOY_CONS, options.joycons_combined ? "1" : "0");
  SDL_SetHint(SDL_HINT_JOYSTICK_HIDAPI_VERTICAL_JOY_CONS, options.joycons_vertical ? "1" : "0");
  SDL_SetHint(SDL_HINT_GAMECONTROLLER_USE_BUTTON_LABELS, options.button_labels ? "1" : "0");
  if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER) != 0) {
    g_instance_alive.store(false);
    return fail(std::string("SDL_Init(SDL_INIT_GAMECONTROLLER): ") + SDL_GetError());
  }
  auto impl = std::make_unique<Impl>();  // from here on, ~Impl undoes the initialisation
  impl->opt = options;
  if (!options.mappings_file.empty()) {
    if (!std::ifstream(options.mappings_file))
      return fail("cannot read '" + options.mappings_file + "'");
    const int n = SDL_GameControllerAddMappingsFromFile(options.mappings_file.c_str());
    if (n < 0) return fail("'" + options.mappings_file + "': " + SDL_GetError());
    log().info("{} game-controller mappings from {}", n, options.mappings_file);
  }
  SDL_version v;
  SDL_GetVersion(&v);
  log().info("SDL {}.{}.{}: game-controller subsystem up (headless)", v.major, v.minor, v.patch);
  return std::unique_ptr<SdlGamepads>(new SdlGamepads(std::move(impl)));
}

void SdlGamepads::poll(int64_t wall_ns, std::vector<PadState>& removed) {
  auto& m = *impl_;
  for (auto& p : m.pads) p.tapped = 0;
  bool rescan = m.first_poll;
  m.first_poll = false;
  SDL_Event e;
  while (SDL_PollEvent(&e) != 0) {
    switch (e.type) {
      case SDL_CONTROLLERDEVICEADDED:
      case SDL_JOYDEVICEADDED: rescan = true; break;
      case SDL_CONTROLLERDEVICEREMOVED:
      case SDL_JOYDEVICEREMOVED: {
        const SDL_JoystickID id =
            e.type == SDL_JOYDEVICEREMOVED ? e.jdevice.which : e.cdevice.which;
        m.unmapped.erase(id);
        const size_t i = m.find(id);
        if (i != SIZE_MAX) m.remove(i, removed, wall_ns);
        break;
      }
      case SDL_CONTROLLERBUTTONDOWN: {
        const size_t i = m.find(e.cbutton.which);
        const auto bit = button_bit(e.cbutton.button);
        if (i != SIZE_MAX && bit) m.pads[i].tapped |= 1u << *bit;
        break;
      }
      default: break;
    }
  }
  // A pad can vanish without its event having been seen yet.
  for (size_t i = m.pads.size(); i-- > 0;) {
    if (SDL_GameControllerGetAttached(m.pads[i].gc) == SDL_FALSE) m.remove(i, removed, wall_ns);
  }
  if (rescan) m.scan();
  for (size_t i = 0; i < m.pads.size(); ++i) m.read(m.pads[i], m.states[i], wall_ns);
}

const std::vector<PadState>& SdlGamepads::pads() const { return impl_->states; }
const SdlCounters& SdlGamepads::counters() const { return impl_->counters; }
const std::string& SdlGamepads::last_unmapped() const { return impl_->last_unmapped; }

}  // namespace mimic::gamepad_gateway

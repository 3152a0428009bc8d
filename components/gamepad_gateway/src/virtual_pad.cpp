// DEVICE SIMULATOR (see virtual_pad.hpp): an SDL virtual joystick for tests and demos.
#include "mimic/gamepad_gateway/virtual_pad.hpp"

#include <SDL2/SDL.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace mimic::gamepad_gateway {
namespace {

constexpr uint16_t kNintendo = 0x057e;

void usb_ids(PadKind k, uint16_t& vendor, uint16_t& product) {
  vendor = kNintendo;
  switch (k) {
    case PadKind::pro: product = 0x2009; return;
    case PadKind::joycon_left: product = 0x2006; return;
    case PadKind::joycon_right: product = 0x2007; return;
    case PadKind::joycon_pair: product = 0x2008; return;
    case PadKind::generic: break;
  }
  vendor = 0;
  product = 0;
}

SDL_Joystick* as_joystick(void* p) { return static_cast<SDL_Joystick*>(p); }

}  // namespace

Expected<VirtualPad> VirtualPad::attach(PadKind kind, const std::string& name) {
  if (SDL_WasInit(SDL_INIT_JOYSTICK) == 0)
    return fail("VirtualPad: SDL's joystick subsystem is not initialised");
  SDL_VirtualJoystickDesc d;
  SDL_zero(d);
  d.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
  d.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;  // SDL builds the game-controller mapping itself
  d.naxes = SDL_CONTROLLER_AXIS_MAX;
  d.nbuttons = SDL_CONTROLLER_BUTTON_MAX;
  usb_ids(kind, d.vendor_id, d.product_id);
  d.name = name.c_str();
  const int index = SDL_JoystickAttachVirtualEx(&d);
  if (index < 0) return fail(std::string("SDL_JoystickAttachVirtualEx: ") + SDL_GetError());
  SDL_Joystick* j = SDL_JoystickOpen(index);
  if (j == nullptr) {
    SDL_JoystickDetachVirtual(index);
    return fail(std::string("SDL_JoystickOpen(virtual): ") + SDL_GetError());
  }
  VirtualPad v;
  v.joystick_ = j;
  v.instance_id_ = static_cast<uint32_t>(SDL_JoystickInstanceID(j));
  return v;
}

VirtualPad::VirtualPad(VirtualPad&& o) noexcept
    : joystick_(std::exchange(o.joystick_, nullptr)), instance_id_(o.instance_id_) {}

VirtualPad& VirtualPad::operator=(VirtualPad&& o) noexcept {
  if (this != &o) {
    detach();
    joystick_ = std::exchange(o.joystick_, nullptr);
    instance_id_ = o.instance_id_;
  }
  return *this;
}

VirtualPad::~VirtualPad() { detach(); }

bool VirtualPad::set_button(uint32_t bit, bool down) {
  const auto b = sdl_button_for_bit(bit);
  return joystick_ != nullptr && b &&
         SDL_JoystickSetVirtualButton(as_joystick(joystick_), *b, down ? 1 : 0) == 0;
}

bool VirtualPad::set_axis(PadAxis axis, int16_t raw) {
  if (joystick_ == nullptr) return false;
  int v = raw;
  if (axis == PadAxis::left_trigger || axis == PadAxis::right_trigger) {
    // SDL maps the virtual joystick's full axis range onto the trigger's 0..32767.
    v = std::clamp(static_cast<int>(std::lround(raw * 65535.0 / 32767.0)) - 32768, -32768, 32767);
  }
  return SDL_JoystickSetVirtualAxis(as_joystick(joystick_), static_cast<int>(axis),
                                    static_cast<Sint16>(v)) == 0;
}

void VirtualPad::detach() {
  if (joystick_ == nullptr) return;
  // The device index moves as devices come and go: find ours by instance id.
  const auto id = static_cast<SDL_JoystickID>(instance_id_);
  for (int i = 0; i < SDL_NumJoysticks(); ++i) {
    if (SDL_JoystickGetDeviceInstanceID(i) == id) {
      SDL_JoystickDetachVirtual(i);
      break;
    }
  }
  SDL_JoystickClose(as_joystick(joystick_));
  joystick_ = nullptr;
}

}  // namespace mimic::gamepad_gateway

#pragma once
// The viewer's window (SDL2): one streaming texture with the last good frame, stretched over the
// window (full screen on a chosen display, as a headset's extended display), and an optional
// overlay texture (text drawn with OpenCV) in the top-left corner.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

struct SDL_Window;
struct SDL_Renderer;
struct SDL_Texture;

namespace mimic::viewer {

struct DisplayOptions {
  bool fullscreen = false;
  int display_index = 0;
  int width = 0, height = 0;      // window size when not full screen (0 = the first frame's size)
  int x = -1, y = -1;             // window position on the display (-1 = centred)
  std::string renderer = "auto";  // auto | software
  bool vsync = false;
  std::string title = "mimic viewer";
};

enum class UiEvent { none, quit, toggle_overlay, toggle_fullscreen };

class Display {
 public:
  static Expected<std::unique_ptr<Display>> open(const DisplayOptions& o);
  ~Display();
  Display(const Display&) = delete;
  Display& operator=(const Display&) = delete;

  // Handles pending window events; returns the first user request, if any.
  UiEvent poll();
  // Uploads an RGB frame (width*3 bytes per row) as the picture.
  void set_frame(const uint8_t* rgb, int width, int height);
  // Overlay lines (empty = no overlay); `alert` draws them in red (stream stale).
  void set_overlay(const std::vector<std::string>& lines, bool alert);
  void present();
  void toggle_fullscreen();
  std::string describe() const;
  int num_displays() const;

 private:
  Display() = default;
  DisplayOptions o_;
  SDL_Window* window_ = nullptr;
  SDL_Renderer* renderer_ = nullptr;
  SDL_Texture* frame_ = nullptr;
  SDL_Texture* overlay_ = nullptr;
  int frame_w_ = 0, frame_h_ = 0, overlay_w_ = 0, overlay_h_ = 0;
  bool sized_ = false;
  bool fullscreen_ = false;
};

}  // namespace mimic::viewer

#include "display.hpp"

#include <SDL2/SDL.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdlib>

namespace mimic::viewer {

Expected<std::unique_ptr<Display>> Display::open(const DisplayOptions& o) {
  // mimic's runtime owns SIGINT/SIGTERM (a watcher thread); SDL must not install handlers.
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  SDL_SetHint(SDL_HINT_VIDEO_ALLOW_SCREENSAVER, "0");
  if (o.renderer == "software") SDL_SetHint(SDL_HINT_RENDER_DRIVER, "software");
  if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0) {
    return fail(std::string("cannot open a display (SDL video: ") + SDL_GetError() +
                "); is DISPLAY set? "
                "display.mode=headless measures without a window");
  }
  // Without a display SDL falls back to drivers that show nothing: that is not a window.
  const std::string driver =
      SDL_GetCurrentVideoDriver() != nullptr ? SDL_GetCurrentVideoDriver() : "";
  const char* asked = std::getenv("SDL_VIDEODRIVER");
  if ((driver == "offscreen" || driver == "dummy" || driver == "evdev") &&
      (asked == nullptr || driver != asked)) {
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    return fail("cannot open a display: SDL found none (only its '" + driver +
                "' driver; is DISPLAY set?); display.mode=headless measures without a window");
  }
  std::unique_ptr<Display> d(new Display());
  d->o_ = o;
  const int n = SDL_GetNumVideoDisplays();
  if (o.display_index < 0 || o.display_index >= n) {
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    return fail("display.index " + std::to_string(o.display_index) +
                " does not exist: " + std::to_string(n) + " display(s) found");
  }
  SDL_Rect b{0, 0, 1280, 720};
  SDL_GetDisplayBounds(o.display_index, &b);
  Uint32 flags = SDL_WINDOW_SHOWN;
  int x = 0, y = 0, w = 0, h = 0;
  if (o.fullscreen) {
    // Full screen on the chosen display, at its own resolution (the headset's extended display).
    flags |= SDL_WINDOW_BORDERLESS | SDL_WINDOW_FULLSCREEN_DESKTOP;
    x = b.x;
    y = b.y;
    w = b.w;
    h = b.h;
    d->fullscreen_ = true;
    d->sized_ = true;
  } else {
    w = o.width > 0 ? o.width : 1280;
    h = o.height > 0 ? o.height : 720;
    d->sized_ = o.width > 0 && o.height > 0;
    x = o.x >= 0 ? b.x + o.x : static_cast<int>(SDL_WINDOWPOS_CENTERED_DISPLAY(o.display_index));
    y = o.y >= 0 ? b.y + o.y : static_cast<int>(SDL_WINDOWPOS_CENTERED_DISPLAY(o.display_index));
  }
  d->window_ = SDL_CreateWindow(o.title.c_str(), x, y, w, h, flags);
  if (d->window_ == nullptr) {
    const std::string e = SDL_GetError();
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    return fail("cannot create the viewer window: " + e);
  }
  Uint32 rflags = o.vsync ? SDL_RENDERER_PRESENTVSYNC : 0;
  if (o.renderer == "software") rflags |= SDL_RENDERER_SOFTWARE;
  d->renderer_ = SDL_CreateRenderer(d->window_, -1, rflags);
  if (d->renderer_ == nullptr)
    d->renderer_ = SDL_CreateRenderer(d->window_, -1, SDL_RENDERER_SOFTWARE);
  if (d->renderer_ == nullptr) {
    const std::string e = SDL_GetError();
    SDL_DestroyWindow(d->window_);
    d->window_ = nullptr;
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    return fail("cannot create a renderer: " + e);
  }
  SDL_SetRenderDrawColor(d->renderer_, 0, 0, 0, 255);
  SDL_RenderClear(d->renderer_);
  SDL_RenderPresent(d->renderer_);
  return d;
}

Display::~Display() {
  if (overlay_ != nullptr) SDL_DestroyTexture(overlay_);
  if (frame_ != nullptr) SDL_DestroyTexture(frame_);
  if (renderer_ != nullptr) SDL_DestroyRenderer(renderer_);
  if (window_ != nullptr) SDL_DestroyWindow(window_);
  SDL_QuitSubSystem(SDL_INIT_VIDEO);
}

int Display::num_displays() const { return SDL_GetNumVideoDisplays(); }

std::string Display::describe() const {
  SDL_RendererInfo ri{};
  SDL_GetRendererInfo(renderer_, &ri);
  int w = 0, h = 0, x = 0, y = 0;
  SDL_GetWindowSize(window_, &w, &h);
  SDL_GetWindowPosition(window_, &x, &y);
  return std::string(SDL_GetCurrentVideoDriver()) + " window " + std::to_string(w) + "x" +
         std::to_string(h) + " at " + std::to_string(x) + "," + std::to_string(y) + " on display " +
         std::to_string(o_.display_index) + " of " + std::to_string(num_displays()) +
         (fullscreen_ ? ", full screen" : "") + ", renderer " +
         (ri.name != nullptr ? ri.name : "?");
}

UiEvent Display::poll() {
  SDL_Event e;
  UiEvent out = UiEvent::none;
  while (SDL_PollEvent(&e) != 0) {
    if (out != UiEvent::none) continue;
    if (e.type == SDL_QUIT) {
      out = UiEvent::quit;
    } else if (e.type == SDL_KEYDOWN && e.key.repeat == 0) {
      switch (e.key.keysym.sym) {
        case SDLK_ESCAPE:
        case SDLK_q: out = UiEvent::quit; break;
        case SDLK_o:
        case SDLK_F1: out = UiEvent::toggle_overlay; break;
        case SDLK_f:
        case SDLK_F11: out = UiEvent::toggle_fullscreen; break;
        default: break;
      }
    }
  }
  return out;
}

void Display::toggle_fullscreen() {
  fullscreen_ = !fullscreen_;
  SDL_SetWindowFullscreen(window_, fullscreen_ ? SDL_WINDOW_FULLSCREEN_DESKTOP : 0);
}

void Display::set_frame(const uint8_t* rgb, int width, int height) {
  if (frame_ == nullptr || width != frame_w_ || height != frame_h_) {
    if (frame_ != nullptr) SDL_DestroyTexture(frame_);
    frame_ = SDL_CreateTexture(renderer_, SDL_PIXELFORMAT_RGB24, SDL_TEXTUREACCESS_STREAMING, width,
                               height);
    frame_w_ = width;
    frame_h_ = height;
    if (!sized_) {  // a window of the frame's own size: one image pixel per screen pixel
      SDL_SetWindowSize(window_, width, height);
      if (o_.x < 0 || o_.y < 0) {
        SDL_SetWindowPosition(window_,
                              static_cast<int>(SDL_WINDOWPOS_CENTERED_DISPLAY(o_.display_index)),
                              static_cast<int>(SDL_WINDOWPOS_CENTERED_DISPLAY(o_.display_index)));
      }
      sized_ = true;
    }
  }
  if (frame_ != nullptr) SDL_UpdateTexture(frame_, nullptr, rgb, width * 3);
}

void Display::set_overlay(const std::vector<std::string>& lines, bool alert) {
  if (overlay_ != nullptr) {
    SDL_DestroyTexture(overlay_);
    overlay_ = nullptr;
  }
  if (lines.empty()) return;
  const double scale = 0.6;
  const int thick = 1, line_h = 22;
  int w = 0;
  for (const auto& l : lines) {
    int base = 0;
    w = std::max(w, cv::getTextSize(l, cv::FONT_HERSHEY_SIMPLEX, scale, thick, &base).width);
  }
  w += 16;
  const int h = static_cast<int>(lines.size()) * line_h + 10;
  cv::Mat m(h, w, CV_8UC4, cv::Scalar(0, 0, 0, 170));  // R, G, B, A
  const cv::Scalar color = alert ? cv::Scalar(255, 70, 70, 255) : cv::Scalar(255, 255, 255, 255);
  for (size_t i = 0; i < lines.size(); ++i) {
    cv::putText(m, lines[i], cv::Point(8, 22 + static_cast<int>(i) * line_h),
                cv::FONT_HERSHEY_SIMPLEX, scale, color, thick, cv::LINE_AA);
  }
  overlay_ = SDL_CreateTexture(renderer_, SDL_PIXELFORMAT_RGBA32, SDL_TEXTUREACCESS_STATIC, w, h);
  if (overlay_ == nullptr) return;
  SDL_SetTextureBlendMode(overlay_, SDL_BLENDMODE_BLEND);
  SDL_UpdateTexture(overlay_, nullptr, m.data, static_cast<int>(m.step));
  overlay_w_ = w;
  overlay_h_ = h;
}

void Display::present() {
  SDL_SetRenderDrawColor(renderer_, 0, 0, 0, 255);
  SDL_RenderClear(renderer_);
  if (frame_ != nullptr) SDL_RenderCopy(renderer_, frame_, nullptr, nullptr);
  if (overlay_ != nullptr) {
    SDL_Rect r{8, 8, overlay_w_, overlay_h_};
    SDL_RenderCopy(renderer_, overlay_, nullptr, &r);
  }
  SDL_RenderPresent(renderer_);
}

}  // namespace mimic::viewer

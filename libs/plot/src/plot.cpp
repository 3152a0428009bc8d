#include "mimic/plot/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mimic/core/png.hpp"

namespace mimic::plot {
namespace {

constexpr int kShift = 4;  // sub-pixel bits for anti-aliased lines
constexpr double kSub = 1 << kShift;
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar bgr(Color c) { return {double(c.b), double(c.g), double(c.r)}; }

cv::Point sub(double x, double y) {
  return {static_cast<int>(std::lround(x * kSub)), static_cast<int>(std::lround(y * kSub))};
}

std::string tick_label(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return b;
}

// Draws a polyline piece by piece with a dash pattern (on, off in px; off = 0: solid).
void draw_path(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& col,
               int thickness, double on, double off) {
  if (pts.size() == 1) {
    cv::circle(img, sub(pts[0].x, pts[0].y), static_cast<int>(thickness * kSub), col, cv::FILLED,
               cv::LINE_AA, kShift);
    return;
  }
  double phase = 0.0;  // distance into the current on+off period
  for (size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d a = pts[i - 1], b = pts[i];
    if (off <= 0.0) {
      cv::line(img, sub(a.x, a.y), sub(b.x, b.y), col, thickness, cv::LINE_AA, kShift);
      continue;
    }
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double pos = 0.0;
    while (pos < len) {
      const bool drawing = phase < on;
      const double left = drawing ? on - phase : on + off - phase;
      const double step = std::min(left, len - pos);
      if (drawing) {
        const cv::Point2d p0 = a + (b - a) * (pos / len), p1 = a + (b - a) * ((pos + step) / len);
        cv::line(img, sub(p0.x, p0.y), sub(p1.x, p1.y), col, thickness, cv::LINE_AA, kShift);
      }
      pos += step;
      phase += step;
      if (phase >= on + off) phase -= on + off;
    }
  }
}

std::pair<double, double> dash_of(LineStyle s, int thickness) {
  switch (s) {
    case LineStyle::dashed: return {10.0, 6.0};
    case LineStyle::dotted: return {1.0, 3.0 + thickness};
    default: return {1.0, 0.0};
  }
}

void put_text_centered(cv::Mat& img, const std::string& text, cv::Point centre, double scale,
                       int thickness) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, kFont, scale, thickness, &base);
  cv::putText(img, text, {centre.x - sz.width / 2, centre.y + sz.height / 2}, kFont, scale, kBlack,
              thickness, cv::LINE_AA);
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo) || target < 1) return out;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * mag;
  const double k0 = std::ceil(lo / step - 1e-9);
  for (int i = 0; i < 1000; ++i) {
    const double v = (k0 + i) * step;
    if (v > hi + step * 1e-9) break;
    out.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return out;
}

Color Plot::palette(size_t i) {
  static const Color k[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                            {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                            {188, 189, 34},  {23, 190, 207}};
  return k[i % (sizeof k / sizeof k[0])];
}

Plot::Plot(int width_px, int height_px) : width_(width_px), height_(height_px) {}

Plot& Plot::set_title(std::string t) {
  title_ = std::move(t);
  return *this;
}
Plot& Plot::set_x_label(std::string l) {
  x_label_ = std::move(l);
  return *this;
}
Plot& Plot::set_y_label(std::string l) {
  y_label_ = std::move(l);
  return *this;
}
Plot& Plot::set_x_range(double lo, double hi) {
  x_range_ = {lo, hi};
  return *this;
}
Plot& Plot::set_y_range(double lo, double hi) {
  y_range_ = {lo, hi};
  return *this;
}
Plot& Plot::set_legend(bool show) {
  legend_ = show;
  return *this;
}

Plot& Plot::add_series(std::string name, std::span<const double> xs, std::span<const double> ys,
                       SeriesStyle style) {
  Series s;
  s.name = std::move(name);
  s.size_mismatch = xs.size() != ys.size();
  s.xs.assign(xs.begin(), xs.end());
  s.ys.assign(ys.begin(), ys.end());
  s.color = style.color ? *style.color : palette(next_color_++);
  s.style = style;
  series_.push_back(std::move(s));
  return *this;
}

Plot& Plot::add_hline(double y, std::string name, SeriesStyle style) {
  lines_.push_back({true, y, std::move(name), style, style.color.value_or(Color{110, 110, 110})});
  return *this;
}

Plot& Plot::add_vline(double x, std::string label, SeriesStyle style) {
  lines_.push_back({false, x, std::move(label), style, style.color.value_or(Color{170, 170, 170})});
  return *this;
}

Expected<Raster> Plot::render() const {
  if (width_ < 200 || height_ < 150 || width_ > 20000 || height_ > 20000)
    return fail("plot size " + std::to_string(width_) + " x " + std::to_string(height_) +
                " px is outside 200 x 150 .. 20000 x 20000");
  for (const auto& s : series_)
    if (s.size_mismatch)
      return fail("plot series '" + s.name + "': " + std::to_string(s.xs.size()) +
                  " x values but " + std::to_string(s.ys.size()) + " y values");

  // Data ranges.
  constexpr double inf = std::numeric_limits<double>::infinity();
  double x0 = inf, x1 = -inf, y0 = inf, y1 = -inf;
  for (const auto& s : series_)
    for (size_t i = 0; i < s.xs.size(); ++i)
      if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i])) {
        x0 = std::min(x0, s.xs[i]);
        x1 = std::max(x1, s.xs[i]);
        y0 = std::min(y0, s.ys[i]);
        y1 = std::max(y1, s.ys[i]);
      }
  const bool have_data = x0 <= x1;
  if (!have_data && !(x_range_ && y_range_)) return fail("plot has no finite data to draw");
  for (const auto& l : lines_) {
    if (!std::isfinite(l.value)) continue;
    if (l.horizontal) {
      y0 = std::min(y0, l.value);
      y1 = std::max(y1, l.value);
    }
  }
  if (y_range_) {
    std::tie(y0, y1) = *y_range_;
  } else {
    if (!(y1 > y0)) {
      const double c = std::isfinite(y0) ? y0 : 0.0;
      y0 = c - 1.0;
      y1 = c + 1.0;
    }
    const double pad = 0.05 * (y1 - y0);
    y0 -= pad;
    y1 += pad;
  }
  if (x_range_) {
    std::tie(x0, x1) = *x_range_;
  } else if (!(x1 > x0)) {
    const double c = std::isfinite(x0) ? x0 : 0.0;
    x0 = c - 1.0;
    x1 = c + 1.0;
  }
  if (!(x1 > x0) || !(y1 > y0) || !std::isfinite(x0 + x1 + y0 + y1))
    return fail("plot range is empty or not finite");

  cv::Mat img(height_, width_, CV_8UC3, kWhite);
  const int left = 78, right = 18, top = title_.empty() ? 18 : 40,
            bottom = x_label_.empty() ? 40 : 58;
  const cv::Rect area(left, top, width_ - left - right, height_ - top - bottom);
  const auto px = [&](double x) { return area.x + (x - x0) / (x1 - x0) * area.width; };
  const auto py = [&](double y) { return area.y + (1.0 - (y - y0) / (y1 - y0)) * area.height; };

  // Grid, ticks and tick labels.
  const auto xt = nice_ticks(x0, x1, std::max(2, area.width / 110));
  const auto yt = nice_ticks(y0, y1, std::max(2, area.height / 60));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : (x1 - x0);
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : (y1 - y0);
  for (const double v : xt) {
    const int x = static_cast<int>(std::lround(px(v)));
    cv::line(img, {x, area.y}, {x, area.y + area.height}, kGrid, 1);
    cv::line(img, {x, area.y + area.height}, {x, area.y + area.height + 5}, kBlack, 1);
    put_text_centered(img, tick_label(v, xstep), {x, area.y + area.height + 16}, 0.45, 1);
  }
  for (const double v : yt) {
    const int y = static_cast<int>(std::lround(py(v)));
    cv::line(img, {area.x, y}, {area.x + area.width, y}, kGrid, 1);
    cv::line(img, {area.x - 5, y}, {area.x, y}, kBlack, 1);
    const std::string t = tick_label(v, ystep);
    int base = 0;
    const cv::Size sz = cv::getTextSize(t, kFont, 0.45, 1, &base);
    cv::putText(img, t, {area.x - 8 - sz.width, y + sz.height / 2}, kFont, 0.45, kBlack, 1,
                cv::LINE_AA);
  }

  // Reference lines and series, clipped to the plot area (drawn into its ROI).
  cv::Mat roi = img(area);
  const auto local = [&](double x, double y) {
    return cv::Point2d(px(x) - area.x, py(y) - area.y);
  };
  for (const auto& l : lines_) {
    if (!std::isfinite(l.value)) continue;
    const auto [on, off] = dash_of(l.style.line, l.style.thickness);
    std::vector<cv::Point2d> pts;
    if (l.horizontal)
      pts = {local(x0, l.value), local(x1, l.value)};
    else
      pts = {local(l.value, y0), local(l.value, y1)};
    draw_path(roi, pts, bgr(l.color), std::max(1, l.style.thickness), on, off);
    if (!l.horizontal && !l.name.empty()) {
      cv::putText(roi, l.name, {static_cast<int>(pts[0].x) + 3, area.height - 5}, kFont, 0.35,
                  cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
    }
  }
  for (const auto& s : series_) {
    const cv::Scalar col = bgr(s.color);
    const int th = std::max(1, s.style.thickness);
    std::vector<cv::Point2d> run;
    const auto flush = [&] {
      if (s.style.line == LineStyle::markers) {
        for (const auto& p : run)
          cv::circle(roi, sub(p.x, p.y), static_cast<int>((th + 1) * kSub), col, cv::FILLED,
                     cv::LINE_AA, kShift);
      } else if (!run.empty()) {
        const auto [on, off] = dash_of(s.style.line, th);
        draw_path(roi, run, col, th, on, off);
      }
      run.clear();
    };
    for (size_t i = 0; i < s.xs.size(); ++i) {
      if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i]))
        run.push_back(local(s.xs[i], s.ys[i]));
      else
        flush();
    }
    flush();
  }
  cv::rectangle(img, area, kBlack, 1);

  // Title, axis labels (the y label rotated).
  if (!title_.empty()) put_text_centered(img, title_, {width_ / 2, 20}, 0.6, 1);
  if (!x_label_.empty())
    put_text_centered(img, x_label_, {area.x + area.width / 2, height_ - 16}, 0.5, 1);
  if (!y_label_.empty()) {
    int base = 0;
    const cv::Size sz = cv::getTextSize(y_label_, kFont, 0.5, 1, &base);
    cv::Mat label(sz.height + base + 4, sz.width + 4, CV_8UC3, kWhite);
    cv::putText(label, y_label_, {2, sz.height + 2}, kFont, 0.5, kBlack, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x = 4;
    const int y =
        std::clamp(area.y + area.height / 2 - rotated.rows / 2, 0, height_ - rotated.rows);
    if (rotated.rows <= height_ && x + rotated.cols <= width_)
      rotated.copyTo(img(cv::Rect(x, y, rotated.cols, rotated.rows)));
  }

  // Legend (top right inside the plot area).
  if (legend_) {
    struct Entry {
      std::string name;
      Color color;
      SeriesStyle style;
    };
    std::vector<Entry> entries;
    for (const auto& s : series_)
      if (!s.name.empty()) entries.push_back({s.name, s.color, s.style});
    for (const auto& l : lines_)
      if (l.horizontal && !l.name.empty() &&
          std::none_of(entries.begin(), entries.end(),
                       [&](const Entry& e) { return e.name == l.name; }))
        entries.push_back({l.name, l.color, l.style});
    if (!entries.empty()) {
      int wmax = 0, base = 0;
      for (const auto& e : entries)
        wmax = std::max(wmax, cv::getTextSize(e.name, kFont, 0.45, 1, &base).width);
      const int row = 18, w = wmax + 46, h = row * static_cast<int>(entries.size()) + 8;
      const cv::Rect box(area.x + area.width - w - 8, area.y + 8, w, h);
      if (box.x > area.x && box.y + box.height < area.y + area.height) {
        cv::rectangle(img, box, kWhite, cv::FILLED);
        cv::rectangle(img, box, cv::Scalar(160, 160, 160), 1);
        for (size_t i = 0; i < entries.size(); ++i) {
          const int y = box.y + 4 + row * static_cast<int>(i) + row / 2;
          const auto& e = entries[i];
          if (e.style.line == LineStyle::markers) {
            cv::circle(img, {box.x + 18, y}, 3, bgr(e.color), cv::FILLED, cv::LINE_AA);
          } else {
            const auto [on, off] = dash_of(e.style.line, e.style.thickness);
            draw_path(img, {{double(box.x + 6), double(y)}, {double(box.x + 32), double(y)}},
                      bgr(e.color), std::max(1, e.style.thickness), on, off);
          }
          cv::putText(img, e.name, {box.x + 38, y + 5}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
        }
      }
    }
  }

  Raster out{width_, height_,
             std::vector<uint8_t>(static_cast<size_t>(width_) * static_cast<size_t>(height_) * 3)};
  cv::Mat rgb(height_, width_, CV_8UC3, out.rgb.data());
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  return out;
}

Expected<std::vector<uint8_t>> Plot::encode_png() const {
  auto r = render();
  if (!r) return fail(r.error().message);
  return encode_png_column({&*r, 1});
}

Expected<void> Plot::write(const std::filesystem::path& path) const {
  auto r = render();
  if (!r) return fail("'" + path.string() + "': " + r.error().message);
  return write_png_column(path, {&*r, 1});
}

namespace {

// The panels one under the other as one RGB image.
Expected<png::Image> stack_column(std::span<const Raster> panels) {
  if (panels.empty()) return fail("no plots to write");
  png::Image all;
  all.channels = 3;
  size_t height = 0;
  for (const auto& p : panels) {
    if (p.width <= 0 || p.height <= 0 ||
        p.rgb.size() != static_cast<size_t>(p.width) * static_cast<size_t>(p.height) * 3)
      return fail("a plot panel of " + std::to_string(p.width) + " x " + std::to_string(p.height) +
                  " px has " + std::to_string(p.rgb.size()) + " bytes");
    all.width = std::max(all.width, p.width);
    height += static_cast<size_t>(p.height);
  }
  all.height = static_cast<int>(height);
  const size_t row = all.stride();
  all.pixels.assign(row * height, 255);  // narrower panels: white on the right
  size_t y = 0;
  for (const auto& p : panels) {
    const size_t prow = static_cast<size_t>(p.width) * 3;
    for (int r = 0; r < p.height; ++r)
      std::copy_n(p.rgb.data() + static_cast<size_t>(r) * prow, prow,
                  all.pixels.data() + (y + static_cast<size_t>(r)) * row);
    y += static_cast<size_t>(p.height);
  }
  return all;
}

}  // namespace

Expected<std::vector<uint8_t>> encode_png_column(std::span<const Raster> panels) {
  auto all = stack_column(panels);
  if (!all) return fail(all.error().message);
  return png::encode(all->view());
}

Expected<void> write_png_column(const std::filesystem::path& path, std::span<const Raster> panels) {
  auto all = stack_column(panels);
  if (!all) return fail("'" + path.string() + "': " + all.error().message);
  return png::write_file(path, all->view());
}

}  // namespace mimic::plot

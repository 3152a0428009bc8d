#pragma once
// A small line-plot writer (PNG) on OpenCV imgproc drawing + libpng (mimic/core/png.hpp): line
// series, axes with "nice" ticks, axis labels, title, legend, horizontal / vertical reference
// lines.
//
//   mimic::plot::Plot plot(1000, 450);
//   plot.set_title("RShoulderPitch").set_x_label("time [s]").set_y_label("angle [deg]");
//   plot.add_series("robot", t, robot).add_series("model", t, model);
//   plot.add_hline(119.5, "upper limit", {.line = LineStyle::dashed});
//   if (auto ok = plot.write("out.png"); !ok) ...;
//
// Non-finite points are skipped (the line breaks there). Ranges are automatic (data, reference
// lines, 5 % margin) unless set. OpenCV stays out of this header.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::plot {

struct Color {
  uint8_t r = 0, g = 0, b = 0;
};

enum class LineStyle { solid, dashed, dotted, markers };

struct SeriesStyle {
  std::optional<Color> color;  // default: the next colour of the palette
  LineStyle line = LineStyle::solid;
  int thickness = 2;  // px
};

// RGB pixels, rows top to bottom, width * height * 3 bytes.
struct Raster {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

class Plot {
 public:
  explicit Plot(int width_px = 1000, int height_px = 450);

  Plot& set_title(std::string title);
  Plot& set_x_label(std::string label);
  Plot& set_y_label(std::string label);
  Plot& set_x_range(double lo, double hi);
  Plot& set_y_range(double lo, double hi);
  Plot& set_legend(bool show);

  // xs and ys must have the same size (else write() fails naming the series).
  Plot& add_series(std::string name, std::span<const double> xs, std::span<const double> ys,
                   SeriesStyle style = {});
  // Reference lines across the plot; an empty name keeps them out of the legend.
  Plot& add_hline(double y, std::string name = {}, SeriesStyle style = {});
  Plot& add_vline(double x, std::string label = {}, SeriesStyle style = {});

  int width() const { return width_; }
  int height() const { return height_; }
  size_t series_count() const { return series_.size(); }

  // PNG bytes / a PNG file (parent directory must exist). Errors: a bad series, a size below
  // 200 x 150 px, no finite data to plot, an encode / write failure.
  Expected<std::vector<uint8_t>> encode_png() const;
  Expected<void> write(const std::filesystem::path& path) const;
  // The drawn plot as RGB pixels (same errors).
  Expected<Raster> render() const;

  static Color palette(size_t i);

 private:
  struct Series {
    std::string name;
    std::vector<double> xs, ys;
    SeriesStyle style;
    Color color;
    bool size_mismatch = false;
  };
  struct RefLine {
    bool horizontal = true;
    double value = 0.0;
    std::string name;
    SeriesStyle style;
    Color color;
  };
  int width_, height_;
  std::string title_, x_label_, y_label_;
  std::optional<std::pair<double, double>> x_range_, y_range_;
  bool legend_ = true;
  std::vector<Series> series_;
  std::vector<RefLine> lines_;
  size_t next_color_ = 0;
};

// Rendered plots one under the other in one PNG (panels narrower than the widest are padded
// white on the right), e.g. one panel per joint.
Expected<std::vector<uint8_t>> encode_png_column(std::span<const Raster> panels);
Expected<void> write_png_column(const std::filesystem::path& path, std::span<const Raster> panels);

// "Nice" tick positions (steps of 1, 2, 5 x 10^k) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace mimic::plot

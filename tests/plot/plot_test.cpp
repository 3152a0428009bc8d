#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mimic/plot/plot.hpp"

namespace mimic::plot {
namespace {

namespace fs = std::filesystem;

// Pixels of (roughly) one colour in the image.
int count_colour(const cv::Mat& img, Color c, int tol = 30) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const auto p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[2] - c.r) < tol && std::abs(p[1] - c.g) < tol && std::abs(p[0] - c.b) < tol)
        ++n;
    }
  return n;
}

TEST(PlotTest, WritesAPngWithSeriesAxesAndLegend) {
  std::vector<double> t, s, c;
  for (int i = 0; i <= 200; ++i) {
    t.push_back(i * 0.05);
    s.push_back(std::sin(t.back()));
    c.push_back(i == 100 ? NAN : std::cos(t.back()));  // a gap
  }
  Plot sut(800, 400);
  sut.set_title("test plot").set_x_label("time [s]").set_y_label("angle [rad]");
  sut.add_series("sin", t, s, {Color{200, 0, 0}, LineStyle::solid, 2});
  sut.add_series("cos", t, c, {Color{0, 0, 200}, LineStyle::dashed, 2});
  sut.add_hline(1.0, "limit", {Color{0, 160, 0}, LineStyle::dashed, 2});
  sut.add_vline(5.0, "mark");
  const auto path = fs::temp_directory_path() / ("mimic_plot_" + std::to_string(getpid()) + ".png");
  ASSERT_TRUE(sut.write(path));
  const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  fs::remove(path);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 400);
  EXPECT_GT(count_colour(img, {200, 0, 0}), 500);  // the sine curve + legend swatch
  EXPECT_GT(count_colour(img, {0, 0, 200}), 300);  // dashed: fewer pixels
  EXPECT_GT(count_colour(img, {0, 160, 0}), 50);
  EXPECT_GT(count_colour(img, {0, 0, 0}, 60), 2000);  // frame, ticks, text
  const int white = count_colour(img, {255, 255, 255}, 3);
  EXPECT_LT(white, 800 * 400 * 95 / 100);
  EXPECT_GT(white, 800 * 400 / 2);
}

TEST(PlotTest, EncodeReportsBadInput) {
  const std::vector<double> a{1, 2, 3}, b{1, 2};
  Plot bad;
  bad.add_series("x", a, b);
  auto r = bad.encode_png();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("'x': 3 x values but 2 y values"), std::string::npos);
  EXPECT_FALSE(Plot().encode_png());  // nothing to draw
  const std::vector<double> nans{NAN, NAN};
  EXPECT_FALSE(Plot().add_series("n", nans, nans).encode_png());
  EXPECT_FALSE(Plot(50, 50).add_series("s", a, a).encode_png());
  EXPECT_FALSE(Plot().add_series("s", a, a).write("/nonexistent_dir/x.png"));
  // A constant series still gets a range.
  const std::vector<double> k{2, 2, 2};
  auto ok = Plot().add_series("k", a, k).encode_png();
  ASSERT_TRUE(ok);
  const cv::Mat img = cv::imdecode(*ok, cv::IMREAD_COLOR);
  EXPECT_EQ(img.cols, 1000);
  EXPECT_EQ(img.rows, 450);
}

TEST(PlotTest, NiceTicks) {
  EXPECT_EQ(nice_ticks(0.0, 10.0, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(-1.0, 1.0, 4), (std::vector<double>{-1, -0.5, 0, 0.5, 1}));
  const auto t = nice_ticks(0.013, 0.087, 6);
  ASSERT_FALSE(t.empty());
  EXPECT_GE(t.front(), 0.013);
  EXPECT_LE(t.back(), 0.087);
  EXPECT_TRUE(nice_ticks(1.0, 1.0).empty());
  EXPECT_TRUE(nice_ticks(0.0, NAN).empty());
}

}  // namespace
}  // namespace mimic::plot

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/chart.hpp"

using namespace auger::io;
namespace fs = std::filesystem;

namespace {
fs::path out_dir() {
  auto d = fs::temp_directory_path() / ("auger_chart_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
// The charts of this process go when its tests end (the directory name carries the pid).
class RemoveChartDirectory : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(out_dir(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const remove_chart_directory =
    ::testing::AddGlobalTestEnvironment(new RemoveChartDirectory);
// A PNG starts with the 8-byte signature 89 50 4E 47 0D 0A 1A 0A and has an IHDR chunk with width and height.
void expect_png(const fs::path& p, int w, int h) {
  const std::string data = read_file(p);
  ASSERT_GT(data.size(), 1000u) << p;
  EXPECT_EQ(data.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  auto be32 = [&](std::size_t off) {
    return (static_cast<unsigned char>(data[off]) << 24) | (static_cast<unsigned char>(data[off + 1]) << 16) |
           (static_cast<unsigned char>(data[off + 2]) << 8) | static_cast<unsigned char>(data[off + 3]);
  };
  EXPECT_EQ(be32(16), static_cast<unsigned>(w));
  EXPECT_EQ(be32(20), static_cast<unsigned>(h));
}
}  // namespace

TEST(Chart, GnuplotIsInstalled) { EXPECT_TRUE(chart_renderer_available()) << "install gnuplot-nox"; }

TEST(Chart, XYChartWithErrorBarsAndReferenceLine) {
  XYChart c{"mass flow vs speed", "speed (r/min)", "mass flow (kg/s)", {}, {}, false};
  c.series.push_back({"measured", {60, 80, 100}, {0.5, 0.66, 0.805}, {0.01, 0.01, 0.02}, SeriesStyle::ErrorBars});
  c.series.push_back({"model's it", {60, 80, 100}, {0.52, 0.67, 0.8}, {}, SeriesStyle::LinesPoints});
  c.lines.push_back({0.805, "target", true});
  const auto p = out_dir() / "xy.png";
  render_png(c, p, 640, 480);
  expect_png(p, 640, 480);
}

TEST(Chart, BarChartForPareto) {
  BarChart b;
  b.title = "Pareto";
  b.value_label = "|effect|";
  b.categories = {"E", "G", "B", "A"};
  b.values = {0.146, 0.111, 0.1, 0.064};
  b.highlight = {true, true, true, false};
  b.lines.push_back({0.08, "t limit", false});
  const auto p = out_dir() / "bar.png";
  render_png(b, p, 700, 500);
  expect_png(p, 700, 500);
}

TEST(Chart, SurfaceChartWithMarkers) {
  SurfaceChart s;
  s.title = "response surface";
  s.x_label = "A";
  s.y_label = "B";
  s.z_label = "Q";
  for (int i = 0; i <= 20; ++i) s.x.push_back(-1 + 0.1 * i);
  s.y = s.x;
  for (double y : s.y)
    for (double x : s.x) s.z.push_back(1 + 0.3 * x - 0.2 * y + 0.1 * x * x);
  s.markers = {"design points", {-1, 0, 1}, {0, 1, -1}, {}, SeriesStyle::Points};
  const auto p = out_dir() / "surf.png";
  render_png(s, p, 800, 600);
  expect_png(p, 800, 600);
}

TEST(Chart, BadSurfaceGridIsRejected) {
  SurfaceChart s;
  s.x = {0, 1};
  s.y = {0, 1};
  s.z = {1, 2, 3};
  EXPECT_THROW(render_png(s, out_dir() / "bad.png"), auger::Error);
}

// End-to-end `auger dem snapshot`: help, a snapshot of a real tiny periodic run and of frames written with io's
// writer (JSON, PNG size and colours), and the errors: no vtk folder, frame out of range, bad --frame, no display.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "auger/io/vtk_render.hpp"
#include "auger/io/vtk_writer.hpp"
#include "cli_runner.hpp"

using namespace auger::test;
namespace fs = std::filesystem;

namespace {

const std::string cases = std::string(AUGER_SOURCE_DIR) + "/models/cases/";

/// Pixels whose blue (red) channel exceeds red (blue) by 80: the cool (warm) end of the velocity map.
std::pair<int, int> cool_and_warm_pixels(const auger::io::RgbImage& img, double x_fraction) {
  int cool = 0, warm = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < static_cast<int>(x_fraction * img.width); ++x) {
      const auto p = img.at(x, y);
      cool += (p[2] > p[0] + 80) ? 1 : 0;
      warm += (p[0] > p[2] + 80) ? 1 : 0;
    }
  return {cool, warm};
}

/// One frame of two spheres at -0.3 and +0.3 m/s along x, a screw triangle, no static.vtp and no .pvd.
fs::path write_frames(const std::string& name) {
  const fs::path run = scratch_dir(name);
  auger::io::write_points_vtp(run / "vtk" / "particles_00000.vtp", {0.0, 0.0, 0.0, 0.06, 0.0, 0.0},
                              {{"radius", 1, {0.012, 0.012}}, {"velocity", 3, {-0.3, 0, 0, 0.3, 0, 0}}});
  auger::io::write_triangles_vtp(run / "vtk" / "screw_00000.vtp", {0, 0, -0.04, 0.1, 0, -0.04, 0.05, 0.03, -0.04},
                                 {{0, 1, 2}});
  return run;
}

}  // namespace

TEST(DemSnapshotCli, HelpListsTheSubcommandAndItsOptions) {
  const auto g = run_auger("dem --help");
  EXPECT_EQ(g.exit_code, 0);
  EXPECT_NE(g.out.find("snapshot"), std::string::npos) << g.out;
  const auto h = run_auger("dem snapshot --help");
  EXPECT_EQ(h.exit_code, 0);
  for (const char* opt : {"--frame", "--out", "--width", "--height", "--view", "--velocity-limit", "--format", "xvfb"})
    EXPECT_NE(h.out.find(opt), std::string::npos) << opt;
}

TEST(DemSnapshotCli, SnapshotOfATinyPeriodicRun) {
  // A real run: the tiny periodic slice (about 350 spheres, 0.3 s simulated) with a VTK frame every output step.
  const auto dir = scratch_dir("snapshot_run");
  const auto run =
      run_auger("dem run " + cases + "tiny_periodic.toml --format json --out " + dir.string() + " --vtk-every 1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const double axial_velocity = nlohmann::json::parse(run.out)["columns"]["axial_velocity_m_s"].get<double>();
  const auto r = run_auger("dem snapshot " + dir.string() + " --format json --width 640 --height 400 --view side");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto frames = auger::io::list_run_frames(dir);
  EXPECT_EQ(j["frame"].get<std::size_t>(), frames.back().index);  // --frame last by default
  EXPECT_NEAR(j["time_s"].get<double>(), 0.3, 0.051);              // the last output step of a 0.3 s run
  EXPECT_GT(j["particles"].get<int>(), 100);
  EXPECT_GT(j["velocity_limit_m_s"].get<double>(), 0.0);
  ASSERT_TRUE(fs::exists(dir / "snapshot.png"));
  const auto img = auger::io::read_png(dir / "snapshot.png");
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 400);
  // The slice conveys forward (the run's mass-weighted axial velocity > 0): the spheres' colours lean to the warm
  // end of the map, left of the colour bar; with a backward mean they would lean to the cool end.
  ASSERT_GT(axial_velocity, 0.0);
  const auto [cool, warm] = cool_and_warm_pixels(img, 0.8);
  EXPECT_GT(warm, 200);
  EXPECT_GT(warm, 5 * cool);
  // the screw (steel grey: channels within 25 of each other, darker than the white background) is drawn
  int grey = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < static_cast<int>(0.8 * img.width); ++x) {
      const auto p = img.at(x, y);
      const int hi = std::max({p[0], p[1], p[2]}), lo = std::min({p[0], p[1], p[2]});
      grey += (hi - lo < 25 && hi > 30 && hi < 200) ? 1 : 0;
    }
  EXPECT_GT(grey, 5000);
  // an explicit first frame to an explicit file, text output naming it
  const auto first = run_auger("dem snapshot " + dir.string() + " --frame 0 --view top --out " +
                               (dir / "first.png").string());
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.out.find("first.png"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("frame 0"), std::string::npos) << first.out;
  EXPECT_TRUE(fs::exists(dir / "first.png"));
}

TEST(DemSnapshotCli, FramesWrittenByTheWriterWithoutCollection) {
  const auto run = write_frames("snapshot_frames");
  const auto r = run_auger("dem snapshot " + run.string() + " --format json --width 400 --height 300 --view side "
                           "--velocity-limit 0.3 --out " + (run / "p.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["particles"], 2);
  EXPECT_TRUE(j["time_s"].is_null());  // no conveyor.pvd: the time is unknown, not invented
  EXPECT_DOUBLE_EQ(j["velocity_limit_m_s"].get<double>(), 0.3);
  const auto img = auger::io::read_png(run / "p.png");
  const auto [cool, warm] = cool_and_warm_pixels(img, 0.8);
  EXPECT_GT(cool, 50);
  EXPECT_GT(warm, 50);
}

TEST(DemSnapshotCli, ErrorsSayWhatToDo) {
  const auto empty = scratch_dir("snapshot_empty");
  const auto none = run_auger("dem snapshot " + empty.string());
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("auger dem run CASE --out"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("--vtk-every"), std::string::npos) << none.err;

  const auto run = write_frames("snapshot_errors");
  const auto range = run_auger("dem snapshot " + run.string() + " --frame 4");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_NE(range.err.find("frames 0 to 0"), std::string::npos) << range.err;
  const auto word = run_auger("dem snapshot " + run.string() + " --frame first");
  EXPECT_EQ(word.exit_code, 2);
  EXPECT_NE(word.err.find("'last'"), std::string::npos) << word.err;
  // usage errors caught by the option parser (CLI11's own non-zero exit codes)
  const auto missing = run_auger("dem snapshot " + (run / "nope").string());
  EXPECT_NE(missing.exit_code, 0);
  const auto view = run_auger("dem snapshot " + run.string() + " --view front");
  EXPECT_NE(view.exit_code, 0);
  EXPECT_NE(view.err.find("side"), std::string::npos) << view.err;

  // No display and no Xvfb on PATH: file-system/environment error (3) naming the package to install.
  const std::string saved_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  const char* saved_display = std::getenv("DISPLAY");
  const std::string saved_display_value = saved_display ? saved_display : "";
  const auto bare = scratch_dir("snapshot_bare_path");
  ::setenv("PATH", bare.c_str(), 1);
  ::setenv("DISPLAY", ":987", 1);
  const auto nodisplay = run_auger("dem snapshot " + run.string());
  ::setenv("PATH", saved_path.c_str(), 1);
  if (saved_display) ::setenv("DISPLAY", saved_display_value.c_str(), 1); else ::unsetenv("DISPLAY");
  EXPECT_EQ(nodisplay.exit_code, 3) << nodisplay.err;
  EXPECT_NE(nodisplay.err.find("apt-get install xvfb"), std::string::npos) << nodisplay.err;
  EXPECT_FALSE(fs::exists(run / "snapshot.png"));
}

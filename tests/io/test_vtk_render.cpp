// Offscreen rendering: pictures are read back and checked against an independent pinhole projection of the scene,
// the private X server is checked to start without DISPLAY and to stop when the process ends (also when killed).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <thread>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/vtk_render.hpp"
#include "auger/io/vtk_writer.hpp"

using namespace auger::io;
namespace fs = std::filesystem;

namespace {

// ---- child mode: the test executable re-runs itself (fresh process, no inherited X server) --------------------
// AUGER_RENDER_CHILD=exit|kill: start the display, write its name to AUGER_RENDER_CHILD_OUT, then exit normally
// or die by SIGKILL. Runs before main (static initialisation), so gtest never starts in the child.
[[maybe_unused]] const bool child_mode = [] {
  const char* mode = std::getenv("AUGER_RENDER_CHILD");
  if (mode == nullptr) return false;
  int code = 0;
  try {
    const std::string display = ensure_render_display();
    std::ofstream(std::getenv("AUGER_RENDER_CHILD_OUT")) << display << "\n";
  } catch (const std::exception& e) {
    std::ofstream(std::getenv("AUGER_RENDER_CHILD_OUT")) << "ERROR " << e.what() << "\n";
    code = 3;
  }
  if (std::string(mode) == "kill") ::raise(SIGKILL);
  std::exit(code);
}();

bool x_socket_accepts(const std::string& display) {
  if (display.size() < 2 || display[0] != ':') return false;
  const std::string path = "/tmp/.X11-unix/X" + display.substr(1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  const bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

/// Runs this executable in child mode with DISPLAY pointing nowhere; returns what the child wrote.
std::string run_child(const std::string& mode, const std::string& path_env = {}) {
  const fs::path out = fs::temp_directory_path() / ("auger_render_child_" + std::to_string(::getpid()) + "_" + mode);
  fs::remove(out);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("AUGER_RENDER_CHILD", mode.c_str(), 1);
    ::setenv("AUGER_RENDER_CHILD_OUT", out.c_str(), 1);
    ::setenv("DISPLAY", ":987", 1);  // a display nobody serves: the library must start its own
    if (!path_env.empty()) ::setenv("PATH", path_env.c_str(), 1);
    ::execl("/proc/self/exe", "/proc/self/exe", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  fs::remove(out);
  return line;
}

bool eventually_refuses(const std::string& display) {
  for (int i = 0; i < 50; ++i) {  // the watchdog stops the server within a few ms; allow 5 s on a busy machine
    if (!x_socket_accepts(display)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

// ---- an independent pinhole projection (not VTK's): pixel (x from the left, y from the bottom) of point p -----
struct Pixel {
  double x, y;
};
Pixel project(const Camera& c, const Vec3& p, int width, int height) {
  auto sub = [](const Vec3& a, const Vec3& b) { return Vec3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto dot = [](const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  auto cross = [](const Vec3& a, const Vec3& b) {
    return Vec3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  auto unit = [&](const Vec3& a) {
    const double n = std::sqrt(dot(a, a));
    return Vec3{a[0] / n, a[1] / n, a[2] / n};
  };
  const Vec3 w = unit(sub(c.focal_point_m, c.position_m));
  const Vec3 right = unit(cross(w, c.view_up));
  const Vec3 up = cross(right, w);
  const Vec3 q = sub(p, c.position_m);
  const double depth = dot(q, w);
  const double t = std::tan(0.5 * c.view_angle_deg * 3.14159265358979323846 / 180.0);
  const double aspect = static_cast<double>(width) / height;
  const double x_ndc = dot(q, right) / (depth * t * aspect);
  const double y_ndc = dot(q, up) / (depth * t);
  return {0.5 * (x_ndc + 1.0) * width, 0.5 * (y_ndc + 1.0) * height};
}

std::array<int, 3> pixel(const RgbImage& img, const Pixel& p) {
  return img.at(static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y)));
}

// Moreland (2009) cool-to-warm end points and its white point, in 8-bit units.
constexpr std::array<double, 3> kCool{0.230 * 255, 0.299 * 255, 0.754 * 255};
constexpr std::array<double, 3> kWarm{0.706 * 255, 0.016 * 255, 0.150 * 255};

void expect_near_colour(const std::array<int, 3>& got, const std::array<double, 3>& want, double tol,
                        const std::string& what) {
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(got[static_cast<std::size_t>(k)], want[static_cast<std::size_t>(k)], tol)
        << what << ": channel " << k << " is " << got[0] << "," << got[1] << "," << got[2];
}

SnapshotScene synthetic_scene() {
  SnapshotScene s;
  s.width_px = 400;
  s.height_px = 300;
  s.background = {0.1, 0.15, 0.2};
  s.colour_bar = false;  // keeps the picture free of text so that every pixel checked below is geometry
  s.spheres.centres_m = {{-0.3, 0.0, 0.0}, {0.3, 0.0, 0.0}};
  s.spheres.radii_m = {0.1, 0.1};
  s.spheres.scalar = {-2.0, 2.0};  // the ends of the map
  s.spheres.scalar_min = -2.0;
  s.spheres.scalar_max = 2.0;
  s.sphere_resolution = 32;
  MeshSurface tri;  // a green triangle facing the camera, above the spheres
  tri.vertices_m = {{-0.1, 0.15, 0.0}, {0.1, 0.15, 0.0}, {0.0, 0.33, 0.0}};
  tri.triangles = {{0, 1, 2}};
  tri.colour = {0.0, 0.8, 0.0};
  s.meshes.push_back(tri);
  s.camera.position_m = {0.0, 0.0, 2.0};
  s.camera.focal_point_m = {0.0, 0.0, 0.0};
  s.camera.view_up = {0.0, 1.0, 0.0};
  s.camera.view_angle_deg = 30.0;
  return s;
}

}  // namespace

// First in the file: these re-run the executable, so they see a process without an X server of its own.
TEST(VtkRenderDisplay, PrivateXvfbStartsWithoutDisplayAndStopsAtExit) {
  const std::string display = run_child("exit");
  ASSERT_EQ(display.rfind(':', 0), 0u) << "child reported: " << display;
  EXPECT_TRUE(eventually_refuses(display)) << "the private X server " << display << " outlived its process";
}

TEST(VtkRenderDisplay, PrivateXvfbStopsWhenItsProcessIsKilled) {
  const std::string display = run_child("kill");
  ASSERT_EQ(display.rfind(':', 0), 0u) << "child reported: " << display;
  EXPECT_TRUE(eventually_refuses(display)) << "the private X server " << display << " survived SIGKILL of its owner";
}

TEST(VtkRenderDisplay, MissingXvfbSaysWhichPackageToInstall) {
  const fs::path empty = fs::temp_directory_path() / "auger_render_empty_path";
  fs::create_directories(empty);
  const std::string line = run_child("exit", empty.string());
  EXPECT_EQ(line.rfind("ERROR", 0), 0u) << line;
  EXPECT_NE(line.find("apt-get install xvfb"), std::string::npos) << line;
}

TEST(VtkRender, SpheresAndMeshAppearWhereTheyProject) {
  const fs::path dir = fs::temp_directory_path() / ("auger_render_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const SnapshotScene s = synthetic_scene();
  render_png(s, dir / "scene.png");
  // only the finished picture: no temporary left beside it
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1);

  const RgbImage img = read_png(dir / "scene.png");
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(img.height, 300);
  const std::array<double, 3> bg{0.1 * 255, 0.15 * 255, 0.2 * 255};
  // the four corners show the background (±2: 8-bit rounding)
  for (const auto& [x, y] : {std::pair{0, 0}, {399, 0}, {0, 299}, {399, 299}, {5, 5}, {394, 294}})
    expect_near_colour(img.at(x, y), bg, 2.0, "corner " + std::to_string(x) + "," + std::to_string(y));

  // The face of each sphere towards the headlight shows the map's colour: ambient 0.2 + diffuse 0.8·cosθ with
  // θ ≈ 9° between the normal there and the light (the sphere is 0.3 m off the line of sight at 2 m):
  // at most 1 % below the colour, plus 8-bit rounding and FXAA: ±8.
  const Pixel blue = project(s.camera, s.spheres.centres_m[0], s.width_px, s.height_px);
  const Pixel red = project(s.camera, s.spheres.centres_m[1], s.width_px, s.height_px);
  expect_near_colour(pixel(img, blue), kCool, 8.0, "centre of the scalar-minimum sphere");
  expect_near_colour(pixel(img, red), kWarm, 8.0, "centre of the scalar-maximum sphere");
  // a point half a radius from the centre still lies on the sphere's disk: blue stays the dominant channel
  const Pixel blue_side = project(s.camera, {-0.3 + 0.05, 0.0, 0.1}, s.width_px, s.height_px);
  const auto bs = pixel(img, blue_side);
  EXPECT_GT(bs[2], bs[0] + 60) << "half-radius point of the blue sphere";
  // between the spheres (the origin) and beyond them (0.45 m out on the axis): background
  expect_near_colour(pixel(img, project(s.camera, {0.0, 0.0, 0.0}, 400, 300)), bg, 2.0, "between the spheres");
  expect_near_colour(pixel(img, project(s.camera, {0.45, 0.0, 0.0}, 400, 300)), bg, 2.0, "right of the red sphere");
  // the triangle's centroid is green (ambient 0.25 + diffuse 0.75 of (0, 0.8, 0), plus a white specular 0.15)
  const auto g = pixel(img, project(s.camera, {0.0, 0.21, 0.0}, 400, 300));
  EXPECT_GT(g[1], 170) << g[0] << "," << g[1] << "," << g[2];
  EXPECT_LT(g[0], 80);
  EXPECT_LT(g[2], 80);
  // the sphere's disk has the projected radius: 0.8 of it inside is coloured, 1.25 of it outside is background
  const double r_px = blue.x - project(s.camera, {-0.4, 0.0, 0.0}, 400, 300).x;
  EXPECT_GT(r_px, 15.0);
  expect_near_colour(img.at(static_cast<int>(blue.x), static_cast<int>(blue.y + 1.25 * r_px)), bg, 2.0,
                     "above the blue sphere");
  const auto inside = img.at(static_cast<int>(blue.x), static_cast<int>(blue.y + 0.8 * r_px));
  EXPECT_GT(inside[2], inside[0] + 30) << "0.8 radius above the blue centre";
  fs::remove_all(dir);
}

TEST(VtkRender, TitleAndColourBarDrawInk) {
  // The same scene with a title and a colour bar: their regions (top-left, right-hand strip) gain dark pixels
  // (text, RGB sum below 150) and the map's colours, where the bare scene has only background.
  const fs::path dir = fs::temp_directory_path() / ("auger_render_bar_" + std::to_string(::getpid()));
  SnapshotScene s = synthetic_scene();
  s.background = {1.0, 1.0, 1.0};
  s.colour_bar = true;
  s.title = "synthetic scene";
  s.spheres.scalar_title = "v [m/s]";
  s.width_px = 600;
  s.height_px = 400;
  render_png(s, dir / "bar.png");
  const RgbImage img = read_png(dir / "bar.png");
  int title_ink = 0, bar_blue = 0, bar_red = 0;
  for (int y = static_cast<int>(0.88 * img.height); y < img.height; ++y)
    for (int x = 0; x < img.width / 2; ++x) {
      const auto p = img.at(x, y);
      title_ink += (p[0] + p[1] + p[2] < 150) ? 1 : 0;
    }
  for (int y = 0; y < img.height; ++y)
    for (int x = static_cast<int>(0.85 * img.width); x < img.width; ++x) {
      const auto p = img.at(x, y);
      bar_blue += (p[2] > p[0] + 80) ? 1 : 0;
      bar_red += (p[0] > p[2] + 80) ? 1 : 0;
    }
  EXPECT_GT(title_ink, 50);
  EXPECT_GT(bar_blue, 50);
  EXPECT_GT(bar_red, 50);
  fs::remove_all(dir);
}

TEST(VtkRender, CutAwayDropsTrianglesInFrontOfThePlane) {
  // Two triangles at x = -0.3 and x = +0.3; the plane x = 0 with normal +x removes the right one.
  const fs::path dir = fs::temp_directory_path() / ("auger_render_cut_" + std::to_string(::getpid()));
  SnapshotScene s = synthetic_scene();
  s.spheres = {};
  MeshSurface m;
  m.vertices_m = {{-0.4, -0.1, 0}, {-0.2, -0.1, 0}, {-0.3, 0.1, 0}, {0.2, -0.1, 0}, {0.4, -0.1, 0}, {0.3, 0.1, 0}};
  m.triangles = {{0, 1, 2}, {3, 4, 5}};
  m.colour = {0.9, 0.9, 0.0};
  m.cut_away = CutPlane{{0, 0, 0}, {1, 0, 0}};
  s.meshes = {m};
  render_png(s, dir / "cut.png");
  const RgbImage img = read_png(dir / "cut.png");
  const std::array<double, 3> bg{0.1 * 255, 0.15 * 255, 0.2 * 255};
  const auto kept = pixel(img, project(s.camera, {-0.3, -0.03, 0}, 400, 300));
  EXPECT_GT(kept[0], 150);
  EXPECT_GT(kept[1], 150);
  expect_near_colour(pixel(img, project(s.camera, {0.3, -0.03, 0}, 400, 300)), bg, 2.0, "cut-away triangle");
  fs::remove_all(dir);
}

TEST(VtkRender, DivergingMapEndsAndMiddleAreMorelands) {
  // Moreland (2009), Table / Fig. of the cool-to-warm map: ends as given, the middle is his white point
  // (0.865, 0.865, 0.865); VTK's Msh interpolation reproduces it to about 0.01.
  const auto lo = diverging_colour(-3.0, -3.0, 3.0);
  const auto hi = diverging_colour(3.0, -3.0, 3.0);
  const auto mid = diverging_colour(0.0, -3.0, 3.0);
  const auto clamped = diverging_colour(-10.0, -3.0, 3.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(lo[static_cast<std::size_t>(k)], kCool[static_cast<std::size_t>(k)] / 255, 1e-3);
    EXPECT_NEAR(hi[static_cast<std::size_t>(k)], kWarm[static_cast<std::size_t>(k)] / 255, 1e-3);
    EXPECT_NEAR(mid[static_cast<std::size_t>(k)], 0.865, 0.015);
    EXPECT_NEAR(clamped[static_cast<std::size_t>(k)], lo[static_cast<std::size_t>(k)], 1e-9);
  }
  EXPECT_THROW(diverging_colour(0.0, 1.0, 1.0), auger::InputError);
}

TEST(VtkRender, CameraFitsTheBoxTightly) {
  // Every corner of the box projects inside the picture, and the extreme one reaches at least 85 % of the half
  // size (the fit adds a 6 % margin: 1/1.06 = 94 %, less where the nearest corner is not the limiting one).
  const Vec3 lo{-0.1, -0.065, -0.065}, hi{0.3, 0.065, 0.2};
  for (const Vec3& dir : {Vec3{0, 1, 0}, Vec3{0, 0, -1}, Vec3{0.35, 1.0, -0.75}}) {
    const Vec3 up = dir[2] == -1 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
    const Camera c = camera_fitting_box(lo, hi, dir, up, 1.6, 30.0);
    double extreme = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 p{(corner & 1) ? hi[0] : lo[0], (corner & 2) ? hi[1] : lo[1], (corner & 4) ? hi[2] : lo[2]};
      const Pixel px = project(c, p, 1600, 1000);
      const double nx = std::abs(px.x / 800.0 - 1.0), ny = std::abs(px.y / 500.0 - 1.0);
      EXPECT_LE(nx, 1.0);
      EXPECT_LE(ny, 1.0);
      extreme = std::max({extreme, nx, ny});
    }
    EXPECT_GT(extreme, 0.85);
  }
  EXPECT_THROW(camera_fitting_box(lo, hi, {0, 0, 1}, {0, 0, 2}, 1.0), auger::InputError);
}

TEST(VtkRender, InconsistentScenesAreRefused) {
  const fs::path png = fs::temp_directory_path() / "auger_render_never.png";
  SnapshotScene s = synthetic_scene();
  s.spheres.radii_m.pop_back();
  EXPECT_THROW(render_png(s, png), auger::InputError);
  s = synthetic_scene();
  s.spheres.radii_m[0] = -1.0;
  EXPECT_THROW(render_png(s, png), auger::InputError);
  s = synthetic_scene();
  s.meshes[0].triangles[0][2] = 7;
  EXPECT_THROW(render_png(s, png), auger::InputError);
  s = synthetic_scene();
  s.camera.view_up = {0, 0, 1};  // along the line of sight
  EXPECT_THROW(render_png(s, png), auger::InputError);
  s = synthetic_scene();
  s.spheres.scalar[1] = std::nan("");
  EXPECT_THROW(render_png(s, png), auger::InputError);
  s = synthetic_scene();
  s.width_px = 4;
  EXPECT_THROW(render_png(s, png), auger::InputError);
  EXPECT_FALSE(fs::exists(png));
}

TEST(VtkRender, ReadPngRefusesMissingAndNonPngFiles) {
  const fs::path dir = fs::temp_directory_path() / ("auger_render_png_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EXPECT_THROW(read_png(dir / "none.png"), auger::IoError);
  write_file_atomic(dir / "text.png", "not a png");
  EXPECT_THROW(read_png(dir / "text.png"), auger::IoError);
  fs::remove_all(dir);
}

// ---- run folders ---------------------------------------------------------------------------------------------

namespace {
/// A run folder as `auger dem run --vtk-every` lays it out, written with io's own writer: `frames` frames of
/// three particles moving along x at -0.2, 0 and +0.4 m/s, a screw triangle and a tube triangle.
fs::path write_run(const std::string& name, int frames, const std::vector<double>& vx = {-0.2, 0.0, 0.4}) {
  const fs::path run = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(run);
  std::vector<PvdEntry> pvd;
  for (int f = 0; f < frames; ++f) {
    char stem[16];
    std::snprintf(stem, sizeof stem, "%05d", f);
    write_points_vtp(run / "vtk" / ("particles_" + std::string(stem) + ".vtp"),
                     {0.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.1, 0.0, 0.0},
                     {{"radius", 1, {0.01, 0.01, 0.01}}, {"velocity", 3, {vx[0], 0, 0, vx[1], 0, 0, vx[2], 0, 0}},
                      {"id", 1, {0, 1, 2}}});
    write_triangles_vtp(run / "vtk" / ("screw_" + std::string(stem) + ".vtp"),
                        {0, 0, -0.03, 0.1, 0, -0.03, 0.05, 0.02, -0.03}, {{0, 1, 2}});
    pvd.push_back({0.25 * f, "vtk/particles_" + std::string(stem) + ".vtp", 0});
    pvd.push_back({0.25 * f, "vtk/screw_" + std::string(stem) + ".vtp", 1});
  }
  write_triangles_vtp(run / "vtk" / "static.vtp", {0, 0.05, -0.05, 0.1, 0.05, -0.05, 0.05, 0.05, 0.05}, {{0, 1, 2}});
  write_pvd(run / "conveyor.pvd", pvd);
  return run;
}
}  // namespace

TEST(VtkRenderRun, ColourRangeIsOneSidedForAOneWayBedAndSymmetricWithBackFlow) {
  // One way (every sphere moving along +x): 0 .. the 98th percentile (index floor(0.98 * 2) = 1 of {0.1, 0.12,
  // 0.15} -> 0.12 m/s), not +-0.12, which would draw the whole bed in the upper half of the map.
  const fs::path one_way = write_run("auger_render_one_way", 1, {0.1, 0.12, 0.15});
  RunSnapshotOptions o;
  o.width_px = 300;
  o.height_px = 200;
  const auto a = render_run_snapshot(one_way, one_way / "snap.png", o);
  EXPECT_DOUBLE_EQ(a.velocity_min_m_s, 0.0);
  EXPECT_DOUBLE_EQ(a.velocity_max_m_s, 0.12);
  // Back-flow: 2nd percentile -0.05 (index 0), 98th 0.12: the smaller side is more than a tenth of the larger, so
  // the range is symmetric about 0, +-0.12.
  const fs::path both = write_run("auger_render_both_ways", 1, {-0.05, 0.12, 0.15});
  const auto b = render_run_snapshot(both, both / "snap.png", o);
  EXPECT_DOUBLE_EQ(b.velocity_min_m_s, -0.12);
  EXPECT_DOUBLE_EQ(b.velocity_max_m_s, 0.12);
  fs::remove_all(one_way);
  fs::remove_all(both);
}

TEST(VtkRenderRun, FramesAreListedWithTheirTimes) {
  const fs::path run = write_run("auger_render_list", 3);
  const auto frames = list_run_frames(run);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[2].index, 2u);
  EXPECT_DOUBLE_EQ(frames[2].time_s, 0.5);
  EXPECT_EQ(frames[1].screw.filename(), "screw_00001.vtp");
  const auto tri = read_triangles_vtp(frames[0].screw);
  ASSERT_EQ(tri.triangles.size(), 1u);
  EXPECT_EQ(tri.triangles[0], (std::array<std::size_t, 3>{0, 1, 2}));
  EXPECT_DOUBLE_EQ(tri.xyz[3], 0.1);
  fs::remove_all(run);
}

TEST(VtkRenderRun, SnapshotOfTheLastFrameColoursByAxialVelocity) {
  const fs::path run = write_run("auger_render_run", 2);
  RunSnapshotOptions o;
  o.width_px = 500;
  o.height_px = 300;
  o.view = SnapshotView::side;
  const auto info = render_run_snapshot(run, run / "snap.png", o);
  EXPECT_EQ(info.frame.index, 1u);
  EXPECT_EQ(info.particles, 3u);
  // the 98th percentile of |v_x| over {0.2, 0, 0.4}: index floor(0.98·2) = 1 of the sorted values → 0.2 m/s
  EXPECT_DOUBLE_EQ(info.velocity_limit_m_s, 0.2);
  const RgbImage img = read_png(run / "snap.png");
  EXPECT_EQ(img.width, 500);
  EXPECT_EQ(img.height, 300);
  int blue = 0, red = 0;  // the −0.2 m/s sphere is at the cool end, the +0.4 m/s one beyond the warm end
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < static_cast<int>(0.8 * img.width); ++x) {  // left of the colour bar
      const auto p = img.at(x, y);
      blue += (p[2] > p[0] + 80) ? 1 : 0;
      red += (p[0] > p[2] + 80) ? 1 : 0;
    }
  EXPECT_GT(blue, 100);
  EXPECT_GT(red, 100);
  o.frame = 0;
  o.velocity_limit_m_s = 1.0;
  EXPECT_EQ(render_run_snapshot(run, run / "first.png", o).velocity_limit_m_s, 1.0);
  fs::remove_all(run);
}

TEST(VtkRenderRun, MissingFramesAndFrameOutOfRangeAreInputErrors) {
  const fs::path empty = fs::temp_directory_path() / ("auger_render_novtk_" + std::to_string(::getpid()));
  fs::create_directories(empty);
  try {
    list_run_frames(empty);
    ADD_FAILURE() << "no error for a folder without vtk/";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--vtk-every"), std::string::npos) << e.what();
  }
  fs::create_directories(empty / "vtk");
  EXPECT_THROW(list_run_frames(empty), auger::InputError);
  fs::remove_all(empty);

  const fs::path run = write_run("auger_render_range", 2);
  RunSnapshotOptions o;
  o.frame = 5;
  try {
    render_run_snapshot(run, run / "x.png", o);
    ADD_FAILURE() << "no error for frame 5 of 0..1";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("0 to 1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(run / "x.png"));
  fs::remove_all(run);
}

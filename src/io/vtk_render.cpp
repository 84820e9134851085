// Offscreen VTK rendering of snapshots to PNG, the private Xvfb it needs on a headless machine, and conveyor-run
// snapshots read back from the VTK frames. With src/io/vtk_writer.cpp one of the two translation units with VTK.
#include "auger/io/vtk_render.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkColorTransferFunction.h>
#include <vtkDoubleArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <string_view>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/vtk_writer.hpp"

// Mesa's DRI driver (loaded and unloaded by libGL while a render window lives) keeps allocations that
// LeakSanitizer reports from an "<unknown module>" at exit, which no suppression file can name; under the
// sanitizer presets the allocations made while a picture is rendered are therefore left out of leak checking.
#if defined(__SANITIZE_ADDRESS__)
#define AUGER_WITH_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AUGER_WITH_LSAN 1
#endif
#endif
#ifdef AUGER_WITH_LSAN
#include <sanitizer/lsan_interface.h>
#endif

namespace auger::io {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- vector helpers ----------------------------------------------------------------------------------------------
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
bool finite3(const Vec3& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }
std::string show(const Vec3& a) {
  return "(" + format_value(a[0]) + ", " + format_value(a[1]) + ", " + format_value(a[2]) + ")";
}

// ---- the X display -----------------------------------------------------------------------------------------------

/// True when `display` is a local display (":N", ":N.S", "unix:N") whose Unix socket accepts a connection, or a
/// remote one (host:N, not checked here); false for a local display nobody serves.
bool all_digits(std::string_view s) {
  return !s.empty() && s.size() <= 18 && s.find_first_not_of("0123456789") == std::string_view::npos;
}

/// The digits between `prefix` and `suffix` when `name` is exactly prefix + digits + suffix.
std::optional<std::string> digits_between(std::string_view name, std::string_view prefix, std::string_view suffix) {
  if (name.size() <= prefix.size() + suffix.size() || name.substr(0, prefix.size()) != prefix ||
      name.substr(name.size() - suffix.size()) != suffix)
    return std::nullopt;
  const std::string_view middle = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (!all_digits(middle)) return std::nullopt;
  return std::string(middle);
}

bool display_reachable(const std::string& display) {
  // local forms: ":N", ":N.S", "unix:N", "unix:N.S"
  std::string_view rest = display;
  if (rest.substr(0, 4) == "unix") rest.remove_prefix(4);
  if (rest.empty() || rest[0] != ':') return !display.empty();
  rest.remove_prefix(1);
  const std::string_view number = rest.substr(0, rest.find('.'));
  const std::string_view screen = rest.find('.') == std::string_view::npos ? "0" : rest.substr(rest.find('.') + 1);
  if (!all_digits(number) || !all_digits(screen)) return !display.empty();
  const std::string socket_path = "/tmp/.X11-unix/X" + std::string(number);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, socket_path.c_str(), sizeof addr.sun_path - 1);
  const bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::stringstream ss(dirs);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

/// A private Xvfb for this process. A watchdog child holds the server: it waits on a pipe whose write end only this
/// process holds (close-on-exec), so when this process ends in any way (exit, crash, kill) the pipe closes and the
/// watchdog stops the server; a normal exit also stops it from the destructor and waits for it.
class PrivateXServer {
 public:
  PrivateXServer() = default;
  PrivateXServer(const PrivateXServer&) = delete;
  PrivateXServer& operator=(const PrivateXServer&) = delete;
  ~PrivateXServer() { stop(); }

  std::string start() {
    const std::string xvfb = find_on_path("Xvfb");
    if (xvfb.empty())
      throw IoError("no X display for VTK rendering: DISPLAY is not set (or names no running server) and Xvfb is "
                    "not installed (fix: apt-get install xvfb libgl1-mesa-dri, or set DISPLAY to a running X server)");
    // The log goes to the temporary directory (TMPDIR, else /tmp: std::filesystem::temp_directory_path).
    const std::string log_dir = std::filesystem::temp_directory_path().string();
    std::string log_template = log_dir + "/auger-xvfb-XXXXXX";
    const int log_fd = ::mkstemp(log_template.data());
    if (log_fd < 0)
      throw IoError("cannot create a log file for Xvfb in " + log_dir + ": " + std::string(std::strerror(errno)) +
                    " (fix: set TMPDIR to a writable directory)");
    const std::string log_path = log_template;
    int life[2], ready[2];
    if (::pipe2(life, O_CLOEXEC) != 0 || ::pipe(ready) != 0) {
      ::close(log_fd);
      ::unlink(log_path.c_str());
      throw IoError("cannot create pipes to start Xvfb: " + std::string(std::strerror(errno)));
    }
    ::fcntl(ready[0], F_SETFD, FD_CLOEXEC);
    // Everything the children need is prepared before fork (only async-signal-safe calls after it). In the
    // children the life pipe becomes descriptor 3 and the -displayfd pipe descriptor 4; every other inherited
    // descriptor is closed, so the server holds none of this process's files or pipes.
    std::vector<std::string> args = {xvfb, "-displayfd", "4", "-screen", "0", "2560x2048x24", "-nolisten", "tcp"};
    std::vector<char*> argv;
    argv.reserve(args.size() + 1);
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int dev_null = ::open("/dev/null", O_RDONLY | O_CLOEXEC);

    const pid_t watchdog = ::fork();
    if (watchdog < 0) {
      ::close(log_fd);
      ::unlink(log_path.c_str());
      throw IoError("cannot fork to start Xvfb: " + std::string(std::strerror(errno)));
    }
    if (watchdog == 0) {
      const int life_copy = ::fcntl(life[0], F_DUPFD, 10);
      const int ready_copy = ::fcntl(ready[1], F_DUPFD, 10);
      if (life_copy < 0 || ready_copy < 0) ::_exit(126);
      if (dev_null >= 0) ::dup2(dev_null, 0);
      ::dup2(log_fd, 1);
      ::dup2(log_fd, 2);
      ::dup2(life_copy, 3);
      ::dup2(ready_copy, 4);
      ::close_range(5, ~0U, 0);
      // Ctrl-C, hang-up or a group-wide SIGTERM stop auger; the watchdog outlives it long enough to stop the server.
      for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) ::signal(sig, SIG_IGN);
      const pid_t server = ::fork();
      if (server == 0) {
        for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) ::signal(sig, SIG_DFL);
        ::setpgid(0, 0);  // terminal signals go to auger only; the watchdog stops the server
        ::close(3);
        ::execv(argv[0], argv.data());
        ::_exit(127);
      }
      ::close(4);
      char byte;
      for (;;) {  // returns when every write end is closed: this process has ended or stopped the server
        const ssize_t r = ::read(3, &byte, 1);
        if (r < 0 && errno == EINTR) continue;
        break;
      }
      if (server > 0) {
        ::kill(server, SIGTERM);
        int status = 0;
        ::waitpid(server, &status, 0);
      }
      ::_exit(0);
    }
    ::close(life[0]);
    ::close(ready[1]);
    ::close(log_fd);
    if (dev_null >= 0) ::close(dev_null);
    watchdog_ = watchdog;
    life_fd_ = life[1];

    // Xvfb writes its display number and a newline to the -displayfd descriptor once it accepts connections.
    std::string number;
    const auto deadline_ms = 20000;
    int waited_ms = 0;
    while (waited_ms < deadline_ms) {
      pollfd p{ready[0], POLLIN, 0};
      const int rc = ::poll(&p, 1, 200);
      waited_ms += 200;
      if (rc < 0 && errno == EINTR) continue;
      if (rc <= 0) continue;
      char buffer[32];
      const ssize_t n = ::read(ready[0], buffer, sizeof buffer);
      if (n <= 0) break;  // the server exited
      number.append(buffer, static_cast<std::size_t>(n));
      if (number.find('\n') != std::string::npos) break;
    }
    ::close(ready[0]);
    while (!number.empty() && (number.back() == '\n' || number.back() == '\r')) number.pop_back();
    if (number.empty() || number.find_first_not_of("0123456789") != std::string::npos) {
      std::string log;
      {
        std::ifstream in(log_path);
        std::stringstream ss;
        ss << in.rdbuf();
        log = ss.str();
      }
      ::unlink(log_path.c_str());
      stop();
      if (log.size() > 600) log = "..." + log.substr(log.size() - 600);
      throw IoError("the private X server for VTK rendering (" + xvfb + ") did not start" +
                    (waited_ms >= deadline_ms ? " within 20 s" : "") + "; its output: '" + log +
                    "' (fix: check that xvfb and libgl1-mesa-dri are installed, or set DISPLAY to a running X server)");
    }
    ::unlink(log_path.c_str());
    display_ = ":" + number;
    return display_;
  }

  void stop() noexcept {
    if (life_fd_ >= 0) {
      ::close(life_fd_);  // the watchdog wakes up, stops the server and exits
      life_fd_ = -1;
    }
    if (watchdog_ > 0) {
      int status = 0;
      while (::waitpid(watchdog_, &status, 0) < 0 && errno == EINTR) {
      }
      watchdog_ = -1;
    }
  }

  const std::string& display() const noexcept { return display_; }

 private:
  pid_t watchdog_ = -1;
  int life_fd_ = -1;
  std::string display_;
};

std::mutex& display_mutex() {
  static std::mutex m;
  return m;
}

// ---- scene checks ------------------------------------------------------------------------------------------------

void check_scene(const SnapshotScene& s) {
  const std::string where = "snapshot scene";
  if (s.width_px < 16 || s.width_px > 8192 || s.height_px < 16 || s.height_px > 8192)
    throw InputError(where, "picture size " + std::to_string(s.width_px) + " x " + std::to_string(s.height_px) +
                                " px is outside 16..8192", "give a width and height between 16 and 8192 pixels");
  const auto& sp = s.spheres;
  if (sp.radii_m.size() != sp.centres_m.size())
    throw InputError(where, std::to_string(sp.centres_m.size()) + " sphere centres but " +
                                std::to_string(sp.radii_m.size()) + " radii", "give one radius per sphere");
  if (!sp.scalar.empty() && sp.scalar.size() != sp.centres_m.size())
    throw InputError(where, std::to_string(sp.scalar.size()) + " sphere scalars for " +
                                std::to_string(sp.centres_m.size()) + " spheres", "give one value per sphere or none");
  for (std::size_t i = 0; i < sp.centres_m.size(); ++i) {
    if (!finite3(sp.centres_m[i]) || !(sp.radii_m[i] > 0.0) || !std::isfinite(sp.radii_m[i]))
      throw InputError(where + ": sphere " + std::to_string(i),
                       "centre " + show(sp.centres_m[i]) + ", radius " + format_value(sp.radii_m[i]),
                       "centres must be finite and radii positive");
    if (!sp.scalar.empty() && !std::isfinite(sp.scalar[i]))
      throw InputError(where + ": sphere " + std::to_string(i), "scalar " + format_value(sp.scalar[i]) + " is not finite",
                       "give finite values");
  }
  if (!sp.scalar.empty() && !(sp.scalar_min < sp.scalar_max))
    throw InputError(where, "colour range [" + format_value(sp.scalar_min) + ", " + format_value(sp.scalar_max) +
                                "] is empty", "give scalar_min < scalar_max");
  for (std::size_t m = 0; m < s.meshes.size(); ++m) {
    const auto& mesh = s.meshes[m];
    const std::string w = where + ": mesh " + std::to_string(m);
    for (const auto& v : mesh.vertices_m)
      if (!finite3(v)) throw InputError(w, "vertex " + show(v) + " is not finite", "give finite coordinates");
    for (const auto& t : mesh.triangles)
      for (auto idx : t)
        if (idx >= mesh.vertices_m.size())
          throw InputError(w, "a triangle refers to vertex " + std::to_string(idx) + " of " +
                                  std::to_string(mesh.vertices_m.size()), "use indices below the vertex count");
    if (!(mesh.opacity >= 0.0 && mesh.opacity <= 1.0))
      throw InputError(w, "opacity " + format_value(mesh.opacity) + " is outside [0, 1]", "give 0..1");
  }
  const auto& c = s.camera;
  const Vec3 view = sub(c.focal_point_m, c.position_m);
  if (!finite3(c.position_m) || !finite3(c.focal_point_m) || !finite3(c.view_up) || !(norm(view) > 0.0) ||
      !(norm(cross(view, c.view_up)) > 1e-12 * norm(view) * norm(c.view_up)))
    throw InputError(where + ": camera", "position " + show(c.position_m) + ", focal point " + show(c.focal_point_m) +
                                             ", view up " + show(c.view_up),
                     "put the camera away from the focal point with a view-up not along the line of sight");
  if (!(c.view_angle_deg > 1.0 && c.view_angle_deg < 170.0))
    throw InputError(where + ": camera", "view angle " + format_value(c.view_angle_deg) + " deg", "give 1..170 deg");
}

/// Moreland's "cool to warm" diverging map (K. Moreland, Diverging Color Maps for Scientific Visualization, ISVC
/// 2009): end points (0.230, 0.299, 0.754) and (0.706, 0.016, 0.150), interpolated in Msh space by VTK.
vtkNew<vtkColorTransferFunction> make_diverging_map(double min, double max) {
  vtkNew<vtkColorTransferFunction> map;
  map->SetColorSpaceToDiverging();
  map->AddRGBPoint(min, 0.230, 0.299, 0.754);
  map->AddRGBPoint(max, 0.706, 0.016, 0.150);
  map->ClampingOn();
  return map;
}

vtkNew<vtkPolyData> mesh_polydata(const MeshSurface& mesh) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(mesh.vertices_m.size()));
  for (std::size_t i = 0; i < mesh.vertices_m.size(); ++i)
    pts->SetPoint(static_cast<vtkIdType>(i), mesh.vertices_m[i].data());
  vtkNew<vtkCellArray> polys;
  for (const auto& t : mesh.triangles) {
    if (mesh.cut_away) {
      const Vec3 centroid = scale(add(add(mesh.vertices_m[t[0]], mesh.vertices_m[t[1]]), mesh.vertices_m[t[2]]), 1.0 / 3);
      if (dot(sub(centroid, mesh.cut_away->point_m), mesh.cut_away->normal) > 0.0) continue;
    }
    const vtkIdType ids[3] = {static_cast<vtkIdType>(t[0]), static_cast<vtkIdType>(t[1]), static_cast<vtkIdType>(t[2])};
    polys->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetPolys(polys);
  return poly;
}

void set_text_style(vtkTextProperty* p, int font_px, bool bold) {
  p->SetFontSize(font_px);
  p->SetColor(0.05, 0.05, 0.05);
  p->SetBold(bold ? 1 : 0);
  p->SetItalic(0);
  p->SetShadow(0);
  p->SetFontFamilyToArial();
}

}  // namespace

// ---- public API ----------------------------------------------------------------------------------------------------

Rgb diverging_colour(double value, double min, double max) {
  if (!(min < max)) throw InputError("colour map", "range [" + format_value(min) + ", " + format_value(max) + "] is empty",
                                     "give min < max");
  auto map = make_diverging_map(min, max);
  Rgb c{};
  map->GetColor(value, c.data());
  return c;
}

Camera camera_fitting_box(const Vec3& box_min, const Vec3& box_max, const Vec3& view_direction, const Vec3& view_up,
                          double aspect_width_over_height, double view_angle_deg) {
  const double dn = norm(view_direction);
  if (!(dn > 0.0) || !finite3(view_direction))
    throw InputError("camera", "view direction " + show(view_direction) + " has no length", "give a non-zero direction");
  if (!(aspect_width_over_height > 0.0) || !(view_angle_deg > 1.0 && view_angle_deg < 170.0))
    throw InputError("camera", "aspect " + format_value(aspect_width_over_height) + ", view angle " +
                                   format_value(view_angle_deg) + " deg", "give aspect > 0 and a view angle of 1..170 deg");
  const Vec3 w = scale(view_direction, 1.0 / dn);  // from the camera into the scene
  Vec3 right = cross(w, view_up);
  if (!(norm(right) > 1e-12)) throw InputError("camera", "view up " + show(view_up) + " is along the view direction",
                                               "give a view-up across the line of sight");
  right = scale(right, 1.0 / norm(right));
  const Vec3 up = cross(right, w);
  const Vec3 centre = scale(add(box_min, box_max), 0.5);
  const double tan_v = std::tan(0.5 * view_angle_deg * kPi / 180.0);
  const double tan_h = tan_v * aspect_width_over_height;
  // Camera at centre − d·w: a corner at offset q from the centre lies at depth d + q·w, lateral q·right and q·up;
  // it is inside the frustum when |q·right| ≤ (d + q·w) tan_h and |q·up| ≤ (d + q·w) tan_v.
  double distance = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p = {(corner & 1) ? box_max[0] : box_min[0], (corner & 2) ? box_max[1] : box_min[1],
                    (corner & 4) ? box_max[2] : box_min[2]};
    const Vec3 q = sub(p, centre);
    distance = std::max(distance, std::abs(dot(q, right)) / tan_h - dot(q, w));
    distance = std::max(distance, std::abs(dot(q, up)) / tan_v - dot(q, w));
  }
  distance = 1.06 * distance + 1e-9;  // a small margin around the box
  Camera c;
  c.focal_point_m = centre;
  c.position_m = sub(centre, scale(w, distance));
  c.view_up = up;
  c.view_angle_deg = view_angle_deg;
  return c;
}

std::string ensure_render_display() {
  std::lock_guard<std::mutex> lock(display_mutex());
  static PrivateXServer server;
  if (!server.display().empty()) return server.display();
  const char* env = std::getenv("DISPLAY");
  if (env != nullptr && *env != '\0' && display_reachable(env)) return env;
  std::string display = server.start();
  ::setenv("DISPLAY", display.c_str(), 1);
  return display;
}

void render_png(const SnapshotScene& scene, const fs::path& png_path) {
  check_scene(scene);
  ensure_render_display();
  // One picture at a time: VTK's X11 render windows are not meant to be used from several threads at once.
  static std::mutex render_mutex;
  std::lock_guard<std::mutex> lock(render_mutex);
#ifdef AUGER_WITH_LSAN
  struct LeakCheckPause {
    LeakCheckPause() { __lsan_disable(); }
    ~LeakCheckPause() { __lsan_enable(); }
    LeakCheckPause(const LeakCheckPause&) = delete;
    LeakCheckPause& operator=(const LeakCheckPause&) = delete;
  } leak_check_pause;
#endif

  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(scene.background[0], scene.background[1], scene.background[2]);
  bool translucent = false;

  // spheres: one glyph (unit sphere) per centre, scaled by its radius, coloured by its scalar
  const auto& sp = scene.spheres;
  auto map = make_diverging_map(sp.scalar.empty() ? 0.0 : sp.scalar_min, sp.scalar.empty() ? 1.0 : sp.scalar_max);
  if (!sp.centres_m.empty()) {
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(static_cast<vtkIdType>(sp.centres_m.size()));
    vtkNew<vtkDoubleArray> radius;
    radius->SetName("radius");
    radius->SetNumberOfTuples(static_cast<vtkIdType>(sp.centres_m.size()));
    vtkNew<vtkDoubleArray> value;
    value->SetName("scalar");
    value->SetNumberOfTuples(static_cast<vtkIdType>(sp.centres_m.size()));
    for (std::size_t i = 0; i < sp.centres_m.size(); ++i) {
      pts->SetPoint(static_cast<vtkIdType>(i), sp.centres_m[i].data());
      radius->SetValue(static_cast<vtkIdType>(i), sp.radii_m[i]);
      value->SetValue(static_cast<vtkIdType>(i), sp.scalar.empty() ? 0.0 : sp.scalar[i]);
    }
    vtkNew<vtkPolyData> cloud;
    cloud->SetPoints(pts);
    cloud->GetPointData()->AddArray(radius);
    cloud->GetPointData()->AddArray(value);
    vtkNew<vtkSphereSource> unit;
    unit->SetRadius(1.0);
    unit->SetThetaResolution(std::max(8, scene.sphere_resolution));
    unit->SetPhiResolution(std::max(6, scene.sphere_resolution));
    vtkNew<vtkGlyph3DMapper> glyphs;
    glyphs->SetInputData(cloud);
    glyphs->SetSourceConnection(unit->GetOutputPort());
    glyphs->SetScaleArray("radius");
    glyphs->SetScaleModeToScaleByMagnitude();
    glyphs->SetScaleFactor(1.0);
    glyphs->OrientOff();
    if (sp.scalar.empty()) {
      glyphs->ScalarVisibilityOff();
    } else {
      glyphs->ScalarVisibilityOn();
      glyphs->SetScalarModeToUsePointFieldData();
      glyphs->SelectColorArray("scalar");
      glyphs->SetLookupTable(map);
      glyphs->UseLookupTableScalarRangeOn();
    }
    vtkNew<vtkActor> actor;
    actor->SetMapper(glyphs);
    actor->GetProperty()->SetColor(sp.uniform_colour[0], sp.uniform_colour[1], sp.uniform_colour[2]);
    // ambient + diffuse = 1: a sphere's face towards the headlight shows the map's colour itself
    actor->GetProperty()->SetAmbient(0.2);
    actor->GetProperty()->SetDiffuse(0.8);
    actor->GetProperty()->SetSpecular(0.0);
    renderer->AddActor(actor);
  }

  for (const auto& mesh : scene.meshes) {
    if (mesh.triangles.empty() || mesh.opacity <= 0.0) continue;
    auto poly = mesh_polydata(mesh);
    vtkNew<vtkPolyDataNormals> normals;
    normals->SetInputData(poly);
    normals->SetFeatureAngle(45.0);
    normals->SplittingOn();
    normals->ConsistencyOn();
    normals->AutoOrientNormalsOff();
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(normals->GetOutputPort());
    mapper->ScalarVisibilityOff();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    auto* prop = actor->GetProperty();
    prop->SetColor(mesh.colour[0], mesh.colour[1], mesh.colour[2]);
    prop->SetOpacity(mesh.opacity);
    prop->SetAmbient(0.25);
    prop->SetDiffuse(0.75);
    prop->SetSpecular(mesh.opacity < 1.0 ? 0.0 : 0.15);
    prop->SetSpecularPower(20.0);
    prop->BackfaceCullingOff();
    if (mesh.opacity < 1.0) translucent = true;
    renderer->AddActor(actor);
  }

  const int font_px = std::max(10, scene.height_px / 36);
  if (!sp.scalar.empty() && scene.colour_bar) {
    vtkNew<vtkScalarBarActor> bar;
    bar->SetLookupTable(map);
    bar->SetTitle(sp.scalar_title.c_str());
    bar->SetNumberOfLabels(5);
    bar->SetLabelFormat("%-#6.3g");
    bar->SetOrientationToVertical();
    bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    bar->GetPositionCoordinate()->SetValue(0.86, 0.12);
    bar->SetWidth(0.12);
    bar->SetHeight(0.74);
    bar->SetBarRatio(0.3);
    bar->UnconstrainedFontSizeOn();
    set_text_style(bar->GetTitleTextProperty(), font_px, true);
    set_text_style(bar->GetLabelTextProperty(), font_px, false);
    renderer->AddViewProp(bar);
  }
  if (!scene.title.empty()) {
    vtkNew<vtkTextActor> title;
    title->SetInput(scene.title.c_str());
    set_text_style(title->GetTextProperty(), font_px, true);
    title->GetTextProperty()->SetJustificationToLeft();
    title->GetTextProperty()->SetVerticalJustificationToTop();
    title->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    title->GetPositionCoordinate()->SetValue(0.015, 0.975);
    renderer->AddViewProp(title);
  }

  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetPosition(scene.camera.position_m.data());
  camera->SetFocalPoint(scene.camera.focal_point_m.data());
  camera->SetViewUp(scene.camera.view_up.data());
  camera->SetViewAngle(scene.camera.view_angle_deg);
  camera->OrthogonalizeViewUp();
  renderer->ResetCameraClippingRange();
  if (translucent) {
    renderer->SetUseDepthPeeling(1);
    renderer->SetMaximumNumberOfPeels(6);
    renderer->SetOcclusionRatio(0.0);
  }
  renderer->UseFXAAOn();

  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetAlphaBitPlanes(translucent ? 1 : 0);
  window->AddRenderer(renderer);
  window->SetSize(scene.width_px, scene.height_px);
  window->Render();

  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();

  std::error_code ec;
  if (png_path.has_parent_path()) fs::create_directories(png_path.parent_path(), ec);
  std::random_device rd;
  const fs::path tmp = png_path.parent_path() / ("." + png_path.filename().string() + ".tmp" +
                                                 std::to_string(::getpid()) + "-" + std::to_string(rd()) + ".png");
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0 || !fs::exists(tmp) || fs::file_size(tmp, ec) == 0) {
    fs::remove(tmp, ec);
    throw IoError("cannot write PNG '" + png_path.string() + "' (fix: check that the folder exists, is writable and "
                  "has free space)");
  }
  fs::rename(tmp, png_path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError("cannot move PNG into place at '" + png_path.string() + "': " + ec.message());
  }
}

RgbImage read_png(const fs::path& png_path) {
  if (!fs::exists(png_path)) throw IoError("PNG file '" + png_path.string() + "' does not exist");
  vtkNew<vtkPNGReader> reader;
  if (reader->CanReadFile(png_path.c_str()) == 0)
    throw IoError("'" + png_path.string() + "' is not a readable PNG file");
  reader->SetFileName(png_path.c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  if (image == nullptr || reader->GetErrorCode() != 0 || image->GetPointData()->GetScalars() == nullptr)
    throw IoError("cannot read PNG file '" + png_path.string() + "'");
  int dims[3];
  image->GetDimensions(dims);
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  const int comps = scalars->GetNumberOfComponents();
  RgbImage out;
  out.width = dims[0];
  out.height = dims[1];
  const std::size_t n = static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]);
  out.rgb.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const int source = comps >= 3 ? k : 0;  // grey (and grey + alpha) expanded to RGB
      out.rgb[3 * i + static_cast<std::size_t>(k)] =
          static_cast<unsigned char>(scalars->GetComponent(static_cast<vtkIdType>(i), source));
    }
  }
  return out;
}

// ---- conveyor runs -------------------------------------------------------------------------------------------------

std::vector<RunFrame> list_run_frames(const fs::path& run_dir) {
  const fs::path vtk_dir = run_dir / "vtk";
  const std::string fix = "write frames with: auger dem run CASE --out " + run_dir.string() + " --vtk-every N";
  if (!fs::is_directory(vtk_dir))
    throw InputError(run_dir.string(), "no VTK frames: the folder " + vtk_dir.string() + " does not exist", fix);
  std::map<std::size_t, RunFrame> frames;
  for (const auto& entry : fs::directory_iterator(vtk_dir)) {
    const auto digits = digits_between(entry.path().filename().string(), "particles_", ".vtp");
    if (!digits) continue;
    RunFrame f;
    f.index = static_cast<std::size_t>(std::stoull(*digits));
    f.particles = entry.path();
    f.screw = vtk_dir / ("screw_" + *digits + ".vtp");
    frames[f.index] = f;
  }
  if (frames.empty())
    throw InputError(run_dir.string(), "no VTK frames: " + vtk_dir.string() + " holds no particles_NNNNN.vtp", fix);
  // times from the .pvd collection written beside vtk/ (absent or unreadable: times stay unknown)
  const fs::path pvd = run_dir / "conveyor.pvd";
  if (fs::exists(pvd)) {
    std::string text;
    try {
      text = read_file(pvd, 16u << 20);
    } catch (const Error&) {
      text.clear();
    }
    // <DataSet timestep="T" part="P" file="vtk/particles_NNNNN.vtp"/>, as write_pvd writes them
    auto attribute = [](std::string_view tag, std::string_view key) -> std::string {
      const std::string pattern = " " + std::string(key) + "=\"";
      const auto at = tag.find(pattern);
      if (at == std::string_view::npos) return {};
      const auto begin = at + pattern.size();
      const auto end = tag.find('"', begin);
      return end == std::string_view::npos ? std::string() : std::string(tag.substr(begin, end - begin));
    };
    const std::string_view all = text;
    for (std::size_t pos = all.find("<DataSet"); pos != std::string_view::npos; pos = all.find("<DataSet", pos + 1)) {
      const auto close = all.find('>', pos);
      if (close == std::string_view::npos) break;
      const std::string_view tag = all.substr(pos, close - pos);
      const auto digits = digits_between(attribute(tag, "file"), "vtk/particles_", ".vtp");
      if (!digits) continue;
      const auto found = frames.find(static_cast<std::size_t>(std::stoull(*digits)));
      if (found == frames.end()) continue;
      const std::string t = attribute(tag, "timestep");
      char* end = nullptr;
      const double time = std::strtod(t.c_str(), &end);
      if (!t.empty() && end == t.c_str() + t.size() && std::isfinite(time)) found->second.time_s = time;
    }
  }
  std::vector<RunFrame> out;
  out.reserve(frames.size());
  for (auto& [index, f] : frames) out.push_back(f);
  return out;
}

namespace {

MeshSurface mesh_from_vtp(const VtpTriangles& t) {
  MeshSurface m;
  m.vertices_m.reserve(t.xyz.size() / 3);
  for (std::size_t i = 0; i + 2 < t.xyz.size(); i += 3) m.vertices_m.push_back({t.xyz[i], t.xyz[i + 1], t.xyz[i + 2]});
  m.triangles = t.triangles;
  return m;
}

void grow_box(Vec3& lo, Vec3& hi, const std::vector<Vec3>& points) {
  for (const auto& p : points)
    for (int k = 0; k < 3; ++k) {
      lo[static_cast<std::size_t>(k)] = std::min(lo[static_cast<std::size_t>(k)], p[static_cast<std::size_t>(k)]);
      hi[static_cast<std::size_t>(k)] = std::max(hi[static_cast<std::size_t>(k)], p[static_cast<std::size_t>(k)]);
    }
}

const PointField* field(const VtpContents& c, const std::string& name) {
  for (const auto& f : c.fields)
    if (f.name == name) return &f;
  return nullptr;
}

std::string short_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}


// Colour range of the axial velocity: a given limit L gives [-L, L]; otherwise from the data's 2nd and 98th
// percentiles (lo, hi): symmetric about 0, +-max(|lo|, |hi|), when the powder moves both ways (the smaller side at
// least a tenth of the larger: back-flow), else from 0 to the dominant side (0 .. hi when conveying along +x), so a
// bed that moves one way is not all drawn in the end colour. At least 1 mm/s wide.
struct ColourRange {
  double low = -1e-3, high = 1e-3;
};
ColourRange axial_velocity_range(std::vector<double> vx, const std::optional<double>& limit) {
  if (limit) {
    if (!(*limit > 0.0) || !std::isfinite(*limit))
      throw InputError("velocity colour limit", format_value(*limit) + " m/s", "give a positive limit");
    return {-*limit, *limit};
  }
  if (vx.empty()) return {};
  std::sort(vx.begin(), vx.end());
  const auto at = [&vx](double q) { return vx[static_cast<std::size_t>(q * static_cast<double>(vx.size() - 1))]; };
  const double lo = std::min(at(0.02), 0.0), hi = std::max(at(0.98), 0.0);
  constexpr double minimum = 1e-3;
  if (-lo >= 0.1 * hi && hi >= -0.1 * lo) {
    const double l = std::max({-lo, hi, minimum});
    return {-l, l};
  }
  if (hi >= -lo) return {0.0, std::max(hi, minimum)};
  return {std::min(lo, -minimum), 0.0};
}
}  // namespace

RunSnapshotInfo render_run_snapshot(const fs::path& run_dir, const fs::path& png_path,
                                    const RunSnapshotOptions& options) {
  const auto frames = list_run_frames(run_dir);
  RunSnapshotInfo info;
  if (options.frame) {
    const auto it = std::find_if(frames.begin(), frames.end(), [&](const RunFrame& f) { return f.index == *options.frame; });
    if (it == frames.end())
      throw InputError(run_dir.string() + ": frame " + std::to_string(*options.frame),
                       "the run has frames " + std::to_string(frames.front().index) + " to " +
                           std::to_string(frames.back().index),
                       "choose a frame in that range, or 'last'");
    info.frame = *it;
  } else {
    info.frame = frames.back();
  }
  const VtpContents particles = read_vtp(info.frame.particles);
  const std::size_t n = particles.xyz.size() / 3;
  const PointField* radius = field(particles, "radius");
  const PointField* velocity = field(particles, "velocity");
  if (radius == nullptr || radius->components != 1 || radius->values.size() != n)
    throw InputError(info.frame.particles.string(), "no scalar point field 'radius' for the " + std::to_string(n) +
                                                        " particles", "write the frames with auger dem run --vtk-every N");
  if (velocity == nullptr || velocity->components != 3 || velocity->values.size() != 3 * n)
    throw InputError(info.frame.particles.string(), "no 3-component point field 'velocity' for the " +
                                                        std::to_string(n) + " particles",
                     "write the frames with auger dem run --vtk-every N");

  SnapshotScene scene;
  scene.width_px = options.width_px;
  scene.height_px = options.height_px;
  auto& sp = scene.spheres;
  std::vector<double> vx;
  for (std::size_t i = 0; i < n; ++i) {
    sp.centres_m.push_back({particles.xyz[3 * i], particles.xyz[3 * i + 1], particles.xyz[3 * i + 2]});
    sp.radii_m.push_back(radius->values[i]);
    sp.scalar.push_back(velocity->values[3 * i]);  // axial velocity: the screw axis is +x
    vx.push_back(velocity->values[3 * i]);
  }
  const ColourRange range = axial_velocity_range(vx, options.velocity_limit_m_s);
  sp.scalar_min = range.low;
  sp.scalar_max = range.high;
  sp.scalar_title = "v_x [m/s]";

  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  std::optional<MeshSurface> screw;
  if (fs::exists(info.frame.screw)) {
    screw = mesh_from_vtp(read_triangles_vtp(info.frame.screw));
    grow_box(lo, hi, screw->vertices_m);
  }
  std::optional<MeshSurface> walls;
  const fs::path static_path = run_dir / "vtk" / "static.vtp";
  if (fs::exists(static_path)) {
    walls = mesh_from_vtp(read_triangles_vtp(static_path));
    grow_box(lo, hi, walls->vertices_m);
  }
  grow_box(lo, hi, sp.centres_m);
  if (lo[0] > hi[0]) {  // an empty frame with no surfaces: a unit box at the origin
    lo = {-0.05, -0.05, -0.05};
    hi = {0.05, 0.05, 0.05};
  }

  Vec3 direction, up;
  std::string view_name;
  switch (options.view) {
    case SnapshotView::side:
      direction = {0.0, 1.0, 0.0};  // from −y, the axis running left to right, gravity down
      up = {0.0, 0.0, 1.0};
      view_name = "side";
      break;
    case SnapshotView::top:
      direction = {0.0, 0.0, -1.0};  // from above
      up = {0.0, 1.0, 0.0};
      view_name = "top";
      break;
    case SnapshotView::iso:
      direction = {0.35, 1.0, -0.75};  // from the front, a little from the inlet end and from above
      up = {0.0, 0.0, 1.0};
      view_name = "iso";
      break;
  }
  const double aspect = static_cast<double>(options.width_px) / static_cast<double>(std::max(1, options.height_px));
  // leave the right-hand 16 % of the picture to the colour bar: fit the box into the rest
  scene.camera = camera_fitting_box(lo, hi, direction, up, 0.84 * aspect, 30.0);
  {
    const double d = norm(sub(scene.camera.focal_point_m, scene.camera.position_m));
    const double half_width = d * std::tan(15.0 * kPi / 180.0) * aspect;
    Vec3 right = cross(scale(direction, 1.0 / norm(direction)), scene.camera.view_up);
    right = scale(right, 1.0 / norm(right));
    const Vec3 shift = scale(right, 0.16 * half_width);  // moving the camera right moves the scene left
    scene.camera.position_m = add(scene.camera.position_m, shift);
    scene.camera.focal_point_m = add(scene.camera.focal_point_m, shift);
  }

  if (screw) {
    screw->colour = {0.55, 0.58, 0.62};  // steel
    screw->opacity = 1.0;
    scene.meshes.push_back(*screw);
  }
  if (walls) {
    // The half of the tube (and of the hopper) facing the camera is cut away by the plane through the axis whose
    // normal points to the camera (across the axis); it is drawn faintly so that its outline stays visible.
    Vec3 towards_camera = scale(direction, -1.0);
    towards_camera[0] = 0.0;  // across the axis (+x)
    if (norm(towards_camera) < 1e-9) towards_camera = {0.0, -1.0, 0.0};
    MeshSurface back = *walls;
    back.colour = {0.78, 0.80, 0.84};
    back.opacity = 1.0;
    back.cut_away = CutPlane{{0.0, 0.0, 0.0}, towards_camera};
    MeshSurface front = *walls;
    front.colour = {0.70, 0.74, 0.80};
    front.opacity = 0.12;
    front.cut_away = CutPlane{{0.0, 0.0, 0.0}, scale(towards_camera, -1.0)};
    scene.meshes.push_back(back);
    scene.meshes.push_back(front);
  }

  scene.title = options.title;
  if (scene.title.empty()) {
    std::string name = fs::absolute(run_dir).lexically_normal().filename().string();
    if (name.empty()) name = fs::absolute(run_dir).lexically_normal().parent_path().filename().string();
    scene.title = name + " - frame " + std::to_string(info.frame.index) +
                  (info.frame.time_s >= 0.0 ? ", t = " + short_number(info.frame.time_s) + " s" : std::string()) +
                  ", " + std::to_string(n) + " particles coloured by axial velocity v_x, " + view_name + " view";
  }
  render_png(scene, png_path);
  info.particles = n;
  info.velocity_limit_m_s = std::max(std::abs(range.low), std::abs(range.high));
  info.velocity_min_m_s = range.low;
  info.velocity_max_m_s = range.high;
  info.png = png_path;
  return info;
}

}  // namespace auger::io

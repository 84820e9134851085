#pragma once
// Rendered PNG snapshots with VTK (OpenGL2, offscreen) on a headless machine.
//
// Debian 12's VTK 9.1 is built for X11 only (no EGL, no OSMesa render window), so rendering needs an X server.
// When DISPLAY names no reachable server, ensure_render_display() starts a private Xvfb (Debian package `xvfb`,
// drawing with Mesa's llvmpipe from `libgl1-mesa-dri`) on a free display number (Xvfb -displayfd), points this
// process's DISPLAY at it and stops it at exit; the server also dies with this process (PR_SET_PDEATHSIG).
#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace auger::io {

using Vec3 = std::array<double, 3>;
using Rgb = std::array<double, 3>;  ///< red, green, blue in [0, 1]

/// Spheres drawn as glyphs (a sphere source scaled by each radius), coloured by one scalar per sphere through a
/// diverging blue–white–red map over [scalar_min, scalar_max] (values outside are clamped to the end colours),
/// or all in `uniform_colour` when `scalar` is empty.
struct SphereSet {
  std::vector<Vec3> centres_m;
  std::vector<double> radii_m;
  std::vector<double> scalar;        ///< empty, or one value per sphere
  std::string scalar_title;          ///< colour-bar title, e.g. "axial velocity [m/s]"
  double scalar_min = -1.0, scalar_max = 1.0;
  Rgb uniform_colour{0.85, 0.65, 0.3};
};

/// A cutting plane: triangles whose centroid lies on the side `normal` points to are left out (a cut-away view).
struct CutPlane {
  Vec3 point_m{0, 0, 0};
  Vec3 normal{0, 0, 1};
};

/// A triangle surface in one colour. Normals are computed (smooth shading up to a 45° feature angle).
struct MeshSurface {
  std::vector<Vec3> vertices_m;
  std::vector<std::array<std::size_t, 3>> triangles;
  Rgb colour{0.6, 0.6, 0.65};
  double opacity = 1.0;               ///< 1 opaque, below 1 translucent (depth peeling)
  std::optional<CutPlane> cut_away;   ///< drop the triangles in front of this plane
};

/// A perspective camera; view_angle_deg is the full vertical opening angle (VTK's ViewAngle).
struct Camera {
  Vec3 position_m{0, 0, 1};
  Vec3 focal_point_m{0, 0, 0};
  Vec3 view_up{0, 1, 0};
  double view_angle_deg = 30.0;
};

struct SnapshotScene {
  SphereSet spheres;
  std::vector<MeshSurface> meshes;
  Camera camera;
  int width_px = 1200, height_px = 700;
  std::string title;                  ///< one line at the top; empty: none
  Rgb background{1.0, 1.0, 1.0};
  bool colour_bar = true;             ///< drawn when the spheres carry a scalar
  int sphere_resolution = 16;         ///< glyph tessellation (theta and phi segments)
};

/// The colour the sphere map gives to `value` over [min, max] (what render_png draws before lighting).
Rgb diverging_colour(double value, double min, double max);

/// A camera looking along `view_direction` (from the camera towards the box) at the centre of the axis-aligned box
/// [box_min, box_max], far enough that the whole box fits the picture of aspect width/height.
Camera camera_fitting_box(const Vec3& box_min, const Vec3& box_max, const Vec3& view_direction, const Vec3& view_up,
                          double aspect_width_over_height, double view_angle_deg = 30.0);

/// Makes sure an X display is usable for rendering and returns its name (e.g. ":3"): DISPLAY if it reaches a
/// server, otherwise a private Xvfb started once per process. Throws IoError naming the package to install when
/// Xvfb is missing or does not start.
std::string ensure_render_display();

/// Renders `scene` offscreen and writes the PNG atomically (temporary file beside it, then rename). Calls from
/// several threads are serialised (1-2 s of CPU for a 1200 x 700 picture with Mesa's llvmpipe). Throws
/// InputError for an inconsistent scene (sizes, indices, non-finite values), IoError when no display can be had
/// or the file cannot be written.
void render_png(const SnapshotScene& scene, const std::filesystem::path& png_path);

/// An RGB image read back from a PNG (for tests and checks): row 0 is the BOTTOM row, as VTK stores images.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  ///< 3 bytes per pixel, row-major from the bottom row
  std::array<int, 3> at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x));
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};
/// Reads a PNG with VTK's PNG reader (alpha dropped, grey expanded). Throws IoError when missing or unreadable.
RgbImage read_png(const std::filesystem::path& png_path);

// ---- snapshots of a conveyor run written by `auger dem run --vtk-every N --out DIR` ----------------------------

/// One frame of DIR/vtk: particles_NNNNN.vtp and screw_NNNNN.vtp (time from DIR/conveyor.pvd when listed there).
struct RunFrame {
  std::size_t index = 0;
  double time_s = -1.0;  ///< negative: unknown
  std::filesystem::path particles, screw;
};
/// The frames of a run folder, by index. Throws InputError when DIR/vtk is missing or holds no frame (the fix says
/// how to write one).
std::vector<RunFrame> list_run_frames(const std::filesystem::path& run_dir);

enum class SnapshotView { side, top, iso };

struct RunSnapshotOptions {
  std::optional<std::size_t> frame;   ///< empty: the last frame
  int width_px = 1200, height_px = 700;
  SnapshotView view = SnapshotView::iso;
  std::string title;                  ///< empty: "<run folder> — frame N, t = T s"
  /// Colour range of the axial velocity [m/s], [-limit, +limit]; empty: from the data's 2nd and 98th percentiles,
  /// symmetric about 0 when the powder moves both ways (back-flow), else 0 .. the dominant side (at least 1 mm/s).
  std::optional<double> velocity_limit_m_s;
};

struct RunSnapshotInfo {
  RunFrame frame;
  std::size_t particles = 0;
  double velocity_min_m_s = 0, velocity_max_m_s = 0;  ///< the colour range used [m/s]
  double velocity_limit_m_s = 0;      ///< max(|min|, |max|)
  std::filesystem::path png;
};

/// Renders one frame of a conveyor run: spheres coloured by axial velocity v_x (the screw axis is +x), the screw
/// opaque, the tube, end plate and hopper (vtk/static.vtp) cut away on the camera's side and drawn translucent.
/// Throws InputError when the folder has no frames or `frame` is out of range, IoError as render_png.
RunSnapshotInfo render_run_snapshot(const std::filesystem::path& run_dir, const std::filesystem::path& png_path,
                                    const RunSnapshotOptions& options = {});

}  // namespace auger::io

// `auger dem snapshot RUN_DIR`: a rendered PNG of one VTK frame of a conveyor run (particles coloured by axial
// velocity, the screw, the tube cut away), drawn offscreen with VTK; starts a private Xvfb when there is no display.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/core/text.hpp"
#include "auger/io/vtk_render.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

struct DemSnapshotCliOptions {
  std::string run_dir;
  std::string frame = "last";
  std::string out;  // default: RUN_DIR/snapshot.png
  int width = 1200, height = 700;
  std::string view = "iso";
  double velocity_limit = 0.0;  // 0: automatic
  std::string title;
  std::string format = "text";
};

std::string short_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

void run_snapshot(const DemSnapshotCliOptions& o) {
  io::RunSnapshotOptions opts;
  if (o.frame != "last") {
    double value = 0.0;
    if (!parse_finite_double(o.frame, value) || value < 0.0 || value != static_cast<double>(static_cast<long long>(value)))
      throw InputError("--frame " + o.frame, "a frame is 'last' or a frame number 0, 1, 2, ...",
                       "e.g. --frame last or --frame 3");
    opts.frame = static_cast<std::size_t>(value);
  }
  opts.width_px = o.width;
  opts.height_px = o.height;
  opts.view = o.view == "side" ? io::SnapshotView::side : o.view == "top" ? io::SnapshotView::top : io::SnapshotView::iso;
  if (o.velocity_limit > 0.0) opts.velocity_limit_m_s = o.velocity_limit;
  opts.title = o.title;
  const std::filesystem::path png =
      o.out.empty() ? std::filesystem::path(o.run_dir) / "snapshot.png" : std::filesystem::path(o.out);
  progress("dem snapshot: rendering " + std::string(o.frame == "last" ? "the last frame" : "frame " + o.frame) + " of " +
           o.run_dir);
  const io::RunSnapshotInfo info = io::render_run_snapshot(o.run_dir, png, opts);
  io::Json j;
  j["png"] = info.png.string();
  j["run_dir"] = o.run_dir;
  j["frame"] = info.frame.index;
  j["time_s"] = info.frame.time_s >= 0.0 ? io::Json(info.frame.time_s) : io::Json(nullptr);
  j["particles"] = info.particles;
  j["velocity_limit_m_s"] = info.velocity_limit_m_s;
  j["velocity_min_m_s"] = info.velocity_min_m_s;
  j["velocity_max_m_s"] = info.velocity_max_m_s;
  j["view"] = o.view;
  j["width_px"] = o.width;
  j["height_px"] = o.height;
  std::ostringstream t;
  t << "wrote " << info.png.string() << ": frame " << info.frame.index;
  if (info.frame.time_s >= 0.0) t << " (t = " << short_number(info.frame.time_s) << " s)";
  t << ", " << info.particles << " particles coloured by axial velocity from " << short_number(info.velocity_min_m_s)
    << " to " << short_number(info.velocity_max_m_s) << " m/s, " << o.view << " view, " << o.width << " x " << o.height << " px\n";
  OutputOptions out;
  out.format = o.format;
  emit(out, t.str(), j);
}

// After `auger dem run|density` (order 60), so that the dem group exists with its description.
const CommandRegistrar reg(61, [](CLI::App& app) {
  CLI::App* dem = subcommand_group(app, "dem", "DEM screw-conveyor experiment and bulk-density calibration");
  auto o = std::make_shared<DemSnapshotCliOptions>();
  CLI::App* cmd = dem->add_subcommand(
      "snapshot",
      "Render a PNG of one VTK frame of a run folder (auger dem run CASE --out DIR --vtk-every N): particles "
      "coloured by axial velocity, the screw, the tube cut away. Needs no display: starts a private Xvfb "
      "(Debian package xvfb) when DISPLAY is unset");
  cmd->add_option("run_dir", o->run_dir, "run folder written by auger dem run --out DIR --vtk-every N")->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--frame", o->frame, "'last' or a frame number (vtk/particles_NNNNN.vtp)")->capture_default_str();
  cmd->add_option("--out", o->out, "PNG file to write (default: RUN_DIR/snapshot.png)");
  cmd->add_option("--width", o->width, "picture width [px]")->check(CLI::Range(64, 8192))->capture_default_str();
  cmd->add_option("--height", o->height, "picture height [px]")->check(CLI::Range(64, 8192))->capture_default_str();
  cmd->add_option("--view", o->view, "camera: side (from -y), top (from +z) or iso (oblique, from the front above)")
      ->check(CLI::IsMember({"side", "top", "iso"}))->capture_default_str();
  cmd->add_option("--velocity-limit", o->velocity_limit,
                  "colour range [-V, +V] of the axial velocity [m/s] (default: the 98th percentile of |v_x|)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--title", o->title, "title line (default: run folder, frame, time, particle count, view)");
  cmd->add_option("--format", o->format, "text or json on standard output")
      ->check(CLI::IsMember({"text", "json"}))->capture_default_str();
  cmd->callback([o] { run_snapshot(*o); });
});

}  // namespace

}  // namespace auger::cli

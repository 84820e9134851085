// `auger dem export-stl CASE`: the case's screw (flight with its thickness, shaft) and tube as ASCII STL files at
// a stated chord tolerance, and the case's values another DEM code needs to run the same workload (export.json:
// the input of validation/benchmarks/screw_liggghts/run_vs_liggghts.sh).
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/dem/contact/registry.hpp"
#include "auger/dem/conveyor.hpp"
#include "auger/dem/screw_surface.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/json.hpp"
#include "auger/io/stl_writer.hpp"
#include "auger/pipeline/dem_case.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

struct DemExportStlCliOptions {
  std::string card;
  std::string out = "stl";
  double chord_tolerance_m = 1e-4;
  double time_s = 0.0;
  std::vector<std::string> sets;
  std::string format = "text";
};

std::size_t write_mesh(const std::filesystem::path& path, const std::string& name, const dem::TriangleMesh& mesh) {
  std::vector<double> xyz;
  xyz.reserve(3 * mesh.vertices.size());
  for (const auto& v : mesh.vertices) xyz.insert(xyz.end(), {v.x, v.y, v.z});
  io::write_ascii_stl(path, name, xyz, mesh.triangles);
  return mesh.triangles.size();
}

io::Json material_json(const dem::Material& m) {
  io::Json j;
  j["name"] = m.name;
  j["density_kg_m3"] = m.density_kg_m3;
  j["youngs_modulus_pa"] = m.youngs_modulus_pa;
  j["poisson_ratio"] = m.poisson_ratio;
  return j;
}

io::Json interaction_json(const dem::InteractionProperties& p) {
  io::Json j;
  j["restitution"] = p.restitution;
  j["friction"] = p.friction;
  j["rolling_friction"] = p.rolling_friction;
  j["surface_energy_j_m2"] = p.surface_energy_j_m2;
  return j;
}

void run_export(const DemExportStlCliOptions& o) {
  pipeline::CardOverrides overrides;
  for (const auto& s : o.sets) overrides.push_back(pipeline::parse_override(s));
  const pipeline::DemCase c = pipeline::load_dem_case(o.card, overrides);
  const dem::ConveyorCase& cc = c.conveyor;
  if (!(o.time_s >= 0.0) || !std::isfinite(o.time_s))
    throw InputError("--time-s " + std::to_string(o.time_s), "the screw's time must be finite and >= 0",
                     "give the simulated time of the particle state the meshes go with, e.g. 0 or 0.3");
  // The screw as the driver builds it (periodic: one lead and a little more beyond the domain on both sides),
  // at its angle after --time-s of rotation from angle 0.
  const dem::HelicoidGeometry geometry = dem::conveyor_screw_geometry(cc);
  const double signed_rpm = dem::conveyor_signed_speed_rpm(cc);
  dem::HelicoidScrew screw(geometry, signed_rpm);
  screw.set_time(o.time_s);
  const bool periodic = cc.mode == dem::ConveyorMode::periodic;
  const double period_m = periodic ? cc.periodic_pitches * cc.screw.pitch_m : 0.0;
  dem::TubeSurface tube;
  tube.axis_origin = {0.0, 0.0, 0.0};
  tube.axis = {1.0, 0.0, 0.0};
  tube.reference_direction = {0.0, 0.0, 1.0};  // the inlet window opens upwards (+z)
  tube.radius_m = 0.5 * cc.tube_inner_diameter_m;
  if (periodic) {
    tube.axial_min_m = geometry.flight_start_m;  // the driver's tube spans the extended screw
    tube.axial_max_m = geometry.flight_end_m;
  } else {
    tube.axial_min_m = cc.tube_start_m;
    tube.axial_max_m = cc.tube_end_m;
    tube.half_window_rad = std::asin(std::min(1.0, 0.5 * cc.hopper.width_m / tube.radius_m));
    tube.window_min_m = cc.tube_start_m;
    tube.window_max_m = cc.tube_start_m + cc.feed_length_m;
  }
  // Periodic: one period of a grid that repeats every period, the triangles kept by centroid in [0, L) (LIGGGHTS
  // keeps mesh elements by centroid inside the box and images them across its periodic boundaries).
  tube.period_m = period_m;
  dem::TriangleMesh screw_mesh = dem::triangulate_screw(screw, o.chord_tolerance_m, period_m);
  dem::TriangleMesh tube_mesh = dem::triangulate_tube(tube, o.chord_tolerance_m);
  if (periodic) {
    screw_mesh = dem::keep_one_period(screw_mesh, tube.axis_origin, tube.axis, period_m);
    tube_mesh = dem::keep_one_period(tube_mesh, tube.axis_origin, tube.axis, period_m);
  }

  const std::filesystem::path dir(o.out);
  io::ensure_writable_directory(dir);
  const std::size_t screw_facets = write_mesh(dir / "screw.stl", "screw", screw_mesh);
  const std::size_t tube_facets = write_mesh(dir / "tube.stl", "tube", tube_mesh);

  io::Json j;
  j["case"] = c.name;
  j["mode"] = periodic ? "periodic" : "full";
  j["overrides"] = pipeline::overrides_text(c.overrides);
  j["chord_tolerance_m"] = o.chord_tolerance_m;
  j["time_s"] = o.time_s;
  j["screw_stl"] = (dir / "screw.stl").string();
  j["tube_stl"] = (dir / "tube.stl").string();
  j["screw_facets"] = screw_facets;
  j["tube_facets"] = tube_facets;
  j["axis"] = io::Json::array({1.0, 0.0, 0.0});
  j["screw_angle_rad"] = screw.angle_rad();
  j["signed_speed_rpm"] = signed_rpm;
  j["omega_rad_s"] = screw.omega_rad_s();
  j["screw_axial_min_m"] = geometry.flight_start_m;
  j["screw_axial_max_m"] = geometry.flight_end_m;
  j["tube_radius_m"] = tube.radius_m;
  j["period_m"] = period_m;
  j["particle_radius_min_m"] = cc.particles.radius_min_m;
  j["particle_radius_max_m"] = cc.particles.radius_max_m;
  j["particle_material"] = material_json(cc.particles.material);
  j["wall_material"] = material_json(cc.contacts.wall_material);
  j["particle_particle"] = interaction_json(cc.contacts.particle_particle);
  j["particle_wall"] = interaction_json(cc.contacts.particle_wall);
  j["normal_law"] = std::string(dem::contact::law_name(cc.contacts.model.normal));
  j["rolling_law"] = std::string(dem::contact::law_name(cc.contacts.model.rolling));
  j["time_step_s"] = cc.time_step_s;  // 0: automatic (the run's time_step_s says which)
  j["rayleigh_fraction"] = cc.rayleigh_fraction;
  io::write_json(dir / "export.json", j);

  std::ostringstream t;
  t << "wrote " << (dir / "screw.stl").string() << " (" << screw_facets << " facets: flight and shaft at "
    << screw.angle_rad() << " rad), " << (dir / "tube.stl").string() << " (" << tube_facets << " facets) and "
    << (dir / "export.json").string() << ", chord tolerance " << o.chord_tolerance_m << " m\n";
  OutputOptions out;
  out.format = o.format;
  emit(out, t.str(), j);
}

// After `auger dem run|density` (order 60), so that the dem group exists with its description.
const CommandRegistrar reg(62, [](CLI::App& app) {
  CLI::App* dem = subcommand_group(app, "dem", "DEM screw-conveyor experiment and bulk-density calibration");
  auto o = std::make_shared<DemExportStlCliOptions>();
  CLI::App* cmd = dem->add_subcommand(
      "export-stl",
      "Write the case's screw (flight with its thickness, shaft) and tube as ASCII STL at a chord tolerance (every "
      "vertex on the analytic surface, every triangle within the tolerance, normals out of the solid), with "
      "export.json: the case's materials, contact coefficients, laws and screw speed (for another DEM code, e.g. "
      "validation/benchmarks/screw_liggghts/run_vs_liggghts.sh). A periodic case gets one period [0, L) of a "
      "grid that repeats every period (triangles kept by centroid), to tile a periodic box");
  cmd->add_option("case", o->card, "case card (models/cases/*.toml)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output directory (screw.stl, tube.stl, export.json)")->capture_default_str();
  cmd->add_option("--chord-tolerance", o->chord_tolerance_m,
                  "largest distance of a triangle's points from the analytic surface [m]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--time-s", o->time_s,
                  "simulated time whose screw angle the screw mesh has (angle = speed x time from angle 0)")
      ->capture_default_str();
  cmd->add_option("--set", o->sets, "KEY=VALUE card override (repeatable), as in auger dem run");
  cmd->add_option("--format", o->format, "text or json on standard output")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  cmd->callback([o] { run_export(*o); });
});

}  // namespace

}  // namespace auger::cli

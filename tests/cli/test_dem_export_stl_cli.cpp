// End-to-end `auger dem export-stl`: the slice case's screw and tube files parse as STL with the facet counts the
// JSON reports, the screw's vertices lie on the case's analytic screw, export.json carries the case's values;
// a bad case card is an input error (exit 2) naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "auger/dem/conveyor.hpp"
#include "auger/dem/helicoid.hpp"
#include "auger/io/stl_writer.hpp"
#include "cli_runner.hpp"

using namespace auger::test;
namespace fs = std::filesystem;

namespace {
const std::string cases = std::string(AUGER_SOURCE_DIR) + "/models/cases/";
}

TEST(DemExportStlCli, HelpNamesTheOptions) {
  const auto h = run_auger("dem export-stl --help");
  EXPECT_EQ(h.exit_code, 0);
  for (const char* opt : {"--out", "--chord-tolerance", "--time-s", "--set", "--format"})
    EXPECT_NE(h.out.find(opt), std::string::npos) << opt;
}

TEST(DemExportStlCli, SliceScrewAndTubeParseAndLieOnTheCase) {
  const auto dir = scratch_dir("export_stl");
  const auto r = run_auger("dem export-stl " + cases + "study_flood_slice.toml --out " + dir.string() +
                           " --chord-tolerance 3e-4 --time-s 0.15 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto screw = auger::io::read_ascii_stl(dir / "screw.stl");
  const auto tube = auger::io::read_ascii_stl(dir / "tube.stl");
  EXPECT_EQ(screw.facets.size(), j["screw_facets"].get<std::size_t>());
  EXPECT_EQ(tube.facets.size(), j["tube_facets"].get<std::size_t>());
  EXPECT_GT(screw.facets.size(), 1000u);
  EXPECT_TRUE(fs::exists(dir / "export.json"));
  EXPECT_EQ(j["mode"], "periodic");
  EXPECT_DOUBLE_EQ(j["period_m"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j["tube_radius_m"].get<double>(), 0.065);
  EXPECT_DOUBLE_EQ(j["particle_particle"]["friction"].get<double>(), 0.437);
  EXPECT_EQ(j["rolling_law"], "constant_torque");
  // The angle after 0.15 s at the signed speed; the screw's vertices on that screw (flight and shaft solids;
  // the union's distance is 0 on the surface or negative where a shaft vertex lies under the flight root).
  const double omega = j["omega_rad_s"].get<double>();
  EXPECT_NEAR(j["screw_angle_rad"].get<double>(), omega * 0.15, 1e-12);
  auger::dem::HelicoidGeometry g = auger::dem::HelicoidGeometry::study_conveyor();
  g.flight_start_m = j["screw_axial_min_m"].get<double>();
  g.flight_end_m = j["screw_axial_max_m"].get<double>();
  g.shaft_start_m = g.flight_start_m;
  g.shaft_end_m = g.flight_end_m;
  g.shaft_end_caps = false;
  auger::dem::HelicoidScrew analytic(g, j["signed_speed_rpm"].get<double>());
  analytic.set_time(0.15);
  double worst = 0.0;
  for (const auto& f : screw.facets) {
    for (const auto& v : f.vertex) {
      const auger::dem::Vec3 q{v[0], v[1], v[2]};
      const double d = std::min(std::abs(analytic.closest_point_shaft(q).signed_distance),
                                std::abs(analytic.closest_point_flight(q, false).signed_distance));
      worst = std::max(worst, d);
    }
  }
  EXPECT_LT(worst, 1e-12);
  for (const auto& f : tube.facets) {
    for (const auto& v : f.vertex) EXPECT_NEAR(std::hypot(v[1], v[2]), 0.065, 1e-15);
  }
  // One period: every facet's centroid inside [0, 0.1) along the axis (LIGGGHTS drops the others).
  for (const auto* solid : {&screw, &tube}) {
    for (const auto& f : solid->facets) {
      const double x = (f.vertex[0][0] + f.vertex[1][0] + f.vertex[2][0]) / 3.0;
      EXPECT_GE(x, 0.0);
      EXPECT_LT(x, 0.1);
    }
  }
}

TEST(DemExportStlCli, BadCaseIsAnInputError) {
  const auto dir = scratch_dir("export_stl_bad");
  const auto card =
      write_text(dir / "bad.toml", "name = \"bad\"\nmode = \"periodic\"\ngeometry = \"" + cases +
                                       "../geometries/study_conveyor.toml\"\nmaterial = \"" + cases +
                                       "../materials/wheat_flour_cg3mm.toml\"\n[periodic]\nfill_levle = 0.5\n");
  const auto r = run_auger("dem export-stl " + card.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("fill_levle"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "screw.stl"));
  const auto t = run_auger("dem export-stl " + cases + "study_flood_slice.toml --chord-tolerance 0 --out " +
                           (dir / "out").string());
  EXPECT_EQ(t.exit_code, 2) << t.err;
}

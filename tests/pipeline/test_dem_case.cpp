// DEM case cards: loading the shipped cards, the study geometry card's values in the case, errors for bad cards,
// a tiny periodic run writing its record (JSON + CSV), VTK frames and .pvd, and nothing left on failure.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "auger/core/error.hpp"
#include "auger/core/progress.hpp"
#include "auger/io/csv.hpp"
#include "auger/io/vtk_writer.hpp"
#include "auger/pipeline/dem_case.hpp"

using namespace auger;
namespace fs = std::filesystem;

namespace {
const fs::path models = fs::path(AUGER_SOURCE_DIR) / "models";

fs::path scratch(const std::string& name) {
  auto d = fs::temp_directory_path() / ("auger_dem_case_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
}  // namespace

TEST(DemCase, ShippedCardsLoadWithTheStudyGeometry) {
  for (const char* card : {"study_periodic", "study_full", "tiny_periodic", "tiny_full"}) {
    SCOPED_TRACE(card);
    const auto c = pipeline::load_dem_case(models / "cases" / (std::string(card) + ".toml"));
    EXPECT_EQ(c.name, card);
    // The study's conveyor (models/geometries/study_conveyor.toml): pitch 0.1, shaft 0.035, flight 0.12, tube 0.13.
    EXPECT_DOUBLE_EQ(c.conveyor.screw.pitch_m, 0.1);
    EXPECT_DOUBLE_EQ(c.conveyor.screw.shaft_diameter_m, 0.035);
    EXPECT_DOUBLE_EQ(c.conveyor.screw.flight_outer_diameter_m, 0.12);
    EXPECT_DOUBLE_EQ(c.conveyor.tube_inner_diameter_m, 0.13);
  }
  const auto full = pipeline::load_dem_case(models / "cases" / "study_full.toml");
  EXPECT_DOUBLE_EQ(full.conveyor.feed_length_m, 0.1);  // shortened: docs/conveyor.md "Scale and stiffness"
  EXPECT_DOUBLE_EQ(full.conveyor.tube_end_m, 0.3);
  EXPECT_DOUBLE_EQ(full.conveyor.speed_rpm, 100.0);  // the geometry card's calibration speed
  EXPECT_DOUBLE_EQ(full.target_bulk_density_kg_m3, 500.13);
  EXPECT_DOUBLE_EQ(full.density.container_radius_m, 0.1);
  EXPECT_EQ(full.conveyor.contacts.model.normal, dem::NormalLaw::jkr);
  // Scale choice (docs/conveyor.md "Scale and stiffness"): the periodic default's spheres pass the 5 mm flight-tube
  // clearance, the full default's do not; both keep the study's density, Poisson ratio and optimum coefficients.
  const auto slice = pipeline::load_dem_case(models / "cases" / "study_periodic.toml");
  const double clearance = 0.5 * (slice.conveyor.tube_inner_diameter_m - slice.conveyor.screw.flight_outer_diameter_m);
  EXPECT_LT(2.0 * slice.conveyor.particles.radius_max_m, clearance);
  EXPECT_GT(2.0 * full.conveyor.particles.radius_min_m, clearance);
  for (const auto* c : {&slice, &full}) {
    EXPECT_DOUBLE_EQ(c->conveyor.particles.material.density_kg_m3, 1320.0);
    EXPECT_DOUBLE_EQ(c->conveyor.particles.material.poisson_ratio, 0.25);
    EXPECT_DOUBLE_EQ(c->conveyor.contacts.particle_particle.friction, 0.437);
    EXPECT_DOUBLE_EQ(c->conveyor.contacts.particle_wall.friction, 0.609);
    EXPECT_DOUBLE_EQ(c->conveyor.contacts.particle_particle.surface_energy_j_m2, 0.364);
    EXPECT_DOUBLE_EQ(c->conveyor.bulk_density_kg_m3, 500.13);
  }
  const auto tiny = pipeline::load_dem_case(models / "cases" / "tiny_full.toml");
  EXPECT_DOUBLE_EQ(tiny.conveyor.tube_end_m, 0.2);
  EXPECT_DOUBLE_EQ(tiny.conveyor.screw.flight_end_m, 0.2);
}

TEST(DemCase, BadCardsNameFileKeyAndValue) {
  const auto dir = scratch("bad");
  const std::string head = "name = \"x\"\nmode = \"periodic\"\ngeometry = \"" +
                           (models / "geometries" / "study_conveyor.toml").string() + "\"\nmaterial = \"" +
                           (models / "materials" / "test_coarse_spheres.toml").string() + "\"\n";
  auto expect_error = [&](const std::string& text, const std::string& needle) {
    write(dir / "c.toml", text);
    try {
      pipeline::load_dem_case(dir / "c.toml");
      ADD_FAILURE() << "expected InputError containing " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(head + "[periodic]\nfil_level = 0.3\n", "fill_level");        // did-you-mean
  expect_error(head + "[periodic]\nfill_level = 3.0\n", "fill_level");       // range
  expect_error(head + "[operation]\nspeed_rpm = 500.0\n", "speed_rpm");      // outside the machine's range
  expect_error("name = \"x\"\nmode = \"periodic\"\ngeometry = \"nope.toml\"\nmaterial = \"m.toml\"\n", "nope.toml");
  expect_error("name = \"x\"\nmode = \"sideways\"\ngeometry = \"a\"\nmaterial = \"b\"\n", "mode");
}

TEST(DemCase, TinyPeriodicRunWritesRecordFramesAndCollection) {
  auto c = pipeline::load_dem_case(models / "cases" / "tiny_periodic.toml");
  c.conveyor.duration_s = 0.1;
  const auto dir = scratch("run");
  pipeline::DemRunOptions o;
  o.out_dir = dir;
  o.vtk_every = 1;
  struct Stages : auger::ProgressSink {
    std::vector<auger::ProgressReport> reports;
    void report(const auger::ProgressReport& r) override { reports.push_back(r); }
    void message(const std::string&) override {}
  } stages;
  o.progress_sink = &stages;
  const auto out = pipeline::run_dem_case(c, o);
  // the fill in spheres, then the run in simulated seconds from 0 to run.duration_s
  ASSERT_GE(stages.reports.size(), 3u);
  EXPECT_EQ(stages.reports.front().stage, "fill");
  EXPECT_EQ(stages.reports.back().stage, "run");
  EXPECT_TRUE(stages.reports.back().finished);
  EXPECT_DOUBLE_EQ(stages.reports.back().done, 0.1);
  EXPECT_EQ(stages.reports.back().unit, "s");
  bool fill_finished = false;
  for (const auto& r : stages.reports) {
    if (r.stage != "fill" || !r.finished) continue;
    fill_finished = true;
    EXPECT_DOUBLE_EQ(r.done, static_cast<double>(out.result.ledger.inserted_count())) << "spheres placed";
  }
  EXPECT_TRUE(fill_finished);
  ASSERT_TRUE(fs::exists(dir / "run.json"));
  ASSERT_TRUE(fs::exists(dir / "run.csv"));
  ASSERT_TRUE(fs::exists(dir / "samples.csv"));
  ASSERT_TRUE(fs::exists(dir / "conveyor.pvd"));
  ASSERT_TRUE(fs::exists(dir / "vtk" / "static.vtp"));
  // The CSV record has the calibration columns and the case's parameters, and round-trips the numbers.
  const auto table = io::read_csv(dir / "run.csv");
  for (const char* col : {"rpm", "mass_flow_kg_s", "mass_flow_ci_kg_s", "fill_ratio", "axial_velocity_m_s",
                          "backflow_kg_s", "torque_Nm", "power_W", "friction_pp", "friction_pw",
                          "surface_energy_pp_j_m2", "restitution_pp", "rolling_friction_pp"}) {
    SCOPED_TRACE(col);
    const auto v = table.numeric_column(col);
    ASSERT_EQ(v.size(), 1u);
    EXPECT_DOUBLE_EQ(v[0], out.record.value(col));
  }
  EXPECT_DOUBLE_EQ(table.numeric_column("rpm")[0], 150.0);
  // One particle frame per output step: positions, radius, velocity and id of every sphere.
  const auto frame = io::read_vtp(dir / "vtk" / "particles_00000.vtp");
  EXPECT_EQ(frame.xyz.size(), 3u * static_cast<std::size_t>(out.result.in_system_count));
  ASSERT_EQ(frame.fields.size(), 3u);
  EXPECT_EQ(frame.fields[0].name, "radius");
  EXPECT_EQ(frame.fields[1].name, "velocity");
  EXPECT_EQ(frame.fields[2].name, "id");
  EXPECT_GT(io::read_vtp(dir / "vtk" / "screw_00000.vtp").n_triangles, 100u);
  // No staging directory left behind.
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename().string().rfind(".staging", 0), std::string::npos);
}

TEST(DemCase, FailedRunLeavesNothingHalfWritten) {
  auto c = pipeline::load_dem_case(models / "cases" / "tiny_periodic.toml");
  c.conveyor.duration_s = 0.05;
  c.conveyor.time_step_s = 1.0;  // unstable fixed step: the engine refuses it after the first frame
  const auto dir = scratch("fail");
  pipeline::DemRunOptions o;
  o.out_dir = dir;
  o.vtk_every = 1;
  EXPECT_THROW(pipeline::run_dem_case(c, o), Error);
  EXPECT_TRUE(fs::is_empty(dir)) << "left files behind";
}

namespace {
// The InputError message of `f`, or "" when it does not throw one.
template <class F>
std::string input_error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}
}  // namespace

TEST(DemCase, OverridesSetCaseMaterialAndGeometryKeysThroughTheSchema) {
  const fs::path card = models / "cases" / "tiny_periodic.toml";
  const auto base = pipeline::load_dem_case(card);
  auto c = pipeline::load_dem_case(card, {{"particle_particle.friction", "0.3"},
                                          {"particles.density_kg_m3", "1100"},
                                          {"particle_wall.rolling_friction", "0.02"},
                                          {"particle_particle.surface_energy_j_m2", "0.1"},
                                          {"model.normal", "jkr"},
                                          {"run.duration_s", "0.1"},
                                          {"periodic.fill_level", "0.25"},
                                          {"geometry.screw.flight_thickness_m", "0.004"}});
  EXPECT_DOUBLE_EQ(c.conveyor.contacts.particle_particle.friction, 0.3);
  EXPECT_DOUBLE_EQ(c.conveyor.particles.material.density_kg_m3, 1100.0);
  EXPECT_DOUBLE_EQ(c.conveyor.contacts.particle_wall.rolling_friction, 0.02);
  EXPECT_DOUBLE_EQ(c.conveyor.contacts.particle_particle.surface_energy_j_m2, 0.1);
  EXPECT_EQ(c.conveyor.contacts.model.normal, dem::NormalLaw::jkr);
  EXPECT_DOUBLE_EQ(c.conveyor.duration_s, 0.1);
  EXPECT_DOUBLE_EQ(c.conveyor.fill_level, 0.25);
  EXPECT_DOUBLE_EQ(c.conveyor.screw.flight_thickness_m, 0.004);
  // Untouched keys keep the card's values; the density test sees the overridden material too.
  EXPECT_DOUBLE_EQ(c.conveyor.contacts.particle_wall.friction, base.conveyor.contacts.particle_wall.friction);
  EXPECT_DOUBLE_EQ(c.density.particles.material.density_kg_m3, 1100.0);
  EXPECT_EQ(c.overrides.size(), 8u);
  // apply_overrides adds on top of what is there (a later value of the same key wins).
  pipeline::apply_overrides(c, {{"particle_particle.friction", "0.6"}, {"particle_particle.restitution", "0.2"}});
  EXPECT_DOUBLE_EQ(c.conveyor.contacts.particle_particle.friction, 0.6);
  EXPECT_DOUBLE_EQ(c.conveyor.contacts.particle_particle.restitution, 0.2);
  EXPECT_DOUBLE_EQ(c.conveyor.particles.material.density_kg_m3, 1100.0);
  EXPECT_EQ(c.overrides.size(), 10u);
  EXPECT_EQ(pipeline::overrides_text({{"a.b", "1"}, {"c", "x"}}), "a.b=1;c=x");
  const auto kv = pipeline::parse_override(" particle_particle.friction = 0.3 ");
  EXPECT_EQ(kv.first, "particle_particle.friction");
  EXPECT_EQ(kv.second, "0.3");
}

TEST(DemCase, TangentialLawIsChosenInTheMaterialCard) {
  const fs::path card = models / "cases" / "tiny_periodic.toml";
  EXPECT_EQ(pipeline::load_dem_case(card).conveyor.contacts.model.tangential, dem::TangentialLaw::mindlin);
  EXPECT_EQ(pipeline::load_dem_case(card, {{"model.tangential", "mindlin_deresiewicz"}}).conveyor.contacts.model.tangential,
            dem::TangentialLaw::mindlin_deresiewicz);
  EXPECT_EQ(pipeline::load_dem_case(card, {{"model.tangential", "none"}}).conveyor.contacts.model.tangential,
            dem::TangentialLaw::none);
  const std::string e = input_error_of([&] { pipeline::load_dem_case(card, {{"model.tangential", "mindlin_rescale"}}); });
  EXPECT_NE(e.find("mindlin_deresiewicz"), std::string::npos) << e;  // the allowed choices are listed
}

TEST(DemCase, EveryRegisteredLawIsSelectableFromTheMaterialCard) {
  // The schema's choices are the law registry's rows: the break-off rules and own-spin rolling, which no card
  // could select before, parse into the model; a misspelt law is refused with a did-you-mean.
  const fs::path card = models / "cases" / "tiny_periodic.toml";
  EXPECT_EQ(pipeline::load_dem_case(card).conveyor.contacts.model.break_off, dem::JkrBreakOff::displacement_controlled);
  EXPECT_EQ(pipeline::load_dem_case(card, {{"model.break_off", "edem"}}).conveyor.contacts.model.break_off,
            dem::JkrBreakOff::edem);
  EXPECT_EQ(pipeline::load_dem_case(card, {{"model.break_off", "load_controlled"}}).conveyor.contacts.model.break_off,
            dem::JkrBreakOff::load_controlled);
  EXPECT_EQ(pipeline::load_dem_case(card, {{"model.rolling", "own_spin"},
                                            {"particle_particle.rolling_friction", "0.05"},
                                            {"particle_wall.rolling_friction", "0.05"}})
                .conveyor.contacts.model.rolling,
            dem::RollingLaw::own_spin);
  const std::string e = input_error_of([&] { pipeline::load_dem_case(card, {{"model.break_off", "edemm"}}); });
  EXPECT_NE(e.find("did you mean \"edem\""), std::string::npos) << e;
}

TEST(DemCase, BadOverridesAreRefusedWithTheKeyAndTheLimit) {
  const fs::path card = models / "cases" / "tiny_periodic.toml";
  auto load_with = [&](const std::string& key, const std::string& value) {
    return input_error_of([&] { pipeline::load_dem_case(card, {{key, value}}); });
  };
  std::string e = load_with("particle_particle.fricton", "0.3");
  EXPECT_NE(e.find("did you mean 'particle_particle.friction'"), std::string::npos) << e;
  e = load_with("particle_particle.friction", "12");  // schema range [0, 10]
  EXPECT_NE(e.find("particle_particle.friction"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 10]"), std::string::npos) << e;
  e = load_with("particle_particle.restitution", "fast");  // wrong type
  EXPECT_NE(e.find("restitution"), std::string::npos) << e;
  e = load_with("model.normal", "jkrr");  // choices
  EXPECT_NE(e.find("jkr"), std::string::npos) << e;
  e = load_with("operation.speed_rpm", "500");  // the geometry's operating range 60..150 r/min
  EXPECT_NE(e.find("150"), std::string::npos) << e;
  e = input_error_of([] { pipeline::parse_override("friction0.3"); });
  EXPECT_NE(e.find("KEY=VALUE"), std::string::npos) << e;
}

TEST(DemCase, BadConveyorGeometryIsRefusedNamingKeyAndLimit) {
  // Each case of issue 4's "bad input": the message names the key and the limit.
  const fs::path periodic = models / "cases" / "tiny_periodic.toml";
  const fs::path full = models / "cases" / "tiny_full.toml";
  auto error_of = [](const fs::path& card, const pipeline::CardOverrides& o) {
    return input_error_of([&] { pipeline::load_dem_case(card, o); });
  };
  // Screw larger than the tube.
  std::string e = error_of(periodic, {{"screw.flight_outer_diameter_m", "0.14"}});
  EXPECT_NE(e.find("tube.inner_diameter_m"), std::string::npos) << e;
  EXPECT_NE(e.find("clearance"), std::string::npos) << e;
  // Zero clearance.
  e = error_of(periodic, {{"tube.inner_diameter_m", "0.12"}});
  EXPECT_NE(e.find("clearance"), std::string::npos) << e;
  EXPECT_NE(e.find("0.12"), std::string::npos) << e;
  // Hopper outlet missing the tube's inlet opening (wider than the tube).
  e = error_of(full, {{"hopper.width_m", "0.2"}});
  EXPECT_NE(e.find("hopper.width_m"), std::string::npos) << e;
  EXPECT_NE(e.find("0.13"), std::string::npos) << e;
  // Fill level above 1.5 (schema range).
  e = error_of(periodic, {{"periodic.fill_level", "1.7"}});
  EXPECT_NE(e.find("periodic.fill_level"), std::string::npos) << e;
  EXPECT_NE(e.find("1.5]"), std::string::npos) << e;
  // Mass-flow sensor plane (the tube end) inside the feed section or before the tube start.
  e = error_of(full, {{"geometry_override.feed_length_m", "0.3"}});  // tube end 0.2 m
  EXPECT_NE(e.find("feed"), std::string::npos) << e;
  // Shaft thicker than the flight.
  e = error_of(periodic, {{"screw.shaft_diameter_m", "0.125"}});
  EXPECT_NE(e.find("shaft_diameter_m"), std::string::npos) << e;
}

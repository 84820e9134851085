// End-to-end `auger dem impact`: help, the JSON keys of an impact on auger's engine with a real case card, the
// same impact on LAMMPS (skipped without lmp), and the errors: a missing LAMMPS executable and a law LAMMPS cannot
// represent (exit 2, the fix named), a bad --pair.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.hpp"

using namespace auger::test;

namespace {
const std::string flood = std::string(AUGER_SOURCE_DIR) + "/models/cases/study_flood_slice.toml";
// The flood slice's flour with LAMMPS-representable slots (its defaults: displacement-controlled break-off and
// constant-torque rolling, both refused).
const std::string lammps_sets = " --set model.break_off=load_controlled --set model.rolling=epsd";
/// lmp in PATH (the LAMMPS test skips without it).
bool lmp_in_path() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && ::access((dir + "/lmp").c_str(), X_OK) == 0) return true;
  }
  return false;
}
}  // namespace

TEST(DemImpactCli, HelpListsTheOptions) {
  const auto h = run_auger("dem impact --help");
  EXPECT_EQ(h.exit_code, 0);
  for (const char* opt :
       {"--pair", "--speed", "--angle", "--engine", "--set", "--lammps-dir", "--format", "particle-wall"})
    EXPECT_NE(h.out.find(opt), std::string::npos) << opt;
}

TEST(DemImpactCli, ImpactOnAugersEngineWritesEveryKey) {
  const auto r = run_auger("dem impact " + flood + " --pair particle-wall --speed 0.5 --angle 30 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"restitution_normal", "restitution_tangential", "contact_duration_s", "max_overlap_m", "max_force_N",
        "max_tensile_force_N", "stuck", "rebound_spin_rad_s", "closed_form", "contact"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["engine"], "auger");
  EXPECT_FALSE(j["stuck"].get<bool>());
  const double e = j["restitution_normal"].get<double>();
  EXPECT_NEAR(e, 0.5, 0.01);  // the card's particle_wall restitution, no wall adhesion
  EXPECT_GT(j["rebound_spin_rad_s"].get<double>(), 0.0);
  // JKR capture well below the undamped sticking speed (0.028 m/s for this flour): the pair sticks.
  const auto slow = run_auger("dem impact " + flood + " --speed 0.004 --format json");
  ASSERT_EQ(slow.exit_code, 0) << slow.err;
  const auto s = nlohmann::json::parse(slow.out);
  EXPECT_TRUE(s["stuck"].get<bool>());
  EXPECT_TRUE(s["restitution_normal"].is_null());
}

TEST(DemImpactCli, ErrorsNameTheFix) {
  const auto missing =
      run_auger("dem impact " + flood + " --speed 0.5 --engine lammps --lammps lmp-not-installed" + lammps_sets);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("apt-get install lammps"), std::string::npos) << missing.err;
  const auto refused = run_auger("dem impact " + flood + " --speed 0.5 --engine lammps");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("load_controlled"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("study_flood_slice"), std::string::npos) << refused.err;
  const auto bad = run_auger("dem impact " + flood + " --speed 0.5 --pair sphere-cube");
  EXPECT_EQ(bad.exit_code, 2);
}

TEST(DemImpactCli, TheSameImpactOnLammpsAgreesWithAugersEngine) {
  if (!lmp_in_path()) GTEST_SKIP() << "lmp not found in PATH (apt-get install lammps)";
  const std::string args = "dem impact " + flood + " --speed 0.5 --format json" + lammps_sets;
  const auto a = run_auger(args);
  const auto l = run_auger(args + " --engine lammps");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(l.exit_code, 0) << l.err;
  const auto ja = nlohmann::json::parse(a.out), jl = nlohmann::json::parse(l.out);
  EXPECT_EQ(jl["engine"], "lammps");
  ASSERT_TRUE(jl.contains("lammps"));
  EXPECT_FALSE(jl["lammps"]["notes"].empty());  // EPSD -> SDS is stated
  // Normal impact of two JKR spheres: the map is exact (tolerance 1e-4 relative, as validation/lammps).
  for (const char* key : {"restitution_normal", "contact_duration_s", "max_overlap_m", "max_force_N"})
    EXPECT_NEAR(jl[key].get<double>() / ja[key].get<double>(), 1.0, 1e-4) << key;
}

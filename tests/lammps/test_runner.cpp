// The LAMMPS runner and the impact's input writer and trajectory reader, without LAMMPS: a missing executable is
// an InputError naming the fix, a failing run (a fake `lmp` that writes an ERROR line and exits 1) a ModelError
// naming the case and the ERROR line, and nothing is left in the temporary directory; a short or malformed
// trajectory is a ModelError.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "auger/core/error.hpp"
#include "auger/lammps/impact.hpp"
#include "auger/lammps/runner.hpp"

using namespace auger;
using namespace auger::lammps;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(AUGER_BINARY_DIR) / "test_scratch" / "lammps" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

fs::path fake_lmp(const fs::path& dir, const std::string& body) {
  const fs::path script = dir / "fake-lmp";
  std::ofstream(script) << "#!/bin/sh\n" << body << "\n";
  ::chmod(script.c_str(), 0755);
  return script;
}

dem::ImpactSetup small_setup(dem::ImpactTarget target) {
  dem::ImpactSetup s;
  s.target = target;
  s.particle = {"p", 2500.0, 1e8, 0.3};
  s.wall = {"w", 7800.0, 1e8, 0.3};
  s.radius_m = 1e-3;
  s.speed_m_s = 1.0;
  s.steps_per_contact = 50;
  return s;
}

}  // namespace

TEST(LammpsRunner, MissingExecutableNamesTheFix) {
  try {
    find_lammps_executable("lmp-that-is-not-installed", "case tiny: particle-particle impact");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("apt-get install lammps"), std::string::npos) << m;
    EXPECT_NE(m.find("case tiny"), std::string::npos) << m;
  }
  EXPECT_FALSE(lammps_available("lmp-that-is-not-installed"));
  // The impact refuses before writing anything.
  LammpsImpactOptions o;
  o.executable = "lmp-that-is-not-installed";
  EXPECT_THROW(run_impact_lammps(small_setup(dem::ImpactTarget::particle_particle), o), InputError);
}

TEST(LammpsRunner, ALammpsErrorNamesTheCaseAndTheLogLine) {
  const fs::path dir = scratch("fake_error");
  const fs::path lmp =
      fake_lmp(dir,
               "echo 'LAMMPS (29 Sep 2021)'\n"
               "echo 'ERROR: Illegal pair_coeff command (src/GRANULAR/pair_granular.cpp:123)'\n"
               "echo 'ERROR: Illegal pair_coeff command (src/GRANULAR/pair_granular.cpp:123)' > log.lammps\n"
               "exit 1");
  const fs::path run_dir = scratch("fake_error_run");
  LammpsRun run;
  run.executable = lmp.string();
  run.where = "case tiny: particle-wall impact";
  try {
    run_lammps(run_dir, run);
    FAIL() << "no error";
  } catch (const ModelError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("case tiny: particle-wall impact"), std::string::npos) << m;
    EXPECT_NE(m.find("ERROR: Illegal pair_coeff command"), std::string::npos) << m;
    EXPECT_NE(m.find("fix:"), std::string::npos) << m;
  }
  // A crash without an ERROR line reports the exit status and the last output.
  const fs::path crash = fake_lmp(scratch("fake_crash"), "echo 'half a line'; exit 3");
  run.executable = crash.string();
  try {
    run_lammps(run_dir, run);
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("status 3"), std::string::npos) << e.what();
  }
}

TEST(LammpsRunner, AFailedImpactLeavesNoTemporaryDirectory) {
  const fs::path dir = scratch("fake_impact");
  const fs::path lmp =
      fake_lmp(dir, "pwd > " + (dir / "where.txt").string() + "\necho 'ERROR: boom' > log.lammps\nexit 1");
  LammpsImpactOptions o;
  o.executable = lmp.string();
  EXPECT_THROW(run_impact_lammps(small_setup(dem::ImpactTarget::particle_wall), o), ModelError);
  std::string run_dir;
  std::getline(std::ifstream(dir / "where.txt"), run_dir);
  ASSERT_FALSE(run_dir.empty());
  EXPECT_FALSE(fs::exists(run_dir)) << run_dir << " was left behind";
}

TEST(LammpsImpactInput, WritesTheCaseAndReadsItsTrajectory) {
  const dem::ImpactSetup s = small_setup(dem::ImpactTarget::particle_wall);
  const dem::ImpactPlan plan = dem::plan_impact(s);
  const GranularCoefficients g = map_contact(impact_contact(s, plan), GranularSite::wall, "wall");
  const std::string in = impact_input(s, plan, g, "test");
  EXPECT_NE(in.find("fix wall all wall/gran granular jkr "), std::string::npos) << in;
  EXPECT_NE(in.find("zplane 0.0 NULL"), std::string::npos);
  EXPECT_NE(in.find("run " + std::to_string(plan.steps)), std::string::npos);
  EXPECT_EQ(in.find("create_atoms 1 single", in.find("create_atoms 1 single") + 1), std::string::npos)
      << "one sphere against the wall";
  // A trajectory with every step reads back; one with a step missing or a bad line does not.
  std::string text = "# Fix print output\n";
  for (std::size_t k = 0; k <= plan.steps; ++k) text += std::to_string(k) + " 0 0 0.002 0 0 -1 0 0 0 0 0 0\n";
  const auto samples = parse_impact_trajectory(text, s, plan, "wall");
  ASSERT_EQ(samples.size(), plan.steps);
  EXPECT_DOUBLE_EQ(samples.front().time_s, plan.time_step_s);
  EXPECT_DOUBLE_EQ(samples.back().velocity_a_m_s.z, -1.0);
  const std::string short_text = text.substr(0, text.rfind('\n', text.size() - 2) + 1);
  EXPECT_THROW(parse_impact_trajectory(short_text, s, plan, "wall"), ModelError);
  EXPECT_THROW(parse_impact_trajectory(text + "1 2 3\n", s, plan, "wall"), ModelError);
}

// End-to-end `auger dem`: help, a tiny periodic run (text and JSON), bad cards and options with exit code 2.
#include <gtest/gtest.h>

#include <cstdlib>

#include <nlohmann/json.hpp>

#include "auger/io/csv.hpp"
#include "cli_runner.hpp"

using namespace auger::test;

namespace {
const std::string cases = std::string(AUGER_SOURCE_DIR) + "/models/cases/";
}

TEST(DemCli, HelpListsRunAndDensity) {
  const auto r = run_auger("dem --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("run"), std::string::npos);
  EXPECT_NE(r.out.find("density"), std::string::npos);
  const auto run_help = run_auger("dem run --help");
  EXPECT_EQ(run_help.exit_code, 0);
  for (const char* opt : {"--rpm", "--out", "--vtk-every", "--format"}) EXPECT_NE(run_help.out.find(opt), std::string::npos) << opt;
  const auto density_help = run_auger("dem density --help");
  EXPECT_EQ(density_help.exit_code, 0);
  EXPECT_NE(density_help.out.find("--target"), std::string::npos);
}

TEST(DemCli, TinyPeriodicRunPrintsJsonAndProgress) {
  const auto dir = scratch_dir("dem_run");
  const auto r = run_auger("dem run " + cases + "tiny_periodic.toml --rpm 120 --format json --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["case"], "tiny_periodic");
  EXPECT_DOUBLE_EQ(j["columns"]["rpm"].get<double>(), 120.0);
  EXPECT_GT(j["columns"]["mass_flow_kg_s"].get<double>(), 0.0);
  EXPECT_TRUE(j["columns"].contains("mass_flow_ci_kg_s"));
  EXPECT_EQ(j["mass_balance"]["inserted_count"], j["mass_balance"]["in_system_count"]);
  // progress on standard error; not a terminal (captured to a file): plain lines, no bar redrawn with '\r'
  EXPECT_NE(r.err.find("progress stage=\"fill\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("progress stage=\"run\" done=0.3 total=0.3 unit=s percent=100.0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("dem run: estimate: 345 spheres"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "run.csv"));
}

TEST(DemCli, TerminalProgressRedrawsOneLine) {
  // AUGER_PROGRESS=terminal forces the bar a terminal gets: redrawn with '\r' and erased to the line end
  const auto r = run_auger("dem run " + cases + "tiny_periodic.toml --set run.duration_s=0.1 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t = run_env_auger("AUGER_PROGRESS=terminal",
                               "dem run " + cases + "tiny_periodic.toml --set run.duration_s=0.1 --format json");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.err.find("\rrun ["), std::string::npos) << t.err;
  EXPECT_NE(t.err.find("\x1b[K"), std::string::npos) << t.err;
  EXPECT_EQ(t.err.find("progress stage="), std::string::npos) << t.err;
  EXPECT_EQ(r.out, t.out) << "the progress style must not change the result";
  const auto bad = run_env_auger("AUGER_PROGRESS=fancy", "dem run " + cases + "tiny_periodic.toml");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("AUGER_PROGRESS"), std::string::npos) << bad.err;
}

TEST(DemCli, BadInputExitsWithTwoAndSaysWhy) {
  const auto dir = scratch_dir("dem_bad");
  const auto card = write_text(dir / "bad.toml", "name = \"b\"\nmode = \"periodic\"\ngeometry = \"" +
                                                     std::string(AUGER_SOURCE_DIR) +
                                                     "/models/geometries/study_conveyor.toml\"\nmaterial = \"" +
                                                     std::string(AUGER_SOURCE_DIR) +
                                                     "/models/materials/test_coarse_spheres.toml\"\n[run]\nduraton_s = 1\n");
  const auto r = run_auger("dem run " + card.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("duration_s"), std::string::npos) << r.err;  // did you mean
  const auto v = run_auger("dem run " + cases + "tiny_periodic.toml --vtk-every 2");
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.err.find("--out"), std::string::npos) << v.err;
  const auto d = run_auger("dem density " + cases + "tiny_periodic.toml");
  EXPECT_NE(d.exit_code, 0);
  EXPECT_NE(d.err.find("--target"), std::string::npos) << d.err;
}

TEST(DemCli, SetOverridesReachTheRecordAndBadKeysExitWithTwo) {
  const auto dir = scratch_dir("dem_set");
  const auto r = run_auger("dem run " + cases +
                           "tiny_periodic.toml --set particle_particle.friction=0.3 --set run.duration_s=0.2 "
                           "--set particles.density_kg_m3=1100 --format json --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["columns"]["friction_pp"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(j["columns"]["particle_density_kg_m3"].get<double>(), 1100.0);
  EXPECT_DOUBLE_EQ(j["columns"]["duration_s"].get<double>(), 0.2);
  EXPECT_EQ(j["overrides"], "particle_particle.friction=0.3;run.duration_s=0.2;particles.density_kg_m3=1100");
  // The time series carries kinetic energy, contacts and particle count.
  const std::string samples = slurp(dir / "samples.csv");
  for (const char* column : {"kinetic_energy_J", "contacts", "particles"}) {
    EXPECT_NE(samples.find(column), std::string::npos) << column;
  }
  const auto bad = run_auger("dem run " + cases + "tiny_periodic.toml --set particle_particle.fricton=0.3");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("did you mean 'particle_particle.friction'"), std::string::npos) << bad.err;
  const auto range = run_auger("dem run " + cases + "tiny_periodic.toml --set periodic.fill_level=1.6");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_NE(range.err.find("[0.001, 1.5]"), std::string::npos) << range.err;
}

TEST(DemCli, SweepWritesTableJsonAndChart) {
  const auto dir = scratch_dir("dem_sweep");
  const auto r = run_auger("dem sweep " + cases +
                           "tiny_periodic.toml --rpm 80,140 --jobs 2 --set run.duration_s=0.2 --format json --out " +
                           dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["rows"][0]["rpm"].get<double>(), 80.0);
  EXPECT_DOUBLE_EQ(j["rows"][1]["rpm"].get<double>(), 140.0);
  for (const auto& row : j["rows"]) {
    // ρ_b·π/4·(D² − d²)·p·n with the test material's ρ_b = 600 kg/m³ and the study screw.
    const double bound = 600.0 * 0.25 * 3.141592653589793 * (0.12 * 0.12 - 0.035 * 0.035) * 0.1 *
                         row["rpm"].get<double>() / 60.0;
    EXPECT_NEAR(row["plug_flow_bound_kg_s"].get<double>(), bound, 1e-12 * bound);
    EXPECT_NEAR(row["volumetric_efficiency"].get<double>(),
                row["mass_flow_kg_s"].get<double>() / row["plug_flow_bound_kg_s"].get<double>(), 1e-12);
    EXPECT_GT(row["wall_time_s"].get<double>(), 0.0);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "sweep.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sweep.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "rpm_80" / "run.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "rpm_140" / "samples.csv"));
  if (std::filesystem::exists("/usr/bin/gnuplot")) {
    EXPECT_TRUE(std::filesystem::exists(dir / "mass_flow_vs_speed.png"));
  }
  EXPECT_NE(r.err.find("dem sweep: 140 r/min"), std::string::npos) << r.err;  // progress per speed
  // Speeds outside the geometry card's operating range are refused before anything runs.
  const auto bad = run_auger("dem sweep " + cases + "tiny_periodic.toml --rpm 100,400 --out " + dir.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("150"), std::string::npos) << bad.err;
}

TEST(DemCli, SweepInRevolutionsRunsEverySpeedForTheSameNumberOfTurns) {
  // --revolutions N: each speed runs N·60/rpm seconds (0.25 revolutions: 0.25 s at 60, 0.125 s at 120 r/min); the
  // table says so, and each run's own samples end within one sample window of that simulated time.
  const auto dir = scratch_dir("dem_sweep_revolutions");
  const auto r = run_auger("dem sweep " + cases + "tiny_periodic.toml --rpm 60,120 --revolutions 0.25 --jobs 2 " +
                           "--set run.duration_s=5 --format json --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 2u);
  for (const auto& row : j["rows"]) {
    const double rpm = row["rpm"].get<double>();
    const double expected = 0.25 * 60.0 / rpm;
    EXPECT_NEAR(row["duration_s"].get<double>(), expected, 1e-12) << rpm;
    EXPECT_GE(row["batches"].get<int>(), 2) << rpm;
    const auto table = auger::io::read_csv(dir / ("rpm_" + auger::io::format_double(rpm)) / "samples.csv");
    const auto t = table.numeric_column("time_s");
    ASSERT_GE(t.size(), 2u);
    // Windows of equal length w from the run's start (the first ends at w); the last complete one ends within
    // one window of the end.
    const double w = t[1] - t[0], run_time = t.back() - (t.front() - w);
    EXPECT_GT(run_time, expected - w) << rpm;
    EXPECT_LE(run_time, expected + 1e-9) << rpm;
  }
  const auto csv = slurp(dir / "sweep.csv");
  EXPECT_NE(csv.find("duration_s,batches,enough_data"), std::string::npos) << csv;
  // Not a count of revolutions: refused before anything runs.
  const auto bad = run_auger("dem sweep " + cases + "tiny_periodic.toml --rpm 60 --revolutions -2 --out " + dir.string());
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--revolutions"), std::string::npos) << bad.err;
}

TEST(DemCli, CheckpointAndResumeGiveTheUninterruptedRecord) {
  const auto a = scratch_dir("dem_ckpt_a");
  const auto b = scratch_dir("dem_ckpt_b");
  const std::string card = cases + "tiny_periodic.toml --set run.duration_s=0.2 --checkpoint-every 2 --format json";
  const auto whole = run_auger("dem run " + card + " --out " + a.string());
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_TRUE(std::filesystem::exists(a / "checkpoint" / "conveyor.state"));
  // Resume the run from its own checkpoint folder (copied): the record is the same run's.
  std::filesystem::copy(a / "checkpoint", b / "checkpoint", std::filesystem::copy_options::recursive);
  const auto resumed = run_auger("dem run " + card + " --resume " + (b / "checkpoint").string() + " --out " + b.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(slurp(a / "run.csv"), slurp(b / "run.csv"));
  EXPECT_EQ(slurp(a / "samples.csv"), slurp(b / "samples.csv"));
}

TEST(DemCli, SweepRefusesAnOmpNumThreadsThatIsNotACount) {
  // The sweep gives every run OMP_NUM_THREADS threads when it is set; a value that is not a count is refused with
  // the variable named, before any run starts (the child inherits this process's environment).
  const auto dir = scratch_dir("dem_sweep_bad_threads");
  ASSERT_EQ(::setenv("OMP_NUM_THREADS", "two", 1), 0);
  const auto r = run_auger("dem sweep " + cases + "tiny_periodic.toml --rpm 80 --out " + dir.string());
  ::unsetenv("OMP_NUM_THREADS");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("OMP_NUM_THREADS"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("two"), std::string::npos) << r.err;
  // A thread count out of range is a usage error (exit 2, as every bad input; CLI11's own code would be 105).
  const auto range = run_auger("dem sweep " + cases + "tiny_periodic.toml --rpm 80 --threads -1 --out " + dir.string());
  EXPECT_EQ(range.exit_code, 2) << range.err;
  EXPECT_NE(range.err.find("--threads"), std::string::npos) << range.err;
}

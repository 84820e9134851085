// `auger discrepancy` end to end: a planted clearance leak found from the command line (JSON keys, parameter inside
// its CI), the report directory, the reduced-model card mode, and bad input (exit code 2, one clear message).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "auger/io/chart.hpp"
#include "auger/io/json.hpp"
#include "cli_runner.hpp"

using namespace auger::test;

namespace {

const std::string card = std::string(AUGER_SOURCE_DIR) + "/models/reduced/wheat_flour_default.toml";

/// Study conveyor baseline 0.93 rho_b A p n, 9 speeds x 3 replicates, constant leak 0.03 kg/s, noise 0.006 kg/s
/// (Box–Muller on mt19937_64: the same numbers on every platform).
std::string planted_leak_csv(bool with_sim = true, double leak = 0.03) {
  std::mt19937_64 rng(2024);
  const auto u = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  const double area = std::numbers::pi / 4 * (0.12 * 0.12 - 0.035 * 0.035);
  std::ostringstream s;
  s.precision(17);
  s << "rpm,mass_flow_kg_s" << (with_sim ? ",sim_kg_s" : "") << ",time_s,torque_Nm\n";
  int t = 0;
  for (int r = 0; r < 3; ++r)
    for (int n = 60; n <= 140; n += 10) {
      const double q = 0.93 * 500.13 * area * 0.1 * n / 60.0;
      const double z = std::sqrt(-2 * std::log(u())) * std::cos(2 * std::numbers::pi * u());
      s << n << "," << q - leak + 0.006 * z;
      if (with_sim) s << "," << q;
      s << "," << 60 * t++ << "," << 5 + 0.01 * n << "\n";
    }
  return s.str();
}

void expect_input_error(const CliResult& r, const std::string& must_contain) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(must_contain), std::string::npos) << "stderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << "nothing half-written to stdout: " << r.out;
}

}  // namespace

TEST(DiscrepancyCli, FindsAPlantedLeakAndReportsJson) {
  const auto d = scratch_dir("disc_json");
  const auto csv = write_text(d / "leak.csv", planted_leak_csv());
  const auto r = run_auger("discrepancy " + csv.string() + " --baseline-column sim_kg_s --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  // Every key issue 7 lists, then the extras.
  for (const char* k : {"selected", "candidates", "base", "extended", "gain", "diagnostics", "summary", "source", "baseline",
                        "freedom", "n", "speed_levels", "loo_scheme", "threshold", "reading"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"rmse", "loo_rmse"}) {
    EXPECT_TRUE(j["base"].contains(k)) << k;
    EXPECT_TRUE(j["extended"].contains(k)) << k;
  }
  ASSERT_TRUE(j["gain"].contains("loo_rmse_reduction_percent"));
  EXPECT_NEAR(j["gain"]["loo_rmse_reduction_percent"].get<double>(),
              100 * (1 - j["extended"]["loo_rmse"].get<double>() / j["base"]["loo_rmse"].get<double>()), 1e-9);
  EXPECT_TRUE(j["diagnostics"].contains("before"));
  EXPECT_TRUE(j["diagnostics"].contains("after"));
  EXPECT_EQ(j["n"], 27);
  EXPECT_EQ(j["speed_levels"], 9);
  EXPECT_EQ(j["verdict"], "explained");
  EXPECT_EQ(j["selected"], "clearance_backflow");
  EXPECT_TRUE(j["ambiguous_with"].empty());
  EXPECT_TRUE(j["nonparametric"].is_null());
  EXPECT_TRUE(j["baseline_checks"].contains("checks"));
  EXPECT_FALSE(j["baseline_checks"]["all_pass"].get<bool>());
  ASSERT_EQ(j["candidates"].size(), 8u);  // six families, two of them with a shaped member
  for (const auto& c : j["candidates"]) {
    for (const char* k : {"effect", "parameters", "rmse", "loo_rmse", "aicc", "delta_aicc", "p_value"}) EXPECT_TRUE(c.contains(k)) << k;
    if (c["effect"] == "clearance_backflow") {
      const auto& p = c["parameters"][0];
      EXPECT_EQ(p["name"], "leak_kg_s");
      EXPECT_LE(p["ci95_low"].get<double>(), 0.03);
      EXPECT_GE(p["ci95_high"].get<double>(), 0.03);
    }
  }
  EXPECT_LT(j["extended"]["loo_rmse"].get<double>(), j["base"]["loo_rmse"].get<double>());
  EXPECT_EQ(j["diagnostics"]["before"]["durbin_watson"]["order"], "time_s");
}

TEST(DiscrepancyCli, WritesTheReportDirectory) {
  const auto d = scratch_dir("disc_report");
  const auto csv = write_text(d / "leak.csv", planted_leak_csv());
  const bool charts = auger::io::chart_renderer_available();
  const auto r = run_auger("discrepancy " + csv.string() + " --baseline-column sim_kg_s --out " + (d / "rep").string() +
                           (charts ? "" : " --no-charts"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"summary.md", "residuals.csv", "candidates.csv", "parameters.csv", "diagnostics.csv", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(d / "rep" / f)) << f;
  if (charts) {
    for (const char* f : {"flow_vs_speed.png", "residuals_vs_speed.png", "residuals_vs_time_s.png", "residuals_vs_torque_Nm.png"}) {
      EXPECT_TRUE(std::filesystem::exists(d / "rep" / f)) << f;
    }
  }
  const auto md = slurp(d / "rep" / "summary.md");
  EXPECT_NE(md.find("the fitted leak is"), std::string::npos);
  EXPECT_NE(md.find("## Verdict: explained by clearance_backflow"), std::string::npos);
  const auto res = slurp(d / "rep" / "residuals.csv");
  EXPECT_NE(res.find("residual_before_kg_s"), std::string::npos);
}

TEST(DiscrepancyCli, ReducedModelCardIsTheBaseline) {
  const auto d = scratch_dir("disc_model");
  const auto csv = write_text(d / "m.csv", planted_leak_csv(false, 0.0));
  const auto r = run_auger("discrepancy " + csv.string() + " --model " + card + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  EXPECT_EQ(j["baseline"], "model:wheat_flour_default.toml");
  EXPECT_TRUE(j.contains("candidates"));
}

TEST(DiscrepancyCli, HelpNamesTheOptions) {
  const auto r = run_auger("discrepancy --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* k : {"--baseline-column", "--model", "--freedom", "--out", "--format"}) EXPECT_NE(r.out.find(k), std::string::npos) << k;
}

TEST(DiscrepancyCli, BaselineColumnAbsentSuggestsAName) {
  const auto d = scratch_dir("disc_nobase");
  const auto csv = write_text(d / "leak.csv", planted_leak_csv());
  expect_input_error(run_auger("discrepancy " + csv.string() + " --baseline-column sim_kgs"), "sim_kg_s");
}

TEST(DiscrepancyCli, MissingRpmColumn) {
  const auto d = scratch_dir("disc_norpm");
  const auto csv = write_text(d / "n.csv", "speed,mass_flow_kg_s,sim\n60,0.5,0.5\n80,0.6,0.6\n100,0.8,0.8\n");
  expect_input_error(run_auger("discrepancy " + csv.string() + " --baseline-column sim"), "rpm");
}

TEST(DiscrepancyCli, NanCellNamesTheLine) {
  const auto d = scratch_dir("disc_nan");
  const auto csv = write_text(d / "n.csv", "rpm,mass_flow_kg_s,sim\n60,0.5,0.5\n80,nan,0.6\n100,0.8,0.8\n120,0.9,0.9\n");
  expect_input_error(run_auger("discrepancy " + csv.string() + " --baseline-column sim"), "line 3");
}

TEST(DiscrepancyCli, NoSimulationOrTooFewRowsOrBadFreedom) {
  const auto d = scratch_dir("disc_misc");
  const auto csv = write_text(d / "n.csv", "rpm,mass_flow_kg_s,sim\n60,0.5,0.5\n80,0.6,0.62\n100,0.8,0.79\n120,0.9,0.93\n");
  expect_input_error(run_auger("discrepancy " + csv.string()), "--baseline-column");
  expect_input_error(run_auger("discrepancy " + csv.string() + " --baseline-column sim --freedom scale+offset"), "rows");
  expect_input_error(run_auger("discrepancy " + csv.string() + " --baseline-column sim --freedom scaled"), "scale+offset");
}

TEST(DiscrepancyCli, ModelModeBuildsTheChosenMechanismIntoTheModel) {
  // A hinge roll-off (k = 0.25 above Fr_c = 0.8, Fr = w^2 0.06/g) on 0.805 n/100 kg/s, small fixed noise: against the
  // card the analysis must choose a mechanism and refit it inside the reduced model (JSON model_embedded).
  const auto d = scratch_dir("disc_embed");
  std::ostringstream s;
  s.precision(17);
  s << "rpm,mass_flow_kg_s\n";
  const double wiggle[3] = {-0.004, 0.0, 0.004};
  for (int r = 0; r < 3; ++r)
    for (int n = 60; n <= 140; n += 10) {
      const double w = 2 * std::numbers::pi * n / 60.0, fr = w * w * 0.06 / 9.80665;
      const double hinge = 0.5 * ((fr - 0.8) + std::hypot(fr - 0.8, 0.02));
      s << n << "," << 0.805 * n / 100.0 * (1 - 0.25 * hinge) + wiggle[(r + n / 10) % 3] << "\n";
    }
  const auto csv = write_text(d / "roll.csv", s.str());
  const auto r = run_auger("discrepancy " + csv.string() + " --model " + card + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  ASSERT_EQ(j["verdict"], "explained") << r.out;
  ASSERT_TRUE(j.contains("model_embedded"));
  EXPECT_EQ(j["selected"], "centrifugal_rolloff");
  EXPECT_TRUE(j["model_embedded"]["available"].get<bool>());
  // Measured: in-model LOO RMSE 0.010 kg/s against 0.058 for the card alone.
  EXPECT_LT(j["model_embedded"]["loo_rmse"].get<double>(), 0.5 * j["base"]["loo_rmse"].get<double>());
}

TEST(DiscrepancyCli, BadInputOfTheIssue) {
  const auto d = scratch_dir("disc_bad");
  // A negative flow names its row; a missing (empty) flow cell names its line; a single speed says to measure more.
  expect_input_error(run_auger("discrepancy " + write_text(d / "neg.csv", "rpm,mass_flow_kg_s,sim\n60,0.5,0.5\n80,-0.6,0.6\n100,0.8,0.8\n").string() +
                               " --baseline-column sim"),
                     "row 2");
  expect_input_error(run_auger("discrepancy " + write_text(d / "gap.csv", "rpm,mass_flow_kg_s,sim\n60,0.5,0.5\n80,,0.6\n100,0.8,0.8\n").string() +
                               " --baseline-column sim"),
                     "line 3");
  expect_input_error(run_auger("discrepancy " + write_text(d / "one.csv", "rpm,mass_flow_kg_s,sim\n100,0.8,0.8\n100,0.79,0.8\n100,0.81,0.8\n").string() +
                               " --baseline-column sim"),
                     "one speed");
  expect_input_error(run_auger("discrepancy --baseline-column sim"), "no measured data");
}

TEST(DiscrepancyCli, MissingCovariateSkipsTheEffectAndSaysWhy) {
  const auto d = scratch_dir("disc_skip");
  const auto csv = write_text(d / "leak.csv", planted_leak_csv());
  const auto r = run_auger("discrepancy " + csv.string() + " --baseline-column sim_kg_s --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  bool said = false;
  for (const auto& s : j["summary"])
    if (s.get<std::string>().find("Skipped moisture_cohesion: needs a moisture_percent column") != std::string::npos) said = true;
  EXPECT_TRUE(said) << r.out;
}

TEST(DiscrepancySynthCli, WritesDataAndTruthThatTheAnalysisRecovers) {
  // A 6-SD leak on a linear 0.805 kg/s baseline: the CSV has the analysis' columns, the truth JSON says what was
  // planted, and `auger discrepancy` on the file selects it with the planted leak inside its 95 % CI.
  const auto d = scratch_dir("disc_synth");
  const auto csv = d / "leak.csv";
  const auto r = run_auger("discrepancy synth --baseline-flow 0.805 --effect clearance_backflow --magnitude-sigma 6 --noise-sd 0.005 "
                           "--rpm 60:140:20 --replicates 4 --seed 5 --covariates time_s --out " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto truth = auger::io::Json::parse(slurp(d / "leak.truth.json"));
  for (const char* k : {"effect", "parameters", "largest_effect_kg_s", "largest_effect_noise_sd", "noise_sd_kg_s", "speed_levels_rpm",
                        "replicates", "rows", "seed", "baseline"})
    EXPECT_TRUE(truth.contains(k)) << k;
  EXPECT_EQ(truth["effect"], "clearance_backflow");
  EXPECT_NEAR(truth["parameters"]["leak_kg_s"].get<double>(), 0.03, 1e-12);  // 6 x 0.005
  EXPECT_EQ(truth["rows"], 20);
  const auto text = slurp(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')), "rpm,mass_flow_kg_s,baseline_kg_s,time_s");
  const auto a = run_auger("discrepancy " + csv.string() + " --baseline-column baseline_kg_s --format json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto j = auger::io::Json::parse(a.out);
  EXPECT_EQ(j["verdict"], "explained");
  EXPECT_EQ(j["selected"], "clearance_backflow");
  for (const auto& c : j["candidates"])
    if (c["effect"] == "clearance_backflow") {
      // Within twice the 95 % half-width (about 4 standard errors: a chance failure has probability ~1e-4).
      const auto& p = c["parameters"][0];
      const double half = 0.5 * (p["ci95_high"].get<double>() - p["ci95_low"].get<double>());
      EXPECT_NEAR(p["estimate"].get<double>(), 0.03, 2 * half);
    }
}

TEST(DiscrepancySynthCli, ModelCardBaselineAndBadOptions) {
  const auto d = scratch_dir("disc_synth_card");
  const auto csv = d / "none.csv";
  const auto r = run_auger("discrepancy synth --baseline " + card + " --seed 9 --out " + csv.string() + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto truth = auger::io::Json::parse(r.out);
  EXPECT_EQ(truth["effect"], "none");
  EXPECT_EQ(truth["baseline"], "model:wheat_flour_default.toml");
  const auto a = run_auger("discrepancy " + csv.string() + " --model " + card + " --format json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_TRUE(auger::io::Json::parse(a.out).contains("selected"));
  expect_input_error(run_auger("discrepancy synth --effect centrifugal_roloff --out " + (d / "x.csv").string()), "centrifugal_rolloff");
  expect_input_error(run_auger("discrepancy synth --effect centrifugal_rolloff --rpm 60,100,140 --out " + (d / "x.csv").string()),
                     "at least 4 speed levels");
  expect_input_error(run_auger("discrepancy synth --magnitude 0.01 --magnitude-sigma 3 --out " + (d / "x.csv").string()), "both");
  const auto h = run_auger("discrepancy synth --help");
  EXPECT_EQ(h.exit_code, 0);
  for (const char* k : {"--baseline", "--baseline-flow", "--effect", "--magnitude-sigma", "--noise-sd", "--rpm", "--replicates", "--seed",
                        "--covariates", "--out"})
    EXPECT_NE(h.out.find(k), std::string::npos) << k;
}

// `auger reduced predict|transient|fit` end to end, checked against closed forms of the compartment model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "auger/io/csv.hpp"
#include "auger/io/json.hpp"
#include "cli_runner.hpp"

using namespace auger::test;

namespace {
const std::string card = std::string(AUGER_SOURCE_DIR) + "/models/reduced/wheat_flour_default.toml";
// Full-fill capacity rho_b A p n of the study's conveyor (A = pi/4 (0.12^2 - 0.035^2), rho_b = 500.13, p = 0.1 m).
double capacity_kg_s(double rpm) {
  const double area = M_PI / 4 * (0.12 * 0.12 - 0.035 * 0.035);
  return 500.13 * area * 0.1 * rpm / 60.0;
}
}  // namespace

// The default card has no back-flow, max fill 1 and efficiency 0.933: at steady state the flow is 0.933 of the
// full-fill capacity at every speed (the intake deficit of the fast intake is ~1e-6 of the flow).
TEST(ReducedCli, PredictMatchesTheFullFillClosedForm) {
  const auto r = run_auger("reduced predict " + card + " --rpm 60:140:20 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  ASSERT_EQ(j["predictions"].size(), 5u);
  for (const auto& p : j["predictions"]) {
    const double rpm = p["rpm"];
    EXPECT_NEAR(p["full_fill_capacity_kg_s"].get<double>(), capacity_kg_s(rpm), 1e-12 * capacity_kg_s(rpm));
    EXPECT_NEAR(p["mass_flow_kg_s"].get<double>() / capacity_kg_s(rpm), 0.933, 1e-4) << rpm;
  }
}

TEST(ReducedCli, SetOverridesAParameterAndRejectsUnknownNames) {
  const auto r = run_auger("reduced predict " + card + " --rpm 100 --set volumetric_efficiency=0.8 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  EXPECT_NEAR(j["predictions"][0]["mass_flow_kg_s"].get<double>() / capacity_kg_s(100), 0.8, 1e-4);
  const auto bad = run_auger("reduced predict " + card + " --set max_fil=0.9");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("did you mean 'max_fill'"), std::string::npos) << bad.err;
  const auto range = run_auger("reduced predict " + card + " --set max_fill=-1");
  EXPECT_EQ(range.exit_code, 2) << range.err;
  EXPECT_EQ(run_auger("reduced predict " + card + " --rpm 60:abc:20").exit_code, 2);
}

// Mass balance inserted = holdup + discharged holds at every output time of a start-up with a speed step.
TEST(ReducedCli, TransientConservesMassAndReachesTheNewSteadyFlow) {
  const auto r = run_auger("reduced transient " + card + " --rpm 60 --step 30:140 --duration 80 --interval 1 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  const auto& t = j["time_s"];
  ASSERT_GT(t.size(), 50u);
  const auto csv = run_auger("reduced transient " + card + " --rpm 60 --step 30:140 --duration 80 --interval 1");
  const auto table = auger::io::parse_csv(csv.out, "transient.csv");
  const auto ins = table.numeric_column("inserted_kg"), hold = table.numeric_column("holdup_kg"),
             dis = table.numeric_column("discharged_kg"), out = table.numeric_column("outflow_kg_s");
  for (std::size_t i = 0; i < ins.size(); ++i) EXPECT_NEAR(ins[i], hold[i] + dis[i], 1e-9 * (1 + ins[i])) << i;
  EXPECT_NEAR(out.back() / capacity_kg_s(140), 0.933, 1e-3);
}

// A truth table made with a planted efficiency of 0.9: the fit recovers it and the card it writes predicts it.
TEST(ReducedCli, FitRecoversAPlantedEfficiencyAndWritesAUsableCard) {
  const auto d = scratch_dir("fit");
  std::string csv = "rpm,mass_flow_kg_s\n";
  for (double rpm : {60.0, 80.0, 100.0, 120.0, 140.0}) csv += auger::io::format_double(rpm) + "," + auger::io::format_double(0.9 * capacity_kg_s(rpm)) + "\n";
  write_text(d / "truth.csv", csv);
  const auto r = run_auger("reduced fit " + (d / "truth.csv").string() + " --out " + (d / "fitted.toml").string() + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  ASSERT_GE(j["coefficients"].size(), 1u);
  EXPECT_NEAR(j["coefficients"][0]["estimate"].get<double>(), 0.9, 1e-4);
  const auto p = run_auger("reduced predict " + (d / "fitted.toml").string() + " --rpm 110 --format json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_NEAR(auger::io::Json::parse(p.out)["predictions"][0]["mass_flow_kg_s"].get<double>() / capacity_kg_s(110), 0.9, 1e-3);
}

// --out DIR: tables and charts. The steady fill per cell has a closed form without back-flow (docs/reduced-model.md):
// feed cell i holds phi_max (1 - s^i), s = a / (1 + a), a = eta0 n k tau_in; conveying cells hold the last feed
// cell's fill. Default card: eta0 = 0.933, tau_in = 0.05 s, k = 1, 5 feed cells of 10.
TEST(ReducedCli, PredictOutDirWritesTheFillProfileAndCharts) {
  const auto d = scratch_dir("predict_out");
  const auto r = run_auger("reduced predict " + card + " --rpm 60,120 --out " + (d / "report").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"predictions.csv", "predictions.json", "fill_profile.csv", "mass_flow_vs_speed.png", "fill_profile.png"})
    EXPECT_TRUE(std::filesystem::exists(d / "report" / f)) << f;
  const auto table = auger::io::read_csv(d / "report" / "fill_profile.csv");
  ASSERT_EQ(table.n_rows(), 10u);
  const auto x = table.numeric_column("position_m");
  EXPECT_NEAR(x[0], 0.05, 1e-12);  // cell centres, 0.1 m cells
  int column = 0;
  for (double rpm : {60.0, 120.0}) {
    const auto fill = table.numeric_column(table.header[2 + static_cast<std::size_t>(column++)]);
    const double a = 0.933 * rpm / 60.0 * 0.05, s = a / (1 + a);
    for (int i = 1; i <= 10; ++i)  // 1e-9: Newton converges to 1e-13 of the fill target
      EXPECT_NEAR(fill[static_cast<std::size_t>(i - 1)], 1.0 - std::pow(s, std::min(i, 5)), 1e-9) << rpm << " cell " << i;
  }
  const auto j = auger::io::Json::parse(slurp(d / "report" / "predictions.json"));
  EXPECT_EQ(j["fill_profile"].size(), 2u);
}

TEST(ReducedCli, TransientOutDirWritesTheStartUpChart) {
  const auto d = scratch_dir("transient_out");
  const auto r = run_auger("reduced transient " + card + " --rpm 100 --duration 20 --interval 0.5 --out " + d.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"transient.csv", "transient.json", "fill_profile.csv", "start_up.png", "fill_profile.png"})
    EXPECT_TRUE(std::filesystem::exists(d / f)) << f;
  // At the end of a 20 s start-up the screw is at steady state: every cell as in the closed form above.
  const auto table = auger::io::read_csv(d / "fill_profile.csv");
  const auto last = table.numeric_column(table.header.back());
  const double a = 0.933 * 100.0 / 60.0 * 0.05, s = a / (1 + a);
  EXPECT_NEAR(last.back(), 1.0 - std::pow(s, 5), 1e-4);
}

// Fit on a truth table with an efficiency planted linear in a contact column, one run held out: the card takes the
// contact as --set input and predicts the held-out run (closed form Q = eta capacity, intake deficit ~1e-5).
TEST(ReducedCli, FitWithAContactClosureHoldsOutRunsAndTakesTheContactAsInput) {
  const auto d = scratch_dir("fit_contact");
  const auto eta = [](double f) { return 0.9 + 0.25 * (f - 0.5); };
  std::string csv = "rpm,friction_pp,mass_flow_kg_s\n";
  for (double rpm : {60.0, 100.0, 140.0})
    for (double f : {0.4, 0.5, 0.6})
      csv += auger::io::format_double(rpm) + "," + auger::io::format_double(f) + "," +
             auger::io::format_double(eta(f) * capacity_kg_s(rpm)) + "\n";
  write_text(d / "truth.csv", csv);
  const auto r = run_auger("reduced fit " + (d / "truth.csv").string() + " --out " + (d / "card.toml").string() +
                           " --closure volumetric_efficiency:friction_pp --observe flow --hold-out 5 "
                           "--provenance code_commit=abc123 --chart " + (d / "fit.png").string() + " --parity-chart " +
                           (d / "parity.png").string() + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  ASSERT_EQ(j["held_out"].size(), 1u);
  EXPECT_EQ(j["held_out"][0]["row"].get<int>(), 5);
  EXPECT_LT(j["held_out_max_abs_relative_error"].get<double>(), 1e-4);
  EXPECT_TRUE(std::filesystem::exists(d / "fit.png"));
  EXPECT_TRUE(std::filesystem::exists(d / "parity.png"));
  // The fitted rows' predictions (the parity chart's points): 8 of the 9 rows, exact on this noise-free table.
  ASSERT_EQ(j["fitted"].size(), 8u);
  for (const auto& row : j["fitted"]) {
    EXPECT_NE(row["row"].get<int>(), 5);
    EXPECT_LT(std::abs(row["relative_error"].get<double>()), 1e-4) << row.dump();
  }
  const auto text = slurp(d / "card.toml");
  EXPECT_NE(text.find("abc123"), std::string::npos);
  EXPECT_NE(text.find("truth_sha256"), std::string::npos);
  const auto p = run_auger("reduced predict " + (d / "card.toml").string() + " --rpm 80 --set friction_pp=0.55 --format json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_NEAR(auger::io::Json::parse(p.out)["predictions"][0]["mass_flow_kg_s"].get<double>() / capacity_kg_s(80), eta(0.55),
              1e-4);
  const auto typo = run_auger("reduced predict " + (d / "card.toml").string() + " --set friction_p=0.55");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("friction_pp"), std::string::npos) << typo.err;
}

TEST(ReducedCli, HelpOnEverySubcommand) {
  for (const char* c : {"reduced --help", "reduced predict --help", "reduced transient --help", "reduced fit --help"}) {
    const auto r = run_auger(c);
    EXPECT_EQ(r.exit_code, 0) << c;
  }
}

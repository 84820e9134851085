// `auger campaign run`: help, the demonstration card end to end (JSON keys, report files, cache reuse), bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cli_runner.hpp"

using auger::test::run_auger;
namespace fs = std::filesystem;

namespace {
const std::string demo = std::string(AUGER_SOURCE_DIR) + "/models/campaigns/analytic_demo.toml";
}

TEST(CampaignCli, Help) {
  const auto r = run_auger("campaign run --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* opt : {"--out", "--cache", "--jobs", "--format"}) EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
}

TEST(CampaignCli, DemoCardRunsAndSecondRunIsCached) {
  const auto dir = auger::test::scratch_dir("campaign_demo");
  const std::string args = "campaign run " + demo + " --out " + (dir / "report").string() + " --cache " + (dir / "cache").string() +
                           " --jobs 2 --no-charts --format json";
  const auto r = run_auger(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // the demo polynomial's three largest coded effects are the study's B, E and G
  std::vector<std::string> sel = j.at("selected").get<std::vector<std::string>>();
  std::sort(sel.begin(), sel.end());
  EXPECT_EQ(sel, (std::vector<std::string>{"jkr_surface_energy", "pp_static_friction", "pw_static_friction"}));
  EXPECT_NEAR(j.at("predicted_kg_s").get<double>(), 0.805, 1e-6);
  // the verification mean of 3 runs (noise sd 0.002 kg/s) lies within 1 % of the target; whether it falls inside the
  // single-observation PI is a random outcome (it does not for this seed), so only the key is checked
  EXPECT_TRUE(j.at("verification_within_pi").is_boolean());
  EXPECT_LT(std::abs(j.at("verification_error_percent").get<double>()), 1.0);
  EXPECT_GT(j.at("runs").at("evaluations").get<int>(), 0);
  // the screening stage's points with rate and ETA, plain lines on the captured (non-terminal) stderr
  EXPECT_NE(r.err.find("progress stage=\"screening\" done=13 total=13 unit=points percent=100.0"), std::string::npos)
      << "progress lines expected on stderr: " << r.err;
  EXPECT_NE(r.err.find("progress stage=\"screening\" done=0 total=13 unit=points"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "report" / "summary.md"));
  const auto again = run_auger(args);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto j2 = nlohmann::json::parse(again.out);
  EXPECT_EQ(j2.at("runs").at("evaluations").get<int>(), 0);
  EXPECT_NE(again.err.find("cached"), std::string::npos);
  EXPECT_EQ(j2.at("optimum"), j.at("optimum"));
}

TEST(CampaignCli, DemFactorWithoutAModelInputIsRefusedWithTheAcceptedNames) {
  const auto dir = auger::test::scratch_dir("campaign_dem");
  const auto card = auger::test::write_text(
      dir / "dem.toml", "[campaign]\ntitle = 'x'\nbackend = 'dem'\n[target]\n[dem]\ncase = '" + std::string(AUGER_SOURCE_DIR) +
                            "/models/cases/tiny_periodic.toml'\n[[factor]]\nname = 'pp_static_friction'\nlow = 0.2\nhigh = 0.4\n"
                            "[[factor]]\nname = 'particle_shear_modulus_pa'\nlow = 1e6\nhigh = 2e6\n");
  const auto r = run_auger("campaign run " + card.string() + " --out " + (dir / "r").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("particle_shear_modulus_pa"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pw_static_friction"), std::string::npos) << r.err;  // the accepted names are listed
}

TEST(CampaignCli, MissingCaseFileIsAnInputError) {
  const auto dir = auger::test::scratch_dir("campaign_nocase");
  const auto card = auger::test::write_text(
      dir / "dem.toml", "[campaign]\ntitle = 'x'\nbackend = 'dem'\n[target]\n[dem]\ncase = 'no_such_case.toml'\n[[factor]]\n"
                        "name = 'pp_static_friction'\nlow = 0.2\nhigh = 0.4\n[[factor]]\nname = 'pw_static_friction'\nlow = 0.2\nhigh = 0.4\n");
  const auto r = run_auger("campaign run " + card.string() + " --out " + (dir / "r").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no_such_case.toml"), std::string::npos) << r.err;
}

TEST(CampaignCli, ReducedDemoCardRunsToTheTarget) {
  const auto dir = auger::test::scratch_dir("campaign_reduced");
  const auto r = run_auger("campaign run " + std::string(AUGER_SOURCE_DIR) + "/models/campaigns/reduced_demo.toml --no-charts --format json --out " +
                           (dir / "r").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // the reduced model is deterministic: the verification run is the model at the optimum, which the quadratic
  // surface put at the target up to its fit error (a fraction of a per cent over a path step's box)
  EXPECT_LT(std::abs(j.at("verification_error_percent").get<double>()), 1.0) << r.out;
  EXPECT_EQ(j.at("failed_points").get<int>(), 0);
}

TEST(CampaignCli, UnknownKeyIsAnInputError) {
  const auto dir = auger::test::scratch_dir("campaign_bad");
  const auto card = auger::test::write_text(dir / "bad.toml", "[campaign]\ntitle = 'x'\nbackend = 'analytic'\nbakend = 1\n[target]\n");
  const auto r = run_auger("campaign run " + card.string() + " --out " + (dir / "r").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bakend"), std::string::npos) << r.err;
}

TEST(CampaignCli, CompareHelpAndTwoDemoCampaigns) {
  const auto h = run_auger("campaign compare --help");
  EXPECT_EQ(h.exit_code, 0);
  for (const char* opt : {"truth", "model", "--out", "--no-charts", "--format"}) EXPECT_NE(h.out.find(opt), std::string::npos) << opt;
  // the demonstration card against itself without noise: the same factors, the model error at the noise level
  const auto dir = auger::test::scratch_dir("campaign_compare");
  std::string text = auger::test::slurp(demo);
  const auto pos = text.find("noise_sd = ");
  ASSERT_NE(pos, std::string::npos);
  text = text.substr(0, pos) + "noise_sd = 0.0\n";
  const auto model = auger::test::write_text(dir / "model.toml", text);
  ASSERT_EQ(run_auger("campaign run " + demo + " --out " + (dir / "truth").string() + " --no-charts").exit_code, 0);
  ASSERT_EQ(run_auger("campaign run " + model.string() + " --out " + (dir / "model").string() + " --no-charts").exit_code, 0);
  const auto r = run_auger("campaign compare " + (dir / "truth").string() + " " + (dir / "model").string() + " --out " +
                           (dir / "cmp").string() + " --no-charts --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("same_selected").get<bool>());
  EXPECT_LT(j.at("rms_error_percent").get<double>(), 1.0);  // noise sd 0.002 kg/s on flows of 0.5-1.4 kg/s
  EXPECT_TRUE(fs::exists(dir / "cmp" / "compare.md"));
  // a directory without campaign.json: exit code 2, the file and the fix named
  const auto bad = run_auger("campaign compare " + dir.string() + " " + (dir / "model").string() + " --out " + (dir / "cmp2").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("campaign.json"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "cmp2"));  // nothing written on failure
  fs::remove_all(dir);
}

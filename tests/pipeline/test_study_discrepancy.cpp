// `auger study` stage 4b (pipeline::judge_sweep_discrepancy) on small synthetic sweeps: the reduced card's own steady
// state as the "DEM" flows, one run per speed, noise 0.004 kg/s (Box–Muller on mt19937_64, fixed seed); a roll-off
// planted as 1 - 0.3 (Fr - 0.8)_+ (written here, not taken from mechanisms.cpp) is 0.015-0.06 kg/s above 120 r/min,
// 4-15 noise SD.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "auger/calib/discrepancy_model.hpp"
#include "auger/calib/model_card.hpp"
#include "auger/pipeline/study_discrepancy.hpp"

using namespace auger;

namespace {

calib::ReducedModelCard card() {
  return calib::read_reduced_model_card(std::string(AUGER_SOURCE_DIR) + "/models/reduced/wheat_flour_default.toml");
}

std::vector<pipeline::SweepObservation> sweep(const calib::ReducedModelCard& c, const std::vector<double>& speeds,
                                              bool rolloff, unsigned seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  std::vector<pipeline::SweepObservation> out;
  for (double n : speeds) {
    const double q = calib::reduced_model_baseline(c.parameters, Eigen::VectorXd::Constant(1, n))(0);
    const double omega = 2 * std::numbers::pi * n / 60, fr = omega * omega * 0.06 / 9.80665;
    const double planted = rolloff ? q * (1 - 0.3 * std::max(0.0, fr - 0.8)) : q;
    const double z = std::sqrt(-2 * std::log(uniform())) * std::cos(2 * std::numbers::pi * uniform());
    out.push_back({n, planted + 0.004 * z, 0.008});
  }
  return out;
}

const std::vector<double> kTenSpeeds{55, 65, 75, 85, 95, 105, 115, 125, 135, 145};

}  // namespace

TEST(StudyDiscrepancy, TenSpeedsGiveAVerdictWithTheMechanismNamed) {
  const auto c = card();
  io::Json planted_json;
  const auto planted = pipeline::judge_sweep_discrepancy(&c, sweep(c, kTenSpeeds, true, 3), planted_json);
  ASSERT_TRUE(planted_json.at("judged").get<bool>()) << planted.markdown;
  EXPECT_EQ(planted_json.at("verdict"), "explained") << planted.markdown;
  EXPECT_EQ(planted_json.at("selected"), "centrifugal_rolloff") << planted.markdown;
  EXPECT_TRUE(planted_json.at("ambiguous_with").empty());
  EXPECT_LT(planted_json.at("extended").at("loo_rmse").get<double>(),
            planted_json.at("base").at("loo_rmse").get<double>());
  EXPECT_NE(planted.markdown.find("Verdict: **explained** by centrifugal_rolloff"), std::string::npos)
      << planted.markdown;
  // Ten runs: one-parameter mechanisms (need 4 runs) and the roll-offs (4 levels) are testable; the two covariate
  // mechanisms are not (the sweep has no hopper_level_m, time_s or moisture_percent column).
  for (const auto& u : planted_json.at("untestable")) {
    const auto m = u.at("mechanism").get<std::string>();
    EXPECT_TRUE(m == "bulk_density_drift" || m == "moisture_cohesion") << m;
  }
  io::Json clean_json;
  const auto clean = pipeline::judge_sweep_discrepancy(&c, sweep(c, kTenSpeeds, false, 4), clean_json);
  EXPECT_EQ(clean_json.at("verdict"), "none") << clean.markdown;
  EXPECT_TRUE(clean_json.at("selected").is_null());
}

TEST(StudyDiscrepancy, TooFewSpeedsAreStatedNotHidden) {
  const auto c = card();
  // Three speeds: the analysis runs (3 rows) but no mechanism can be tested: each needs >= 4 runs (one parameter + 3)
  // and the roll-offs 4 speed levels; the reasons are listed.
  io::Json three_json;
  const auto three = pipeline::judge_sweep_discrepancy(&c, sweep(c, {60, 100, 140}, true, 5), three_json);
  ASSERT_TRUE(three_json.at("judged").get<bool>()) << three.markdown;
  EXPECT_NE(three_json.at("verdict"), "explained");
  EXPECT_EQ(three_json.at("untestable").size(), 7u);  // every mechanism of the library but none
  bool rolloff_reason = false;
  for (const auto& u : three_json.at("untestable"))
    rolloff_reason = rolloff_reason || (u.at("mechanism") == "centrifugal_rolloff" &&
                                        u.at("reason").get<std::string>().find("4 speed levels") != std::string::npos);
  EXPECT_TRUE(rolloff_reason);
  EXPECT_NE(three.markdown.find("Not testable with these speeds"), std::string::npos) << three.markdown;
  // Two speeds (the quick study): not judged, and the reason says what is needed.
  io::Json two_json;
  const auto two = pipeline::judge_sweep_discrepancy(&c, sweep(c, {100, 140}, false, 6), two_json);
  EXPECT_FALSE(two_json.at("judged").get<bool>());
  EXPECT_TRUE(two_json.at("verdict").is_null());
  EXPECT_NE(two_json.at("reason").get<std::string>().find("--dem-rpm"), std::string::npos);
  EXPECT_EQ(two.notes.size(), 1u);
  // No reduced model (campaign on the DEM backend): not judged, with the reason.
  io::Json none_json;
  const auto none = pipeline::judge_sweep_discrepancy(nullptr, sweep(c, kTenSpeeds, false, 7), none_json);
  EXPECT_FALSE(none_json.at("judged").get<bool>());
  EXPECT_NE(none_json.at("reason").get<std::string>().find("DEM backend"), std::string::npos);
}

// `compare_campaigns` on analytic stand-ins for the two backends. The truth is the demonstration polynomial
// (models/campaigns/analytic_demo.toml: the study's Table 4 effects, noise sd 0.002 kg/s); the model is the same
// polynomial without noise and, in the planted case, without the JKR surface-energy effect. The comparison must
// find the missing effect (selection, optimum, point errors that follow x_G exactly) and must find agreement when
// nothing is planted.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <regex>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/io/csv.hpp"
#include "auger/pipeline/campaign.hpp"
#include "auger/pipeline/campaign_compare.hpp"

namespace fs = std::filesystem;
using namespace auger::pipeline;

namespace {

constexpr double truth_noise_sd = 0.002;   // kg/s, analytic_demo.toml [analytic] noise_sd
constexpr double jkr_linear = -0.111;      // kg/s per coded unit, analytic_demo.toml [analytic] linear[6]

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("auger_compare_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string demo_text() {
  std::ifstream in(builtin_campaign_card());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The demonstration card with its [analytic] linear and noise lines replaced.
fs::path write_model_card(const fs::path& dir, const std::string& linear, double noise_sd) {
  std::string t = demo_text();
  t = std::regex_replace(t, std::regex("\nlinear = [^\n]*"), "\nlinear = " + linear);
  t = std::regex_replace(t, std::regex("\nnoise_sd = [^\n]*"), "\nnoise_sd = " + std::to_string(noise_sd));
  const fs::path p = dir / "model.toml";
  std::ofstream(p) << t;
  return p;
}

void run(const fs::path& card, const fs::path& out) {
  CampaignOptions o;
  o.out_dir = out;
  o.charts = false;
  run_campaign(load_campaign_card(card), o);
}

/// The model polynomial recomputed here from its definition (independent of make_evaluator): coded on the
/// screening ranges, times speed / 100 r/min.
double model_polynomial(const std::map<std::string, double>& p, double speed_rpm, const std::vector<double>& linear) {
  const CampaignCard c = load_campaign_card(builtin_campaign_card());
  double y = c.analytic_intercept;
  for (std::size_t j = 0; j < c.factors.size(); ++j) {
    const auto& f = c.factors[j];
    const double x = (p.at(f.name) - 0.5 * (f.low + f.high)) / (0.5 * (f.high - f.low));
    y += linear[j] * x + c.analytic_quadratic[j] * x * x;
  }
  return y * speed_rpm / 100.0;
}

struct Pair {
  fs::path dir, truth, model, model_card;
};

Pair make_pair(const std::string& name, const std::string& model_linear) {
  Pair p;
  p.dir = scratch(name);
  p.truth = p.dir / "truth";
  p.model = p.dir / "model";
  p.model_card = write_model_card(p.dir, model_linear, 0.0);
  run(builtin_campaign_card(), p.truth);
  run(p.model_card, p.model);
  return p;
}

CampaignComparison compare(const Pair& p, const std::string& out = "cmp") {
  CampaignCompareOptions o;
  o.out_dir = p.dir / out;
  o.charts = false;
  return compare_campaigns(p.truth, p.model, o);
}

const std::vector<double> model_linear_without_g{0.064, -0.100, 0.013, 0.032, -0.146, 0.043, 0.0};

}  // namespace

TEST(CampaignCompare, PlantedMissingEffectIsFoundInSelectionOptimumAndPointErrors) {
  const Pair p = make_pair("planted", "[0.064, -0.100, 0.013, 0.032, -0.146, 0.043, 0.0]");
  const auto c = compare(p);
  // (a) the truth selects the surface energy, the model cannot
  EXPECT_FALSE(c.same_selected);
  ASSERT_EQ(c.only_in_truth.size(), 1u);
  EXPECT_EQ(c.only_in_truth[0], "jkr_surface_energy");
  // the screening effects: G's effect is 2 b_G = -0.222 kg/s in the truth (effect sd 0.002 sqrt(1/6 + 1/6)
  // = 0.0012 kg/s; 5 sd allowed) and exactly 0 in the noise-free model
  bool seen_g = false;
  for (const auto& e : c.effects)
    if (e.factor == "jkr_surface_energy") {
      seen_g = true;
      EXPECT_NEAR(e.truth_effect, 2 * jkr_linear, 5 * 0.0012);
      EXPECT_NEAR(e.model_effect, 0.0, 1e-12);
    }
  EXPECT_TRUE(seen_g);
  // (b) the model leaves G at its hold (the centre, 0.3 J/m^2); the truth surface at that point misses the target
  ASSERT_TRUE(c.cross_check_available) << c.cross_check_reason;
  EXPECT_FALSE(c.target_inside_pi) << c.truth_surface_at_model_optimum_kg_s << " [" << c.pi_low_kg_s << ", " << c.pi_high_kg_s << "]";
  for (const auto& f : c.optimum)
    if (f.name == "jkr_surface_energy") {
      EXPECT_NEAR(f.model_value, 0.3, 1e-12);
      EXPECT_TRUE(f.selected_in_truth);
      EXPECT_FALSE(f.selected_in_model);
    }
  // (c) every truth point: the model value is the polynomial recomputed here, and model − truth is the planted
  // missing term −(−0.111) x_G (n/100) up to the truth's noise (|z| < 5 for 37 draws)
  ASSERT_FALSE(c.points.empty());
  const auto truth_json = fs::path(p.truth / "campaign.json");
  for (const auto& pt : c.points) {
    ASSERT_TRUE(pt.ok) << pt.stage << " " << pt.point << ": " << pt.reason;
    EXPECT_NEAR(100 * (pt.model_kg_s - pt.truth_kg_s) / pt.truth_kg_s, pt.error_percent, 1e-9);
  }
  // parameters of each point from the written table of the truth campaign
  const auto pts = auger::io::read_csv(p.dir / "cmp" / "compare_points.csv");
  EXPECT_EQ(pts.n_rows(), c.points.size());
  // re-read the truth points' parameters through the campaign record
  std::ifstream in(truth_json);
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("points").size(), c.points.size());
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    std::map<std::string, double> par;
    for (const auto& [k, v] : j.at("points")[i].at("parameters").items()) par[k] = v.get<double>();
    const double speed = j.at("points")[i].at("speed_rpm").get<double>();
    EXPECT_NEAR(c.points[i].model_kg_s, model_polynomial(par, speed, model_linear_without_g), 1e-12);
    const double x_g = (par.at("jkr_surface_energy") - 0.3) / 0.2;
    const double planted = -jkr_linear * x_g * speed / 100.0;
    EXPECT_NEAR(c.points[i].model_kg_s - c.points[i].truth_kg_s, planted, 5 * truth_noise_sd) << "point " << i;
  }
  // the overall error is far above the noise: rms > 10 x (noise / mean flow)
  EXPECT_GT(c.errors.back().rms_percent, 10 * 100 * truth_noise_sd / 1.0);
  EXPECT_TRUE(c.model_version_matches);
  EXPECT_GT(c.model_reproduction_points, 30);
  EXPECT_EQ(c.model_reproduction_max_rel, 0.0);  // deterministic model, same inputs
  for (const char* f : {"compare.json", "compare.md", "compare_points.csv"}) EXPECT_TRUE(fs::exists(p.dir / "cmp" / f)) << f;
  fs::remove_all(p.dir);
}

TEST(CampaignCompare, NothingPlantedMeansAgreementWithinTheTruthNoise) {
  const Pair p = make_pair("agree", "[0.064, -0.100, 0.013, 0.032, -0.146, 0.043, -0.111]");
  const auto c = compare(p);
  EXPECT_TRUE(c.same_selected);
  EXPECT_TRUE(c.only_in_truth.empty());
  EXPECT_TRUE(c.only_in_model.empty());
  ASSERT_TRUE(c.cross_check_available) << c.cross_check_reason;
  // The model's optimum is a point where the true polynomial is 0.805 exactly (deterministic model, same
  // polynomial), so the truth surface there errs only by its estimation error, sd = sigma sqrt(h) <= sigma inside
  // the design: 4 sigma bounds it. (Whether 0.805 falls inside the PI is a 95 % event that rests on the surface's
  // residual mean square; for this seed it is underestimated and the comparison says so in a note.)
  EXPECT_LT(std::abs(c.truth_surface_at_model_optimum_kg_s - 0.805), 4 * truth_noise_sd);
  EXPECT_LE(c.max_abs_coded, 1.0 + 1e-9);
  // the differences are the truth's noise: in truth standard errors, |z| > 2 for ~4.6 % of points; more than 6 of
  // ~37 has probability < 0.2 %
  const auto& all = c.errors.back();
  EXPECT_GT(all.points, 30);
  EXPECT_LE(all.beyond_two_std_errors, 6);
  EXPECT_LT(all.rms_percent, 3 * 100 * truth_noise_sd / 0.8);  // noise 0.002 on flows of 0.5-1.4 kg/s
  for (const auto& pt : c.points) EXPECT_LT(std::abs(pt.error_in_std_errors), 5) << pt.stage << " " << pt.point;
  fs::remove_all(p.dir);
}

TEST(CampaignCompare, BadInputIsRefusedWithTheFileAndTheFix) {
  const Pair p = make_pair("bad", "[0.064, -0.100, 0.013, 0.032, -0.146, 0.043, -0.111]");
  CampaignCompareOptions o;
  o.out_dir = p.dir / "cmp";
  o.charts = false;
  // not a campaign directory
  try {
    compare_campaigns(p.dir, p.model, o);
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("campaign.json"), std::string::npos) << e.what();
  }
  // the model campaign copied to `name` with its campaign.json edited: refused with `expected` in the message
  auto refused_after_edit = [&](const std::string& name, const std::function<void(nlohmann::json&)>& edit, const std::string& expected) {
    fs::copy(p.model, p.dir / name, fs::copy_options::recursive);
    nlohmann::json j;
    {
      std::ifstream in(p.dir / name / "campaign.json");
      j = nlohmann::json::parse(in);
    }
    edit(j);
    std::ofstream(p.dir / name / "campaign.json") << j.dump();
    try {
      compare_campaigns(p.truth, p.dir / name, o);
      ADD_FAILURE() << name << ": expected InputError";
    } catch (const auger::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  refused_after_edit("old", [](nlohmann::json& j) { j.erase("points"); }, "run the campaign again");  // an older auger
  refused_after_edit("other", [](nlohmann::json& j) { j["screening"]["effects"][0]["factor"] = "pp_cohesion"; }, "different factors");
  // the model card changed after the campaign: compared, with a note that the model is not the one that ran
  {
    std::ofstream(p.model_card, std::ios::app) << "\n# edited\n";
    const auto c = compare(p, "cmp_edited");
    EXPECT_TRUE(c.model_version_matches);  // a comment does not change the analytic polynomial's identity
    write_model_card(p.dir, "[0.064, -0.100, 0.013, 0.032, -0.146, 0.043, -0.2]", 0.0);
    const auto d = compare(p, "cmp_changed");
    EXPECT_FALSE(d.model_version_matches);
    ASSERT_FALSE(d.notes.empty());
    EXPECT_GT(d.model_reproduction_max_rel, 1e-3);
  }
  // the model card is gone
  fs::remove(p.model_card);
  try {
    compare_campaigns(p.truth, p.model, o);
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  fs::remove_all(p.dir);
}

TEST(CampaignCompare, TruthCampaignStoppedAtScreeningIsStillComparedPointByPoint) {
  // truth: only the flour-steel friction matters (one significant factor: the campaign stops after screening, as
  // the wheat-flour DEM campaign did); model: the demonstration polynomial without noise
  Pair p;
  p.dir = scratch("stopped");
  p.truth = p.dir / "truth";
  p.model = p.dir / "model";
  const fs::path truth_card = p.dir / "truth.toml";
  {
    std::string t = std::regex_replace(demo_text(), std::regex("\nlinear = [^\n]*"), "\nlinear = [0.0, 0.0, 0.0, 0.0, -0.146, 0.0, 0.0]");
    t = std::regex_replace(t, std::regex("\nquadratic = [^\n]*"), "\nquadratic = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]");
    std::ofstream(truth_card) << t;
  }
  p.model_card = write_model_card(p.dir, "[0.064, -0.100, 0.013, 0.032, -0.146, 0.043, -0.111]", 0.0);
  EXPECT_THROW(run(truth_card, p.truth), auger::ModelError);
  run(p.model_card, p.model);
  const auto c = compare(p);
  EXPECT_NE(c.truth_stopped.find("stopped at the screening stage"), std::string::npos) << c.truth_stopped;
  EXPECT_TRUE(c.model_stopped.empty());
  EXPECT_FALSE(c.same_selected);
  EXPECT_FALSE(c.cross_check_available);
  // the 13 screening points: model − truth is the model's extra terms (all but E) up to the truth noise
  ASSERT_EQ(c.points.size(), 13u);
  std::ifstream in(p.truth / "campaign.json");
  const auto j = nlohmann::json::parse(in);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    std::map<std::string, double> par;
    for (const auto& [k, v] : j.at("points")[i].at("parameters").items()) par[k] = v.get<double>();
    const double truth_exact = model_polynomial(par, 100, {0.0, 0.0, 0.0, 0.0, -0.146, 0.0, 0.0}) -
                               // model_polynomial adds the demo card's quadratic terms; the truth card has none
                               (model_polynomial(par, 100, std::vector<double>(7, 0.0)) - 1.0);
    EXPECT_NEAR(c.points[i].truth_kg_s, truth_exact, 5 * truth_noise_sd) << "point " << i;
    EXPECT_NEAR(c.points[i].model_kg_s, model_polynomial(par, 100, {0.064, -0.100, 0.013, 0.032, -0.146, 0.043, -0.111}), 1e-12);
  }
  fs::remove_all(p.dir);
}

// The campaign pipeline on a planted response surface: a quadratic in three of the study's seven factors (actual
// units) plus seeded noise of 0.001 kg/s. Checks each stage against what the planted surface implies, the cache
// (no evaluation on a second run), a real SIGKILL mid-campaign followed by a resume, and failing runs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "auger/core/error.hpp"
#include "auger/io/chart.hpp"
#include "auger/pipeline/campaign.hpp"
#include "auger/stats/distributions.hpp"

namespace fs = std::filesystem;
using namespace auger::pipeline;

namespace {

constexpr double noise_sd = 1e-3;  // kg/s

// Planted surface, actual units: Q = 1.6 − 0.9 B − 1.0 E − 0.8 G + 0.5 B² + 0.4 E² + 0.6 G² + 0.1 B E
// (B, E: flour–flour and flour–steel static friction, G: JKR surface energy). A, C, D, F have no effect.
double planted(double b, double e, double g) {
  return 1.6 - 0.9 * b - 1.0 * e - 0.8 * g + 0.5 * b * b + 0.4 * e * e + 0.6 * g * g + 0.1 * b * e;
}
double planted_input(const EvaluationInput& in) {
  return planted(in.parameter("pp_static_friction"), in.parameter("pw_static_friction"), in.parameter("jkr_surface_energy"));
}

const char* card_text = R"(
[campaign]
title = "planted surface"
backend = "analytic"
seed = 7
[target]
mass_flow_kg_s = 0.805
speed_rpm = 100
[[factor]]
name = "pp_restitution"
low = 0.15
high = 0.3
[[factor]]
name = "pp_static_friction"
low = 0.2
high = 0.4
[[factor]]
name = "pp_rolling_friction"
low = 0.05
high = 0.1
[[factor]]
name = "pw_restitution"
low = 0.15
high = 0.3
[[factor]]
name = "pw_static_friction"
low = 0.2
high = 0.4
[[factor]]
name = "pw_rolling_friction"
low = 0.1
high = 0.2
[[factor]]
name = "jkr_surface_energy"
low = 0.1
high = 0.5
[[fixed]]
name = "particle_density_kg_m3"
value = 1320
[verification]
replicates = 3
)";

CampaignCard card() { return parse_campaign_card(card_text, "planted.toml"); }

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("auger_campaign_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), {}};
}

CampaignOptions opts(const fs::path& dir, int jobs = 2) {
  CampaignOptions o;
  o.out_dir = dir / "report";
  o.cache_dir = dir / "cache";
  o.jobs = jobs;
  o.charts = false;
  return o;
}

AnalyticEvaluator planted_evaluator() { return AnalyticEvaluator("planted-quadratic-BEG", planted_input, noise_sd); }

/// The reference run, computed once for all tests.
struct Reference {
  fs::path dir;
  CampaignOutcome outcome;
  long calls = 0;
  std::string json;
};
const Reference& reference() {
  static const Reference r = [] {
    Reference x;
    x.dir = scratch("reference");
    auto ev = planted_evaluator();
    x.outcome = run_campaign(card(), ev, opts(x.dir));
    x.calls = ev.calls();
    x.json = slurp(x.dir / "report" / "campaign.json");
    return x;
  }();
  return r;
}

}  // namespace

TEST(Campaign, ScreeningPicksExactlyThePlantedFactors) {
  const auto& o = reference().outcome;
  const std::set<std::string> got(o.selected.begin(), o.selected.end());
  EXPECT_EQ(got, (std::set<std::string>{"pp_static_friction", "pw_static_friction", "jkr_surface_energy"}));
  // inactive factors: |effect| is pure noise plus aliased B:E (0.1·0.1·0.1 = 0.001 coded, ±1/3 of it), far below the actives
  for (const auto& t : o.screening.terms)
    if (!t.dummy && !got.count(t.name)) {
      EXPECT_LT(std::abs(t.effect), 0.01) << t.name;
    }
}

TEST(Campaign, PathMovesTowardTheTarget) {
  const auto& o = reference().outcome;
  // centre (0.3, 0.3, 0.3): Q = 0.934 > 0.805, so the campaign descends
  EXPECT_NEAR(o.centre_mass_flow_kg_s, planted(0.3, 0.3, 0.3), 5 * noise_sd);
  EXPECT_EQ(o.direction, auger::stats::PathDirection::descent);
  ASSERT_GE(o.path.size(), 3u);
  EXPECT_LT(o.path[1].mass_flow_kg_s, o.path[0].mass_flow_kg_s);
  EXPECT_LT(std::abs(o.path[static_cast<std::size_t>(o.best_step)].mass_flow_kg_s - 0.805),
            std::abs(o.path[0].mass_flow_kg_s - 0.805));
  // the best step's neighbours bracket the target: they bound the response-surface design
  double lo = 1e9, hi = -1e9;
  for (const auto& p : {o.path[static_cast<std::size_t>(std::max(0, o.best_step - 1))],
                        o.path[static_cast<std::size_t>(std::min<int>(o.best_step + 1, static_cast<int>(o.path.size()) - 1))]}) {
    lo = std::min(lo, p.mass_flow_kg_s);
    hi = std::max(hi, p.mass_flow_kg_s);
  }
  EXPECT_LT(lo, 0.805);
  EXPECT_GT(hi, 0.805);
}

TEST(Campaign, BoxBehnkenFitRecoversPlantedCoefficients) {
  const auto& o = reference().outcome;
  const auto& fit = o.full_fit;
  ASSERT_EQ(fit.factor_names.size(), 3u);
  EXPECT_EQ(fit.n, 15);  // 12 edge midpoints + 3 centre runs
  // planted coefficients by monomial, in the fit's factor order
  std::map<std::string, int> idx;
  for (std::size_t j = 0; j < 3; ++j) idx[fit.factor_names[j]] = static_cast<int>(j);
  const int b = idx.at("pp_static_friction"), e = idx.at("pw_static_friction"), g = idx.at("jkr_surface_energy");
  auto planted_coef = [&](const std::vector<int>& ex) {
    auto is = [&](std::vector<int> want) { return ex == want; };
    std::vector<int> z(3, 0);
    auto m = [&](int i, int p, int k = -1, int q = 0) {
      auto v = z;
      v[static_cast<std::size_t>(i)] = p;
      if (k >= 0) v[static_cast<std::size_t>(k)] = q;
      return v;
    };
    if (is(z)) return 1.6;
    if (is(m(b, 1))) return -0.9;
    if (is(m(e, 1))) return -1.0;
    if (is(m(g, 1))) return -0.8;
    if (is(m(b, 2))) return 0.5;
    if (is(m(e, 2))) return 0.4;
    if (is(m(g, 2))) return 0.6;
    if (is(m(b, 1, e, 1))) return 0.1;
    return 0.0;
  };
  // 99 % intervals (t on the residual df): with 10 coefficients a 95 % interval would miss one in two campaigns
  const double tq = auger::stats::t_quantile(0.995, fit.residual_df);
  ASSERT_EQ(fit.actual_coefficients.size(), 10u);
  for (const auto& c : fit.actual_coefficients) {
    ASSERT_TRUE(c.std_error.has_value());
    const double want = planted_coef(c.monomial.exponents);
    EXPECT_NEAR(c.estimate, want, tq * *c.std_error) << c.term;
  }
}

TEST(Campaign, OptimumHitsTargetAndVerificationAgreesWithinPI) {
  const auto& o = reference().outcome;
  EXPECT_NEAR(o.optimum.prediction.value, 0.805, 1e-6);
  // the planted surface at the optimum: off by the fit's error only (a few noise standard deviations)
  const auto& f = o.full_fit.factor_names;
  std::map<std::string, double> x;
  for (std::size_t j = 0; j < f.size(); ++j) x[f[j]] = o.optimum.actual(static_cast<Eigen::Index>(j));
  EXPECT_NEAR(planted(x["pp_static_friction"], x["pw_static_friction"], x["jkr_surface_energy"]), 0.805, 5 * noise_sd);
  EXPECT_TRUE(o.verification_within_pi);
  EXPECT_EQ(o.verification_runs_kg_s.size(), 3u);
  EXPECT_LT(std::abs(o.verification_error_percent), 1.0);
  EXPECT_LE(o.verification_ci_low, o.verification_mean_kg_s);
  EXPECT_GE(o.verification_ci_high, o.verification_mean_kg_s);
  // speed sweep: the planted surface has no speed dependence; every speed reproduces the verification level
  ASSERT_EQ(o.sweep_mass_flow_kg_s.size(), 5u);
  for (double q : o.sweep_mass_flow_kg_s) EXPECT_NEAR(q, 0.805, 6 * noise_sd);
  EXPECT_TRUE(o.failed.empty());
  for (const char* f2 : {"summary.md", "campaign.json", "screening.json", "steepest_path.csv", "fit_full.json", "fit_reduced.json",
                         "optimum.json", "verification.json", "speed_sweep.csv", "runs.json"})
    EXPECT_TRUE(fs::exists(reference().dir / "report" / f2)) << f2;
}

TEST(Campaign, SecondRunPerformsZeroEvaluations) {
  const auto& ref = reference();
  auto ev = planted_evaluator();
  auto o = opts(ref.dir);
  o.out_dir = ref.dir / "report2";
  const auto out = run_campaign(card(), ev, o);
  EXPECT_EQ(ev.calls(), 0);
  EXPECT_EQ(out.runner.cache_hits, out.runner.runs);
  EXPECT_EQ(slurp(o.out_dir / "campaign.json"), ref.json);
}

TEST(Campaign, KilledCampaignResumesToIdenticalResults) {
  const auto& ref = reference();
  const auto dir = scratch("killed");
  const long k = 20;  // SIGKILL during the 20th evaluation: screening and path done, response surface started
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    long calls = 0;
    AnalyticEvaluator dying("planted-quadratic-BEG", [&](const EvaluationInput& in) {
      if (++calls == k) ::raise(SIGKILL);
      return planted_input(in);
    }, noise_sd);
    try {
      run_campaign(card(), dying, opts(dir, 1));
    } catch (...) {
    }
    ::_exit(0);  // not reached when the kill happened
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child was expected to die by SIGKILL";
  EXPECT_EQ(WTERMSIG(status), SIGKILL);
  auto ev = planted_evaluator();
  const auto out = run_campaign(card(), ev, opts(dir, 2));
  EXPECT_EQ(ev.calls(), ref.calls - (k - 1)) << "the resumed campaign reruns only what the killed one had not finished";
  EXPECT_EQ(slurp(dir / "report" / "campaign.json"), ref.json);
}

namespace {
/// Selects the n-th distinct run (by seed) the evaluator sees; stays selected on retries.
FlakyEvaluator::Selector nth_run(int n) {
  auto state = std::make_shared<std::pair<int, std::optional<std::uint64_t>>>(0, std::nullopt);
  return [state, n](const EvaluationInput& in) {
    if (!state->second && ++state->first == n) state->second = in.seed;
    return state->second && *state->second == in.seed;
  };
}
}  // namespace

TEST(Campaign, RunFailingOnceIsRetriedAndChangesNothing) {
  const auto dir = scratch("flaky1");
  auto inner = planted_evaluator();
  FlakyEvaluator flaky(inner, nth_run(3), 1);
  const auto out = run_campaign(card(), flaky, opts(dir, 1));
  EXPECT_EQ(flaky.failures_injected(), 1);
  EXPECT_EQ(out.runner.retries, 1);
  EXPECT_TRUE(out.failed.empty());
  EXPECT_EQ(slurp(dir / "report" / "campaign.json"), reference().json);
}

TEST(Campaign, RunFailingTwiceIsDroppedAndTheCampaignCompletes) {
  const auto dir = scratch("flaky2");
  auto inner = planted_evaluator();
  // 13 screening runs + the path centre + 5 path steps = 19: the 20th run is the first Box–Behnken run
  FlakyEvaluator flaky(inner, nth_run(20), 2);
  const auto out = run_campaign(card(), flaky, opts(dir, 1));
  ASSERT_EQ(out.failed.size(), 1u);
  EXPECT_EQ(out.failed[0].stage, "response_surface");
  EXPECT_EQ(out.failed[0].point, 1);
  EXPECT_NE(out.failed[0].reason.find("solver error"), std::string::npos) << out.failed[0].reason;
  EXPECT_EQ(out.full_fit.n, 14);
  EXPECT_NEAR(out.optimum.prediction.value, 0.805, 1e-6);
  const auto summary = slurp(dir / "report" / "summary.md");
  EXPECT_NE(summary.find("dropped from the fit"), std::string::npos);
  EXPECT_NE(slurp(dir / "report" / "failed_points.csv").find("response_surface,1,"), std::string::npos);
}

TEST(Campaign, TooFewScreeningRunsStopsWithAClearMessage) {
  const auto dir = scratch("toofew");
  auto inner = planted_evaluator();
  FlakyEvaluator flaky(inner, [](const EvaluationInput&) { return true; }, 100);
  try {
    run_campaign(card(), flaky, opts(dir, 2));
    FAIL() << "expected a ModelError";
  } catch (const auger::ModelError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("0 of 13 runs succeeded"), std::string::npos) << m;
  }
  // the stopped campaign still leaves its record: campaign.json with a "stopped" entry and every (failed) point
  const std::string j = slurp(dir / "report" / "campaign.json");
  EXPECT_NE(j.find("\"stopped\""), std::string::npos);
  EXPECT_NE(j.find("\"stage\": \"screening\""), std::string::npos) << j.substr(0, 400);
  EXPECT_NE(slurp(dir / "report" / "summary.md").find("Campaign stopped at the screening stage"), std::string::npos);
}

TEST(CampaignCard, SchemaRejectsBadCards) {
  EXPECT_THROW(parse_campaign_card("[campaign]\ntitle='x'\nbackend='magic'\n[target]\n", "bad.toml"), auger::InputError);
  std::string t = card_text;
  t += "\n[screening]\nrunz = 12\n";
  EXPECT_THROW(parse_campaign_card(t, "typo.toml"), auger::InputError);
  std::string dem = card_text;
  dem.replace(dem.find("\"analytic\""), 10, "\"dem\"");
  EXPECT_THROW(parse_campaign_card(dem, "dem.toml"), auger::InputError);  // backend dem names no [dem] case
  // an extension cap below the planned run: named with its key and the fix
  std::string cap = card_text;
  cap += "warmup_revolutions = 3\nsteady_revolutions = 10\nmax_revolutions = 12\n";
  try {
    parse_campaign_card(cap, "cap.toml");
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("[verification] max_revolutions"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at least warmup_revolutions + steady_revolutions"), std::string::npos)
        << e.what();
  }
  cap.replace(cap.find("max_revolutions = 12"), 20, "max_revolutions = 13");
  EXPECT_NO_THROW(parse_campaign_card(cap, "cap.toml"));
}

TEST(CampaignCard, BuiltInCardsLoad) {
  for (const char* name : {"analytic_demo.toml", "wheat_flour_reference.toml", "wheat_flour_study.toml"}) {
    const auto c = load_campaign_card(fs::path(AUGER_SOURCE_DIR) / "models" / "campaigns" / name);
    EXPECT_EQ(c.factors.size(), 7u) << name;
    EXPECT_DOUBLE_EQ(c.target_mass_flow_kg_s, 0.805);
    EXPECT_DOUBLE_EQ(c.bulk_density_kg_m3, 500.13);
  }
}

TEST(Campaign, SpeedSweepAgainstMeasuredCsvAndPathStopsAtAllowedRange) {
  const auto dir = scratch("sweep");
  // JKR may not exceed 0.5 J/m^2 (the study's Table 1): with base step 1 coded (0.2 J/m^2) the path can take one step
  std::string text = card_text;
  const auto pos = text.find("high = 0.5\n");
  ASSERT_NE(pos, std::string::npos);
  text.insert(pos + 11, "allowed_max = 0.5\n");
  text += "\n[speed_sweep]\nspeeds_rpm = [60, 100, 140]\nmeasured_csv = \"measured.csv\"\n";
  std::ofstream(dir / "card.toml") << text;
  // "measured" values: arbitrary numbers; the error column must be 100 (Q_sim − Q_meas)/Q_meas
  std::ofstream(dir / "measured.csv") << "speed_rpm,mass_flow_kg_s\n60,0.5\n100,0.8\n";
  const auto c = load_campaign_card(dir / "card.toml");
  auto ev = planted_evaluator();
  const auto out = run_campaign(c, ev, opts(dir));
  for (const auto& p : out.path) EXPECT_LE(p.actual(static_cast<Eigen::Index>(std::find(out.selected.begin(), out.selected.end(),
                                                                                         "jkr_surface_energy") - out.selected.begin())),
                                           0.5 + 1e-12);
  ASSERT_EQ(out.path.size(), 2u);  // centre (G 0.3) and step 1 (G 0.5); step 2 (G 0.7) is not run
  bool noted = false;
  for (const auto& n : out.notes) noted = noted || n.find("allowed range") != std::string::npos;
  EXPECT_TRUE(noted);
  ASSERT_EQ(out.sweep_speeds_rpm.size(), 3u);
  EXPECT_NEAR(out.sweep_error_percent[0], 100 * (out.sweep_mass_flow_kg_s[0] - 0.5) / 0.5, 1e-12);
  EXPECT_NEAR(out.sweep_error_percent[1], 100 * (out.sweep_mass_flow_kg_s[1] - 0.8) / 0.8, 1e-12);
  EXPECT_TRUE(std::isnan(out.sweep_error_percent[2])) << "no measurement at 140 r/min";
  EXPECT_NE(slurp(dir / "report" / "speed_sweep.csv").find("60,"), std::string::npos);
}

TEST(Campaign, ChartsAreDrawnWhenGnuplotIsAvailable) {
  if (!auger::io::chart_renderer_available()) GTEST_SKIP() << "gnuplot not on PATH";
  const auto dir = scratch("charts");
  auto ev = planted_evaluator();
  auto o = opts(dir);
  o.charts = true;
  run_campaign(card(), ev, o);
  for (const char* png : {"screening_pareto.png", "steepest_path.png", "response_surface_predicted_vs_actual.png",
                          "response_surface_contour.png", "speed_sweep.png"}) {
    ASSERT_TRUE(fs::exists(dir / "report" / png)) << png;
    // a PNG starts with the 8-byte signature 89 50 4E 47 0D 0A 1A 0A
    EXPECT_EQ(slurp(dir / "report" / png).substr(1, 3), "PNG") << png;
  }
}

TEST(Campaign, ReplicatesAreAveragedWithTheirOwnSeeds) {
  const auto dir = scratch("replicates");
  std::string text = card_text;
  text.replace(text.find("seed = 7"), 8, "seed = 7\nreplicates = 2");
  const auto c = parse_campaign_card(text, "replicates.toml");
  auto ev = planted_evaluator();
  const auto out = run_campaign(c, ev, opts(dir));
  const auto& ref = reference().outcome;
  // every design point twice (screening 13, path 6, Box–Behnken 15, sweep 5), verification runs its own 3
  EXPECT_EQ(out.runner.runs, 2 * (13 + static_cast<long>(out.path.size()) + 15 + 5) + 3);
  EXPECT_EQ(ev.calls(), out.runner.runs);  // distinct seeds: no replicate is a cache hit of another
  EXPECT_EQ(std::set<std::string>(out.selected.begin(), out.selected.end()),
            std::set<std::string>(ref.selected.begin(), ref.selected.end()));
  // the mean of two replicates has noise sd/√2: the centre response stays within 5 of those of the planted value
  EXPECT_NEAR(out.centre_mass_flow_kg_s, planted(0.3, 0.3, 0.3), 5 * noise_sd / std::sqrt(2.0));
  EXPECT_NE(out.centre_mass_flow_kg_s, ref.centre_mass_flow_kg_s);
}

TEST(Campaign, TargetAboveTheCentreResponseClimbs) {
  const auto dir = scratch("ascent");
  std::string text = card_text;
  text.replace(text.find("mass_flow_kg_s = 0.805"), 22, "mass_flow_kg_s = 1.1");
  auto ev = planted_evaluator();
  const auto out = run_campaign(parse_campaign_card(text, "ascent.toml"), ev, opts(dir));
  EXPECT_EQ(out.direction, auger::stats::PathDirection::ascent);  // centre 0.934 < 1.1
  ASSERT_GE(out.path.size(), 2u);
  EXPECT_GT(out.path[1].mass_flow_kg_s, out.path[0].mass_flow_kg_s);
  // every planted slope is negative at the centre, so climbing lowers every selected factor
  for (Eigen::Index j = 0; j < out.path[1].actual.size(); ++j) EXPECT_LT(out.path[1].actual(j), out.path[0].actual(j));
  EXPECT_NEAR(out.optimum.prediction.value, 1.1, 1e-6);
  const auto& f = out.full_fit.factor_names;
  std::map<std::string, double> x;
  for (std::size_t j = 0; j < f.size(); ++j) x[f[j]] = out.optimum.actual(static_cast<Eigen::Index>(j));
  EXPECT_NEAR(planted(x["pp_static_friction"], x["pw_static_friction"], x["jkr_surface_energy"]), 1.1, 5 * noise_sd);
}

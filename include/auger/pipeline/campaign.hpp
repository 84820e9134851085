#pragma once
// `auger campaign run`: the reference study's whole calibration method with live model evaluations —
//   (1) bulk-density calibration (backend-specific; reported as not available for the analytic backend),
//   (2) Plackett–Burman screening of all factors with dummy columns; significant = p < alpha against the
//       dummy-column error, at most `max_factors` of them by rank,
//   (3) steepest ascent/descent from the design centre with coefficient-proportional steps toward the measured
//       target (ascent when the centre response is below the target, else descent); the step closest to the
//       target and its neighbours bound the next design,
//   (4) Box–Behnken design around it, quadratic fit, hierarchical backward elimination, optimisation to the
//       target (stated solution rule), prediction interval at the optimum,
//   (5) verification runs at the optimum: error against the measured value with its confidence interval,
//   (6) speed sweep with the calibrated parameters (against measured data where a CSV is given).
// Every design point goes through a Runner (parallel, cached, resumable). Each stage's table, fit, ANOVA and chart
// is written into the report directory. Card keys: docs/campaigns.md and the schema below.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auger/io/schema.hpp"
#include "auger/pipeline/evaluator.hpp"
#include "auger/pipeline/runner.hpp"
#include "auger/stats/anova.hpp"
#include "auger/stats/design.hpp"
#include "auger/stats/optimize.hpp"
#include "auger/stats/screening.hpp"
#include "auger/stats/steepest_path.hpp"

namespace auger::pipeline {

/// Schema of a campaign card (models/campaigns/*.toml).
const io::TableSpec& campaign_card_spec();

/// One factor of the campaign with its screening range and its physically allowed range.
struct CampaignFactor {
  std::string name, description, unit;
  double low = 0, high = 0;        ///< screening levels (coded −1, +1), actual units
  double allowed_min = 0, allowed_max = 0;  ///< the path is never continued outside [allowed_min, allowed_max]
  std::optional<double> hold;      ///< value used after screening when not selected (default: centre)
};

/// A validated campaign card.
struct CampaignCard {
  std::filesystem::path source;
  std::string title, material, geometry, run_mode;
  std::string backend;             ///< "analytic", "dem" or "reduced"
  double target_mass_flow_kg_s = 0.805, target_speed_rpm = 100, bulk_density_kg_m3 = 500.13;
  double confidence = 0.95;
  std::uint64_t seed = 1;
  int replicates = 1;              ///< runs per design point (different seeds); the response is their mean
  std::vector<CampaignFactor> factors;
  std::vector<std::pair<std::string, double>> fixed;  ///< fixed parameters (name, value)
  // screening
  int screening_runs = 12, screening_centre_runs = 1;
  std::string dummy_prefix = "V";
  double significance_alpha = 0.01;
  int max_factors = 3;
  // path
  double base_step_coded = 1.0;    ///< step of the base factor (largest |coefficient|) in its coded units
  int path_steps = 5, path_max_steps = 10;
  // response surface
  int bbd_centre_runs = 3;
  std::string model = "quadratic";
  double alpha_out = 0.05;
  std::string solution_rule = "nearest-centre";
  // verification, sweep
  int verification_replicates = 3;
  std::filesystem::path verification_case;  ///< DEM case of the study's verification and sweep (empty: dem_case)
  DemRunLength verification_run_length, sweep_run_length;  ///< in revolutions (inactive: the case's duration)
  std::vector<double> sweep_speeds_rpm{60, 80, 100, 120, 140};
  std::filesystem::path measured_sweep_csv;  ///< columns speed_rpm, mass_flow_kg_s (empty: none)
  // dem backend: the case card and the cohesion scaling rule; reduced backend: the model card
  std::filesystem::path dem_case;
  std::string dem_cohesion_scaling = "none";
  double dem_original_radius_m = 5e-5;
  std::filesystem::path reduced_card;
  // analytic backend: y = intercept + Σ linear_j x_j + Σ quadratic_j x_j² (x coded on the screening ranges),
  // times (speed/target speed)^speed_exponent, plus Gaussian noise
  double analytic_intercept = 0;
  std::vector<double> analytic_linear, analytic_quadratic;
  double analytic_speed_exponent = 1, analytic_noise_sd = 0;

  std::string case_id() const { return material + "|" + geometry + "|" + run_mode; }
};

CampaignCard load_campaign_card(const std::filesystem::path& path);
CampaignCard parse_campaign_card(const std::string& text, const std::string& source);

/// The evaluator a card names (analytic polynomial, DemEvaluator on [dem] case, ReducedEvaluator on [reduced]
/// card). Throws InputError for a missing case/model file or a parameter name the backend has no input for.
std::unique_ptr<Evaluator> make_evaluator(const CampaignCard& card);

struct CampaignOptions {
  std::filesystem::path out_dir;    ///< report directory
  std::filesystem::path cache_dir;  ///< run cache (empty: out_dir/cache)
  int jobs = 1;
  bool charts = true;
  std::function<void(const std::string&)> progress;
  ProgressSink* progress_sink = nullptr;  ///< each stage's points (RunnerOptions::progress_sink); may be null
  Distribution* distribution = nullptr;  ///< MPI ranks (mpi_executor.hpp); null: local
};

/// A point that failed and was dropped from its stage's analysis.
struct FailedPoint {
  std::string stage;
  int point = 0;  ///< 1-based within the stage
  std::string reason;
};

struct PathRun {
  int step = 0;
  Eigen::VectorXd actual;  ///< selected factors
  double mass_flow_kg_s = 0;
  bool ok = true;
};

struct CampaignOutcome {
  // screening
  stats::ScreeningResult screening;
  std::vector<std::string> selected;          ///< selected factor names, by rank
  // path
  double centre_mass_flow_kg_s = 0;
  stats::PathDirection direction = stats::PathDirection::ascent;
  std::vector<PathRun> path;
  int best_step = 0;
  // response surface
  std::vector<stats::Factor> rs_factors;      ///< selected factors with the path-derived ranges
  stats::RegressionFit full_fit, reduced_fit;
  stats::AnovaResult full_anova, reduced_anova;
  std::vector<stats::EliminationStep> eliminated;
  stats::OptimumResult optimum;
  bool target_reached = true;                 ///< false: the target is outside the fitted surface's range; optimum = closest point
  std::map<std::string, double> calibrated;   ///< every parameter at the optimum (selected factors, holds, fixed)
  // verification
  std::vector<double> verification_runs_kg_s;
  double verification_mean_kg_s = 0, verification_error_percent = 0;
  double verification_ci_low = 0, verification_ci_high = 0;  ///< of the mean (NaN with one run and no SE)
  bool verification_within_pi = false;
  // sweep
  std::vector<double> sweep_speeds_rpm, sweep_mass_flow_kg_s, sweep_measured_kg_s, sweep_error_percent;
  // bookkeeping
  std::vector<FailedPoint> failed;
  RunnerStatistics runner;
  std::vector<std::string> files;             ///< report files, relative to out_dir
  std::vector<std::string> notes;             ///< skipped stages, dropped points, truncated paths
};

/// Runs the campaign with the given evaluator (tests) ...
CampaignOutcome run_campaign(const CampaignCard& card, Evaluator& evaluator, const CampaignOptions& options);
/// ... or with the card's own backend.
CampaignOutcome run_campaign(const CampaignCard& card, const CampaignOptions& options);

/// The built-in demonstration card (analytic backend, the study's factor set): models/campaigns/analytic_demo.toml.
std::filesystem::path builtin_campaign_card();

}  // namespace auger::pipeline

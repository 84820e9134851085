#pragma once
// `auger campaign compare`: the same campaign card run on two backends — the truth (normally the DEM) and the
// model (normally the reduced screw-throughput model) — compared the way issue #6 asks:
//   (a) are the significant factors of the screening the same;
//   (b) is the model's optimum within the truth's uncertainty: the truth campaign's response surface (its reduced
//       quadratic, refitted here from the recorded design points) predicts the response at the model campaign's
//       calibrated point with a prediction interval (Montgomery, Design and Analysis of Experiments, 8th ed.,
//       §10.6); the model optimum is consistent when the measured target lies inside that interval; per factor,
//       the difference of the two optima in actual units and in the truth design's coded half-ranges;
//   (c) the model's error at each truth point: the model campaign's own evaluator, rebuilt from its card, is run at
//       every point the truth campaign evaluated (screening, path, response surface, verification, speed sweep),
//       with the error in per cent and in units of the truth run's standard error; rms, bias and maximum by stage.
// Inputs are the two report directories (their campaign.json). Output: compare.json, compare.md,
// compare_points.csv and, with charts, compare_parity.png (model against truth at every point) and
// compare_errors.png (error against point, by stage).
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auger/pipeline/evaluator.hpp"

namespace auger::pipeline {

struct CampaignCompareOptions {
  std::filesystem::path out_dir;  ///< report directory (created; files in it are replaced)
  bool charts = true;
  /// Evaluator of the model side; null: rebuilt from the model campaign's card (its recorded backend).
  Evaluator* model_evaluator = nullptr;
  std::function<void(const std::string&)> progress;
};

/// One truth point re-evaluated on the model.
struct ComparedPoint {
  std::string stage;
  int point = 0;                    ///< 1-based within the stage, as in the truth campaign
  double speed_rpm = 0;
  double truth_kg_s = 0;            ///< mean of the truth point's replicates
  double truth_std_error_kg_s = 0;  ///< of that mean (NaN when unknown)
  double model_kg_s = 0;            ///< NaN when the model failed
  double error_percent = 0;         ///< 100 (model − truth) / truth
  double error_in_std_errors = 0;   ///< (model − truth) / truth_std_error (NaN when unknown)
  bool ok = false;                  ///< both sides have a value
  std::string reason;               ///< why not
};

/// Error statistics of a group of points.
struct ErrorSummary {
  std::string group;                ///< stage name or "all"
  int points = 0;
  double rms_percent = 0, bias_percent = 0, max_abs_percent = 0;
  int beyond_two_std_errors = 0;    ///< points whose |model − truth| exceeds 2 truth standard errors
};

struct FactorOptimum {
  std::string name;
  double truth_value = 0, model_value = 0;  ///< calibrated values (a selected factor's optimum or its hold)
  bool selected_in_truth = false, selected_in_model = false;
  double difference = 0;                     ///< model − truth, actual units
  /// difference / half-range of the truth response-surface design for this factor (NaN when the truth surface
  /// does not contain it)
  double difference_in_truth_half_ranges = 0;
};

/// One factor's screening effect (mean at +1 minus mean at −1) in both campaigns.
struct EffectComparison {
  std::string factor;
  double truth_effect = 0, truth_p = 0, model_effect = 0, model_p = 0;  ///< kg/s; p NaN when not tested
  bool selected_in_truth = false, selected_in_model = false;
};

struct CampaignComparison {
  std::string truth_backend, model_backend;
  std::string truth_stopped, model_stopped;  ///< "stopped at the <stage> stage: <reason>"; empty: finished
  std::vector<std::string> truth_selected, model_selected;
  bool same_selected = false;                ///< the same set (order aside)
  std::vector<std::string> only_in_truth, only_in_model;
  std::vector<EffectComparison> effects;     ///< screening effects, truth factor order (empty: a campaign did not screen)
  std::vector<FactorOptimum> optimum;
  // (b) the truth surface at the model optimum
  bool cross_check_available = false;
  std::string cross_check_reason;            ///< why not, when unavailable
  double truth_surface_at_model_optimum_kg_s = 0, pi_low_kg_s = 0, pi_high_kg_s = 0;
  double max_abs_coded = 0;                  ///< of the model optimum in the truth design's coding (> 1: extrapolated)
  bool target_inside_pi = false;
  double truth_residual_sd_kg_s = std::nan("");    ///< sqrt(MSE) of the truth surface
  double truth_run_std_error_kg_s = std::nan("");  ///< median standard error of its design runs (NaN: none known)
  double target_kg_s = 0;
  // (c)
  std::vector<ComparedPoint> points;
  std::vector<ErrorSummary> errors;          ///< by stage in evaluation order, then "all"
  /// Check of the rebuilt model evaluator against the model campaign's own recorded points (largest relative
  /// difference; NaN when the model campaign recorded none).
  double model_reproduction_max_rel = 0;
  int model_reproduction_points = 0;
  bool model_version_matches = false;        ///< the rebuilt evaluator's version equals the recorded one
  std::vector<std::string> findings;         ///< the answers in one line each
  std::vector<std::string> notes;
  std::vector<std::string> files;            ///< relative to out_dir
};

/// Compares the campaigns in two report directories (each holding campaign.json). Throws InputError for a missing
/// or unreadable campaign.json, one written before points were recorded, campaigns of different factor sets, cases
/// or targets, or a model card that can no longer be found.
CampaignComparison compare_campaigns(const std::filesystem::path& truth_dir, const std::filesystem::path& model_dir,
                                     const CampaignCompareOptions& options);

}  // namespace auger::pipeline

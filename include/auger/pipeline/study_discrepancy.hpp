#pragma once
// `auger study`, stage 4b: the reduced model judged against the study's DEM speed sweep by the discrepancy analysis
// (calib::judge_reduced_against_truth; docs/discrepancy.md "Study hook"). The DEM runs are the measurement, the
// reduced model's steady state at the same speeds the baseline; the verdict goes into summary.json (`discrepancy`)
// and one paragraph of summary.md. Too few runs or speeds are not hidden: the reason, and which mechanisms the
// speeds cannot test, are stated.
#include <string>
#include <vector>

#include "auger/calib/discrepancy.hpp"
#include "auger/calib/model_card.hpp"
#include "auger/io/json.hpp"

namespace auger::pipeline {

/// One DEM run of the sweep: speed, mean mass flow and the half-width of its 95 % CI (NaN when unknown).
struct SweepObservation {
  double speed_rpm = 0;
  double mass_flow_kg_s = 0;
  double ci95_kg_s = 0;
};

struct StudyDiscrepancy {
  std::string markdown;            ///< section heading and one paragraph (plus the analysis' sentences as a list)
  std::vector<std::string> notes;  ///< for the study's notes (why not judged)
};

/// Runs the analysis of `card` (nullptr: the campaign has no reduced model, nothing is judged) against `runs` and
/// writes summary.json's `discrepancy` entry into `json`: `judged`, `verdict` (null when not judged), `selected` (the
/// mechanism family when explained, else null), `selected_member`, `ambiguous_with`, `separating_measurement`,
/// `what_is_wrong`, `runs`, `speeds_rpm`, `untestable` [{mechanism, family, reason}], and when judged `base`,
/// `extended`, `gain`, `in_model`, `summary`; `reason` when not judged. The CI half-widths become std_kg_s = CI / 1.96
/// (error bars only; the fits are unweighted) when every run has one.
StudyDiscrepancy judge_sweep_discrepancy(const calib::ReducedModelCard* card, const std::vector<SweepObservation>& runs,
                                         io::Json& json, const calib::DiscrepancyOptions& options = {});

}  // namespace auger::pipeline

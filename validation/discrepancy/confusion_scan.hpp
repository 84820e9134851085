#pragma once
// The issue-7 acceptance scan of the discrepancy analysis: randomised synthetic data sets (calib::synthesise_measurements:
// random speeds 5-9 levels in 40-160 r/min, 2-5 replicates, noise 0.4-1.5 % of the mean flow, random run order,
// covariates time_s, hopper_level_m and moisture_percent in every data set, so every candidate of the library is
// fitted every time), one planted class per block of seeds with a random magnitude uniform in 1-8 noise SDs (largest
// effect over the measured rows), or nothing planted. Tallies the confusion table (rows planted, columns the verdict:
// none, explained by each mechanism, ambiguous, unexplained) separately for largest effect >= 4 SD and < 4 SD.
// A data set counts as correct when explained by the planted mechanism or ambiguous with it among the tied (issue 28);
// nothing planted: when the verdict is none.
#include <cstdint>
#include <cstdlib>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "auger/calib/discrepancy.hpp"
#include "auger/calib/discrepancy_synth.hpp"

namespace auger::validation {

struct ConfusionCounts {
  /// counts[planted][selected], separately for strong (>= 4 SD) and weak (< 4 SD) planted effects; `none` is "strong".
  std::map<std::string, std::map<std::string, int>> strong, weak;
  std::map<std::string, int> strong_total, weak_total;
  std::map<std::string, int> covered;  ///< strong and explained as planted: every planted parameter inside its 95 % CI
  std::map<std::string, int> strong_correct, weak_correct;  ///< explained as planted or ambiguous including it (or none)
};

/// The confusion-table column of a report: the mechanism when explained, else the verdict word.
inline std::string verdict_column(const calib::DiscrepancyReport& r) {
  return r.verdict == calib::Verdict::explained ? r.selected : calib::to_string(r.verdict);
}

inline bool verdict_correct(const calib::DiscrepancyReport& r, const std::string& planted) {
  if (planted == "none") return r.verdict == calib::Verdict::none;
  if (r.verdict == calib::Verdict::explained) return r.selected == planted;
  if (r.verdict != calib::Verdict::ambiguous) return false;
  for (const auto& n : r.ambiguous_with)
    if (n == planted) return true;
  return false;
}

inline std::vector<std::string> verdict_columns() {
  return {"none", "clearance_backflow", "intake_saturation", "centrifugal_rolloff", "bulk_density_drift", "moisture_cohesion",
          "ambiguous", "unexplained"};
}

inline std::vector<std::string> planted_classes() {
  return {"none", "clearance_backflow", "intake_saturation", "centrifugal_rolloff", "bulk_density_drift", "moisture_cohesion"};
}

/// `seeds_per_class` data sets per class; seeds are class_index * 1'000'000 + base_seed + i.
/// `log` (may be null) receives one line per strong data set where the wrong mechanism was selected.
inline ConfusionCounts confusion_scan(int seeds_per_class, std::uint64_t base_seed,
                                      calib::BaselineFreedom freedom = calib::BaselineFreedom::none, std::ostream* log = nullptr) {
  ConfusionCounts c;
  const auto classes = planted_classes();
  for (std::size_t k = 0; k < classes.size(); ++k) {
    for (int i = 0; i < seeds_per_class; ++i) {
      calib::SyntheticMeasurementSpec spec;
      spec.effect = classes[k];
      spec.covariates = {"time_s", "hopper_level_m", "moisture_percent"};
      spec.seed = static_cast<std::uint64_t>(k) * 1'000'000u + base_seed + static_cast<std::uint64_t>(i);
      const auto synth = calib::synthesise_measurements(calib::study_conveyor_baseline_kg_s, spec);
      calib::DiscrepancyOptions o;
      o.freedom = freedom;
      if (std::getenv("AUGER_SCAN_REQUIRE_LOO")) o.require_loo_gain = true;  // the rule before the scan (docs)
      const auto rep = calib::analyse_discrepancy(calib::synthetic_measured_data(synth), o);
      const auto& chosen = rep.chosen_candidate();
      const bool strong = classes[k] == "none" || synth.truth.largest_effect_sigma >= 4.0;
      const bool correct = verdict_correct(rep, classes[k]);
      if (correct) ++(strong ? c.strong_correct : c.weak_correct)[classes[k]];
      if (log && strong && !correct) {
        *log << "seed " << spec.seed << " planted " << classes[k] << " (" << synth.truth.largest_effect_sigma << " SD";
        for (const auto& [name, value] : synth.truth.parameters) *log << ", " << name << " " << value;
        *log << "; " << synth.truth.speed_levels_rpm.size() << " speeds " << synth.truth.speed_levels_rpm.front() << "-"
             << synth.truth.speed_levels_rpm.back() << " x " << synth.truth.replicates << ") verdict " << verdict_column(rep) << ":";
        for (const auto& cand : rep.candidates)
          if (cand.applicable)
            *log << " [" << cand.name << " dAICc " << cand.delta_aicc << " p " << cand.f_test.p_value << " loo " << cand.loo_rmse
                 << (cand.converged ? "" : " nc") << (cand.implausible.empty() ? "" : " implausible")
                 << (cand.unidentified.empty() ? "" : " unidentified: " + cand.unidentified)
                 << (cand.checks.all_pass ? "" : " fails " + cand.checks.failed_text()) << "]";
        *log << "\n";
      }
      auto& table = strong ? c.strong : c.weak;
      ++table[classes[k]][verdict_column(rep)];
      ++(strong ? c.strong_total : c.weak_total)[classes[k]];
      if (strong && rep.verdict == calib::Verdict::explained && chosen.name == classes[k] && classes[k] != "none") {
        bool all = true;
        for (const auto& [name, value] : synth.truth.parameters) {
          bool found = false;
          for (const auto& p : chosen.parameters)
            if (p.name == name) {
              found = true;
              all = all && p.ci_low <= value && value <= p.ci_high;
            }
          if (name != "max_intake_kg_s") all = all && found;
        }
        if (all) ++c.covered[classes[k]];
      }
    }
  }
  return c;
}

/// Markdown table: rows planted, columns the verdict, one block per strength; `correct` as verdict_correct.
inline std::string confusion_markdown(const ConfusionCounts& c) {
  const auto classes = planted_classes();
  const auto columns = verdict_columns();
  std::ostringstream s;
  for (int pass = 0; pass < 2; ++pass) {
    const auto& table = pass == 0 ? c.strong : c.weak;
    const auto& total = pass == 0 ? c.strong_total : c.weak_total;
    s << (pass == 0 ? "largest effect >= 4 noise SD (none: nothing planted)" : "largest effect < 4 noise SD") << "\n\n";
    s << "| planted \\ verdict | n |";
    for (const auto& col : columns) s << " " << col << " |";
    s << " correct |\n|---|---:|";
    for (std::size_t i = 0; i < columns.size(); ++i) s << "---:|";
    s << "---:|\n";
    for (const auto& row : classes) {
      const auto it = total.find(row);
      if (it == total.end() || it->second == 0) continue;
      s << "| " << row << " | " << it->second << " |";
      const auto& right = pass == 0 ? c.strong_correct : c.weak_correct;
      const int correct = right.count(row) ? right.at(row) : 0;
      for (const auto& col : columns) {
        const auto r = table.find(row);
        const int v = r == table.end() || !r->second.count(col) ? 0 : r->second.at(col);
        s << " " << v << " |";
      }
      s << " " << std::fixed << std::setprecision(1) << 100.0 * correct / it->second << " % |\n";
      s.unsetf(std::ios::fixed);
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace auger::validation

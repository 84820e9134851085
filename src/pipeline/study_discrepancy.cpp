// `auger study`, stage 4b: the reduced model judged against the DEM speed sweep (study_discrepancy.hpp).
#include "auger/pipeline/study_discrepancy.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "auger/calib/discrepancy_model.hpp"
#include "auger/core/error.hpp"
#include "auger/pipeline/stats_report.hpp"

namespace auger::pipeline {

namespace {

constexpr double kZ975 = 1.959964;  ///< normal 97.5 % quantile: 95 % CI half-width = 1.96 SD

std::vector<double> distinct_speeds(const std::vector<SweepObservation>& runs) {
  std::vector<double> s;
  s.reserve(runs.size());
  for (const auto& r : runs) s.push_back(r.speed_rpm);
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end(), [](double a, double b) { return std::abs(a - b) < 1e-6; }), s.end());
  return s;
}

/// For each mechanism of the library: why these runs cannot test it (rows < k + 3, too few speed levels), else absent.
io::Json untestable_mechanisms(const std::vector<SweepObservation>& runs, const calib::DiscrepancyOptions& options) {
  calib::MeasuredData d;
  const auto n = static_cast<Eigen::Index>(runs.size());
  d.speed_rpm.resize(n);
  d.mass_flow_kg_s.resize(n);
  d.baseline_kg_s.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    d.speed_rpm(i) = runs[static_cast<std::size_t>(i)].speed_rpm;
    d.mass_flow_kg_s(i) = runs[static_cast<std::size_t>(i)].mass_flow_kg_s;
    d.baseline_kg_s(i) = d.mass_flow_kg_s(i);
  }
  io::Json out = io::Json::array();
  const int kf = calib::freedom_parameter_count(options.freedom);
  for (const auto& m : calib::standard_mechanisms(d, options.settings)) {
    if (m->name() == "none") continue;
    const int k = kf + static_cast<int>(m->parameters().size()) + m->chosen_shape_parameters();
    std::string why = m->not_applicable_reason(d, options.freedom);
    if (why.empty() && n < k + 3)
      why = "needs at least " + std::to_string(k + 3) + " runs (its " + std::to_string(k) +
            " parameters + 3), the sweep has " + std::to_string(n);
    if (!why.empty()) out.push_back({{"mechanism", m->name()}, {"family", m->family()}, {"reason", why}});
  }
  return out;
}

std::string speeds_text(const std::vector<double>& speeds) {
  std::string s;
  for (double v : speeds) s += (s.empty() ? "" : ", ") + fmt(v, 4);
  return s + " r/min";
}

}  // namespace

StudyDiscrepancy judge_sweep_discrepancy(const calib::ReducedModelCard* card, const std::vector<SweepObservation>& runs,
                                         io::Json& json, const calib::DiscrepancyOptions& options) {
  StudyDiscrepancy out;
  const auto speeds = distinct_speeds(runs);
  std::ostringstream md;
  md << "## 4b. Where the reduced model departs from the DEM\n\n";
  json = {{"judged", false},
          {"verdict", nullptr},
          {"selected", nullptr},
          {"selected_member", nullptr},
          {"ambiguous_with", io::Json::array()},
          {"runs", runs.size()},
          {"speeds_rpm", speeds},
          {"untestable", untestable_mechanisms(runs, options)}};
  if (card == nullptr) {
    const std::string why = "the campaign ran on the DEM backend, so there is no reduced model to judge";
    json["reason"] = why;
    md << "Not judged: " << why << ".\n\n";
    out.markdown = md.str();
    return out;
  }
  std::vector<calib::DemObservation> held_out;
  std::vector<double> sd;
  bool all_ci = !runs.empty();
  for (const auto& r : runs) {
    calib::DemObservation o;
    o.speed_rpm = r.speed_rpm;
    o.mass_flow_kg_s = r.mass_flow_kg_s;
    held_out.push_back(o);
    all_ci = all_ci && std::isfinite(r.ci95_kg_s) && r.ci95_kg_s >= 0;
    sd.push_back(r.ci95_kg_s / kZ975);
  }
  if (!all_ci) sd.clear();
  try {
    const auto j = calib::judge_reduced_against_truth(*card, held_out, options, "DEM sweep runs", sd);
    const auto& rep = j.report;
    json["judged"] = true;
    json["verdict"] = j.verdict;
    if (rep.verdict == calib::Verdict::explained) {
      json["selected"] = rep.selected;
      json["selected_member"] = rep.selected_member;
    }
    json["ambiguous_with"] = rep.ambiguous_with;
    json["separating_measurement"] =
        rep.verdict == calib::Verdict::ambiguous ? io::Json(rep.separating_measurement) : io::Json(nullptr);
    json["what_is_wrong"] =
        rep.verdict == calib::Verdict::unexplained ? io::Json(rep.what_is_wrong) : io::Json(nullptr);
    json["base"] = {{"rmse", io::json_number(j.base_rmse)}, {"loo_rmse", io::json_number(j.base_loo_rmse)}};
    json["extended"] = {{"rmse", io::json_number(j.extended_rmse)}, {"loo_rmse", io::json_number(j.extended_loo_rmse)}};
    json["gain"] = {{"loo_rmse_reduction_percent", io::json_number(j.loo_rmse_reduction_percent)}};
    json["in_model"] = {{"available", j.embedded.available}, {"note", j.embedded.note}};
    json["summary"] = j.summary;
    md << "The " << runs.size() << " DEM runs at " << speeds_text(speeds)
       << " (none used to calibrate the reduced model) are the measurement, the reduced model's steady state the "
          "baseline. Verdict: **"
       << j.verdict << "**";
    if (rep.verdict == calib::Verdict::explained) md << " by " << rep.selected;
    if (rep.verdict == calib::Verdict::ambiguous) {
      std::string names;
      for (const auto& a : rep.ambiguous_with) names += (names.empty() ? "" : ", ") + a;
      md << " between " << names << "; to separate them: " << rep.separating_measurement;
    }
    if (rep.verdict == calib::Verdict::unexplained) md << ": " << rep.what_is_wrong;
    md << ". RMSE " << fmt(j.base_rmse, 3) << " → " << fmt(j.extended_rmse, 3) << " kg/s, " << rep.loo_scheme
       << " RMSE " << fmt(j.base_loo_rmse, 3) << " → " << fmt(j.extended_loo_rmse, 3) << " kg/s.";
    if (!json["untestable"].empty()) {
      md << " Not testable with these speeds:";
      for (const auto& u : json["untestable"])
        md << " " << u.at("mechanism").get<std::string>() << " (" << u.at("reason").get<std::string>() << ");";
    }
    md << "\n\n";
    for (const auto& line : j.summary) md << "- " << line << "\n";
    md << "\n";
  } catch (const Error& e) {
    const std::string why =
        std::string(e.what()) + " — " + std::to_string(runs.size()) + " DEM run(s) at " +
        std::to_string(speeds.size()) +
        " speed(s) cannot support the analysis (it needs at least 3 runs at 2 or more speeds, and a "
        "mechanism with k parameters k + 3 runs; add sweep speeds with --dem-rpm)";
    json["reason"] = why;
    out.notes.push_back("reduced model not judged against the DEM: " + why);
    md << "Not judged: " << why << ".\n\n";
  }
  out.markdown = md.str();
  return out;
}

}  // namespace auger::pipeline

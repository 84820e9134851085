// Discrepancy analysis against the reduced model: steady-state baseline and mechanisms refitted inside the model.
#include "auger/calib/discrepancy_model.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "auger/core/error.hpp"
#include "auger/reduced/steady_state.hpp"
#include "auger/stats/distributions.hpp"
#include "auger/stats/nonlinear_least_squares.hpp"

namespace auger::calib {

Eigen::VectorXd reduced_model_baseline(const reduced::ReducedModelParameters& parameters, const Eigen::VectorXd& speed_rpm) {
  reduced::validate(parameters);
  std::map<double, double> cache;
  Eigen::VectorXd out(speed_rpm.size());
  for (Eigen::Index i = 0; i < speed_rpm.size(); ++i) {
    auto it = cache.find(speed_rpm(i));
    if (it == cache.end()) it = cache.emplace(speed_rpm(i), reduced::predict_steady_mass_flow(parameters, speed_rpm(i))).first;
    out(i) = it->second;
  }
  return out;
}

std::string reduced_model_hook(const std::string& mechanism) {
  if (mechanism == "clearance_backflow") return "clearance_leak";
  if (mechanism == "intake_saturation") return "intake_saturation";
  if (mechanism == "centrifugal_rolloff") return "centrifugal_roll_off";
  return {};
}

namespace {

const ParameterEstimate* find(const CandidateResult& c, const std::string& name) {
  for (const auto& p : c.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

/// Applies the option values theta to a copy of the card.
reduced::ReducedModelParameters with_option(const reduced::ReducedModelParameters& card, const std::string& mechanism,
                                            const Eigen::VectorXd& theta) {
  auto p = card;
  if (mechanism == "clearance_backflow") {
    p.clearance_leak.enabled = true;
    p.clearance_leak.leak_mass_flow_kg_s = theta(0);
  } else if (mechanism == "intake_saturation") {
    p.intake_saturation.enabled = true;
    p.intake_saturation.max_intake_mass_flow_kg_s = theta(0);
  } else if (mechanism == "centrifugal_rolloff") {
    p.centrifugal_roll_off.enabled = true;
    p.centrifugal_roll_off.critical_froude = theta(0);
    p.centrifugal_roll_off.strength = theta(1);
  }
  return p;
}

}  // namespace

EmbeddedMechanismFit fit_mechanism_in_reduced_model(const MeasuredData& data, const reduced::ReducedModelParameters& card,
                                                    const CandidateResult& output_level, BaselineFreedom freedom) {
  EmbeddedMechanismFit r;
  r.mechanism = output_level.name;
  r.parameters = card;
  const auto hook = reduced_model_hook(r.mechanism);
  if (hook.empty()) {
    r.note = r.mechanism == "none" ? "nothing to build in"
             : r.mechanism == "bulk_density_drift"
                 ? "the reduced model's bulk-density option is aeration with speed (rho_b/(1 + c_a Fr)), not a drift with "
                   "hopper head or time: the drift stays an output correction (next step: a head/time-dependent density hook)"
                 : "the reduced model has no hook for " + r.mechanism + ": it stays an output correction";
    return r;
  }
  // Start values from the output-level fit.
  std::vector<std::string> names, units;
  Eigen::VectorXd theta0;
  if (r.mechanism == "clearance_backflow") {
    const auto* p = find(output_level, "leak_kg_s");
    theta0 = Eigen::VectorXd::Constant(1, p ? std::max(1e-4, p->estimate) : 0.01);
    names = {"clearance_leak.leak_mass_flow_kg_s"};
    units = {"kg/s"};
  } else if (r.mechanism == "intake_saturation") {
    const auto* p = find(output_level, "inverse_capacity_s_per_kg");
    theta0 = Eigen::VectorXd::Constant(1, p && p->estimate > 0 ? 1.0 / p->estimate : 10.0);
    names = {"intake_saturation.max_intake_mass_flow_kg_s"};
    units = {"kg/s"};
  } else {
    const auto* fr = find(output_level, "critical_froude");
    const auto* k = find(output_level, "rolloff_slope");
    theta0 = Eigen::Vector2d(fr ? std::max(0.05, fr->estimate) : 0.8, k ? std::max(0.01, k->estimate) : 0.3);
    names = {"centrifugal_roll_off.critical_froude", "centrifugal_roll_off.strength"};
    units = {"1", "1"};
  }
  const bool scale = freedom == BaselineFreedom::scale || freedom == BaselineFreedom::scale_and_offset;
  const bool offset = freedom == BaselineFreedom::offset || freedom == BaselineFreedom::scale_and_offset;
  const int kf = (scale ? 1 : 0) + (offset ? 1 : 0);
  const auto km = theta0.size();
  Eigen::VectorXd x0(kf + km);
  int i = 0;
  if (scale) x0(i++) = 1.0;
  if (offset) x0(i++) = 0.0;
  x0.tail(km) = theta0;
  for (const auto& pe : output_level.parameters)
    if (pe.name == "baseline_scale") x0(0) = pe.estimate;
    else if (pe.name == "baseline_offset_kg_s") x0(scale ? 1 : 0) = pe.estimate;

  const auto model_at = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& speeds) -> Eigen::VectorXd {
    Eigen::Index j = 0;
    const double a = scale ? x(j++) : 1.0;
    const double b = offset ? x(j++) : 0.0;
    const auto q = reduced_model_baseline(with_option(card, r.mechanism, x.tail(km)), speeds);
    return (a * q.array() + b).matrix();
  };
  const auto model = [&](const Eigen::VectorXd& x) { return model_at(x, data.speed_rpm); };
  stats::NonlinearLeastSquaresOptions opt;
  opt.max_iterations = 100;
  opt.x_tol = 1e-8;
  const auto fit_rows = [&](const MeasuredData& rows, const Eigen::VectorXd& start) {
    stats::NonlinearLeastSquaresProblem problem;
    problem.n_residuals = static_cast<Eigen::Index>(rows.size());
    problem.residuals = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      try {
        return model_at(x, rows.speed_rpm) - rows.mass_flow_kg_s;
      } catch (const Error&) {
        // Outside the option's valid range (e.g. a negative leak): a large finite residual steers the fit back.
        return Eigen::VectorXd::Constant(problem.n_residuals, 1e3);
      }
    };
    return stats::nonlinear_least_squares(problem, start, opt);
  };
  try {
    const auto s = fit_rows(data, x0);
    r.predicted = model(s.x);
    r.parameters = with_option(card, r.mechanism, s.x.tail(km));
    r.rss = (data.mass_flow_kg_s - r.predicted).squaredNorm();
    r.rmse = std::sqrt(r.rss / static_cast<double>(data.size()));
    r.aicc = aicc(r.rss, data.size(), static_cast<int>(kf + km));
    r.converged = s.converged || s.status.find("progress") != std::string::npos;
    const double df = static_cast<double>(data.size()) - static_cast<double>(kf + km);
    const double t = df > 0 ? stats::t_quantile(0.975, df) : INFINITY;
    std::vector<std::string> all_names, all_units;
    if (scale) all_names.push_back("baseline_scale"), all_units.push_back("1");
    if (offset) all_names.push_back("baseline_offset_kg_s"), all_units.push_back("kg/s");
    for (std::size_t n = 0; n < names.size(); ++n) all_names.push_back(names[n]), all_units.push_back(units[n]);
    for (Eigen::Index j = 0; j < s.x.size(); ++j) {
      const auto ju = static_cast<std::size_t>(j);
      r.estimates.push_back({all_names[ju], all_units[ju], s.x(j), s.std_error(j), s.x(j) - t * s.std_error(j), s.x(j) + t * s.std_error(j)});
    }
    // Leave one speed level out (one row out without replicates), each refit started from the full fit.
    const auto group = group_by_value(data.speed_rpm, 1e-6);
    const int levels = *std::max_element(group.begin(), group.end()) + 1;
    const bool by_level = static_cast<std::size_t>(levels) < data.size();
    Eigen::VectorXd loo(static_cast<Eigen::Index>(data.size()));
    for (int g = 0; g < (by_level ? levels : static_cast<int>(data.size())); ++g) {
      std::vector<std::size_t> train, held;
      for (std::size_t row = 0; row < data.size(); ++row)
        ((by_level ? group[row] == g : static_cast<int>(row) == g) ? held : train).push_back(row);
      if (train.size() <= static_cast<std::size_t>(kf + km)) {
        loo.setConstant(NAN);
        break;
      }
      const auto dh = data.subset(held);
      const auto sg = fit_rows(data.subset(train), s.x);
      const Eigen::VectorXd ph = model_at(sg.x, dh.speed_rpm);
      for (std::size_t h = 0; h < held.size(); ++h) loo(static_cast<Eigen::Index>(held[h])) = ph(static_cast<Eigen::Index>(h));
    }
    const Eigen::VectorXd loo_e = data.mass_flow_kg_s - loo;
    r.loo_rmse = loo_e.allFinite() ? std::sqrt(loo_e.squaredNorm() / static_cast<double>(data.size())) : INFINITY;
    r.available = true;
    r.note = "refitted inside the reduced model (option " + hook + " enabled, steady-state solver at each speed); GSL: " + s.status;
  } catch (const Error& e) {
    r.note = std::string("refit inside the reduced model failed: ") + e.what();
  }
  return r;
}

ReducedModelJudgement judge_reduced_against_truth(const ReducedModelCard& card, const std::vector<DemObservation>& held_out,
                                                  const DiscrepancyOptions& options, const std::string& source,
                                                  const std::vector<double>& std_kg_s) {
  NamedColumn rpm{std::string(speed_column), {}}, flow{std::string(mass_flow_column), {}};
  for (const auto& o : held_out) {
    rpm.values.push_back(o.speed_rpm);
    flow.values.push_back(o.mass_flow_kg_s);
  }
  std::vector<NamedColumn> columns{rpm, flow};
  if (!std_kg_s.empty()) columns.push_back({std::string(std_column), std_kg_s});
  auto data = make_measured_data(columns, "", source);
  data.baseline_kg_s = reduced_model_baseline(card.parameters, data.speed_rpm);
  data.baseline_name = "model:" + (card.name.empty() ? std::string("reduced") : card.name);
  ReducedModelJudgement j;
  j.report = analyse_discrepancy(data, options);
  const auto& ch = j.report.chosen_candidate();
  j.verdict = to_string(j.report.verdict);
  j.selected = j.report.verdict == Verdict::explained ? j.report.selected : j.verdict;
  if (j.report.verdict == Verdict::ambiguous) {
    j.selected += ":";
    for (std::size_t i = 0; i < j.report.ambiguous_with.size(); ++i) j.selected += (i ? "+" : " ") + j.report.ambiguous_with[i];
  }
  j.base_rmse = j.report.baseline.rmse;
  j.base_loo_rmse = j.report.baseline.loo_rmse;
  j.extended_rmse = ch.rmse;
  j.extended_loo_rmse = ch.loo_rmse;
  j.loo_rmse_reduction_percent = 100 * (1 - ch.loo_rmse / j.report.baseline.loo_rmse);
  j.summary = j.report.summary;
  if (ch.name != "none") {
    j.embedded = fit_mechanism_in_reduced_model(data, card.parameters, ch, options.freedom);
    j.summary.push_back("In the reduced model: " + j.embedded.note + ".");
  } else {
    j.embedded.mechanism = "none";
    j.embedded.note = "nothing to build in";
  }
  return j;
}

}  // namespace auger::calib

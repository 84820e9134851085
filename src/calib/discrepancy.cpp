// Discrepancy analysis: baseline fit, residual diagnostics, mechanism fits and selection (see discrepancy.hpp).
#include "auger/calib/discrepancy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "auger/calib/discrepancy_auxiliary.hpp"
#include "auger/calib/discrepancy_verdict.hpp"
#include "auger/core/error.hpp"
#include "auger/core/text.hpp"
#include "auger/core/math.hpp"
#include "auger/stats/distributions.hpp"
#include "auger/stats/nonlinear_least_squares.hpp"

namespace auger::calib {

namespace {

std::string fmt(double v, int significant = 3) { return format_significant(v, significant); }
std::string fmt_p(double p) { return format_p_value(p); }

bool has_scale(BaselineFreedom f) { return f == BaselineFreedom::scale || f == BaselineFreedom::scale_and_offset; }
bool has_offset(BaselineFreedom f) { return f == BaselineFreedom::offset || f == BaselineFreedom::scale_and_offset; }

/// q = a * baseline + b from the leading freedom parameters of x.
Eigen::VectorXd adjusted_baseline(const MeasuredData& d, BaselineFreedom f, const Eigen::VectorXd& x) {
  Eigen::Index i = 0;
  const double a = has_scale(f) ? x(i++) : 1.0;
  const double b = has_offset(f) ? x(i++) : 0.0;
  return (a * d.baseline_kg_s.array() + b).matrix();
}

Eigen::VectorXd predict(const MeasuredData& d, BaselineFreedom f, const Mechanism& m, const Eigen::VectorXd& x) {
  const int kf = freedom_parameter_count(f);
  const Eigen::VectorXd theta = x.tail(x.size() - kf);
  return m.apply(d, adjusted_baseline(d, f, x), theta);
}

/// Linear least squares start for the freedom parameters (a, b).
Eigen::VectorXd freedom_start(const MeasuredData& d, BaselineFreedom f) {
  const auto n = static_cast<Eigen::Index>(d.size());
  const int kf = freedom_parameter_count(f);
  if (kf == 0) return {};
  Eigen::MatrixXd X(n, kf);
  Eigen::Index c = 0;
  if (has_scale(f)) X.col(c++) = d.baseline_kg_s;
  if (has_offset(f)) X.col(c++).setOnes();
  Eigen::VectorXd y = d.mass_flow_kg_s;
  return X.colPivHouseholderQr().solve(y);
}

struct RawFit {
  Eigen::VectorXd x, std_error, predicted;
  double rss = 0;
  bool converged = true;
  std::string status;
};

/// Fits freedom + mechanism parameters to `d` from x0 (x0 empty: automatic start).
RawFit fit(const MeasuredData& d, BaselineFreedom f, const Mechanism& m, Eigen::VectorXd x0) {
  const int kf = freedom_parameter_count(f);
  const int km = static_cast<int>(m.parameters().size());
  RawFit r;
  if (kf + km == 0) {
    r.x = Eigen::VectorXd();
    r.predicted = d.baseline_kg_s;
    r.rss = (d.mass_flow_kg_s - r.predicted).squaredNorm();
    return r;
  }
  if (x0.size() == 0) {
    const Eigen::VectorXd fs = freedom_start(d, f);
    x0.resize(kf + km);
    x0.head(kf) = fs;
    Eigen::VectorXd full(kf);
    full = fs;
    const Eigen::VectorXd q0 = adjusted_baseline(d, f, full);
    if (km > 0) x0.tail(km) = m.initial_guess(d, q0);
  }
  stats::NonlinearLeastSquaresProblem p;
  p.n_residuals = static_cast<Eigen::Index>(d.size());
  p.residuals = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return predict(d, f, m, x) - d.mass_flow_kg_s; };
  for (int i = 0; i < kf + km; ++i) p.parameter_names.push_back("p" + std::to_string(i));
  try {
    const auto s = stats::nonlinear_least_squares(p, x0);
    r.x = s.x;
    r.std_error = s.std_error;
    r.rss = s.rss;
    r.converged = std::isfinite(s.rss);
    r.status = s.status;
  } catch (const NumericalError& e) {
    r.x = x0;
    r.std_error = Eigen::VectorXd::Constant(x0.size(), std::numeric_limits<double>::infinity());
    r.converged = false;
    r.status = e.what();
  }
  r.predicted = predict(d, f, m, r.x);
  // Convergence is judged by stationarity, not by GSL's stopping reason (a linear mechanism starts at its exact
  // optimum and GSL may then report "no progress" or run out of iterations): the residual must be orthogonal to
  // every column of the Jacobian, |J_j . r| <= 1e-4 |J_j| |r| (central differences).
  if (r.converged && r.x.size() > 0) {
    const Eigen::VectorXd res = r.predicted - d.mass_flow_kg_s;
    for (Eigen::Index j = 0; j < r.x.size() && r.converged; ++j) {
      const double h = 1e-6 * std::max(1e-3, std::abs(r.x(j)));
      Eigen::VectorXd xp = r.x, xm = r.x;
      xp(j) += h;
      xm(j) -= h;
      const Eigen::VectorXd col = (predict(d, f, m, xp) - predict(d, f, m, xm)) / (2 * h);
      const double scale = col.norm() * res.norm();
      if (!(std::abs(col.dot(res)) <= 1e-4 * scale) && scale > 0) r.converged = false;
    }
  }
  if (!r.predicted.allFinite()) {
    r.converged = false;
    r.rss = std::numeric_limits<double>::infinity();
  } else {
    r.rss = (d.mass_flow_kg_s - r.predicted).squaredNorm();
  }
  return r;
}

std::vector<std::vector<std::size_t>> holdout_groups(const std::vector<int>& group, bool by_level) {
  std::map<int, std::vector<std::size_t>> m;
  for (std::size_t i = 0; i < group.size(); ++i) m[by_level ? group[i] : static_cast<int>(i)].push_back(i);
  std::vector<std::vector<std::size_t>> out;
  out.reserve(m.size());
  for (auto& [g, rows] : m) out.push_back(std::move(rows));
  return out;
}

/// Leave-one-group-out predictions (refit without the group, predict it). NaN where a refit is impossible.
Eigen::VectorXd loo_predictions(const MeasuredData& d, BaselineFreedom f, const Mechanism& m, const Eigen::VectorXd& x_full,
                                const std::vector<std::vector<std::size_t>>& holdouts) {
  const std::size_t n = d.size();
  const int k = freedom_parameter_count(f) + static_cast<int>(m.parameters().size());
  Eigen::VectorXd out = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n), std::numeric_limits<double>::quiet_NaN());
  for (const auto& held : holdouts) {
    std::vector<std::size_t> train;
    std::vector<bool> is_held(n, false);
    for (auto i : held) is_held[i] = true;
    for (std::size_t i = 0; i < n; ++i)
      if (!is_held[i]) train.push_back(i);
    if (k == 0) {  // nothing fitted: the held-out prediction is the baseline itself
      for (auto i : held) out(static_cast<Eigen::Index>(i)) = d.baseline_kg_s(static_cast<Eigen::Index>(i));
      continue;
    }
    if (static_cast<int>(train.size()) <= k) continue;
    const auto dt = d.subset(train);
    const auto dh = d.subset(held);
    const auto r = fit(dt, f, m, x_full);
    const Eigen::VectorXd ph = k == 0 ? dh.baseline_kg_s : predict(dh, f, m, r.x);
    for (std::size_t j = 0; j < held.size(); ++j) out(static_cast<Eigen::Index>(held[j])) = ph(static_cast<Eigen::Index>(j));
  }
  return out;
}

std::vector<ParameterEstimate> estimates(BaselineFreedom f, const Mechanism& m, const RawFit& r, std::size_t n) {
  std::vector<ParameterEstimate> out;
  if (has_scale(f)) out.push_back({"baseline_scale", "1", 0, 0, 0, 0});
  if (has_offset(f)) out.push_back({"baseline_offset_kg_s", "kg/s", 0, 0, 0, 0});
  for (const auto& p : m.parameters()) out.push_back({p.name, p.unit, 0, 0, 0, 0});
  const double df = static_cast<double>(n) - static_cast<double>(out.size());
  const double t = df > 0 ? stats::t_quantile(0.975, df) : std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    out[i].estimate = r.x(ii);
    out[i].std_error = r.std_error.size() > ii ? r.std_error(ii) : std::numeric_limits<double>::infinity();
    out[i].ci_low = out[i].estimate - t * out[i].std_error;
    out[i].ci_high = out[i].estimate + t * out[i].std_error;
  }
  return out;
}

double rms(const Eigen::VectorXd& e) {
  if (!e.allFinite()) return std::numeric_limits<double>::infinity();
  return std::sqrt(e.squaredNorm() / static_cast<double>(e.size()));
}

/// t-test p of the quadratic coefficient of e ~ 1 + x + x^2 (x standardised).
double curvature_p_value(const Eigen::VectorXd& x, const Eigen::VectorXd& e, std::size_t levels) {
  const auto n = x.size();
  if (levels < 4 || n < 5) return 1.0;
  const double mu = x.mean(), sd = std::sqrt((x.array() - mu).square().sum() / static_cast<double>(n));
  if (!(sd > 0)) return 1.0;
  Eigen::MatrixXd X(n, 3);
  const Eigen::ArrayXd z = (x.array() - mu) / sd;
  X.col(0).setOnes();
  X.col(1) = z.matrix();
  X.col(2) = (z * z).matrix();
  const Eigen::VectorXd b = X.colPivHouseholderQr().solve(e);
  const double rss = (e - X * b).squaredNorm();
  const double s2 = rss / static_cast<double>(n - 3);
  const Eigen::MatrixXd xtx_inv = (X.transpose() * X).inverse();
  const double se = std::sqrt(s2 * xtx_inv(2, 2));
  if (!(se > 0)) return 1.0;
  return stats::t_two_sided_p(b(2) / se, static_cast<double>(n - 3));
}

}  // namespace

Diagnostics diagnose_residuals(const MeasuredData& data, const Eigen::VectorXd& predicted, int fitted_parameters,
                               const std::vector<int>& speed_group, double alpha) {
  Diagnostics g;
  const auto n = static_cast<Eigen::Index>(data.size());
  g.residuals = data.mass_flow_kg_s - predicted;
  if (!g.residuals.allFinite()) throw NumericalError("discrepancy: a prediction is not finite");
  const std::size_t levels = static_cast<std::size_t>(*std::max_element(speed_group.begin(), speed_group.end()) + 1);
  g.bias = g.residuals.mean();
  const double sd = std::sqrt((g.residuals.array() - g.bias).square().sum() / static_cast<double>(n - 1));
  g.bias_t = sd > 0 ? g.bias / (sd / std::sqrt(static_cast<double>(n))) : 0.0;
  g.bias_p = sd > 0 ? stats::t_two_sided_p(g.bias_t, static_cast<double>(n - 1)) : 1.0;
  g.speed_trend = correlation_test(data.speed_rpm, g.residuals);
  g.curvature_p = curvature_p_value(data.speed_rpm, g.residuals, levels);
  // Runs test with signs ordered by speed (stable: replicate rows keep file order).
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return data.speed_rpm(a) < data.speed_rpm(b); });
  // Runs test and Durbin–Watson use residuals about their mean: a constant bias is the bias test's business, and
  // without centring it would turn every sign negative (runs test undefined) and pull d towards 0.
  const Eigen::VectorXd centred = (g.residuals.array() - g.bias).matrix();
  std::vector<double> by_speed;
  by_speed.reserve(order.size());
  for (auto i : order) by_speed.push_back(centred(i));
  g.runs = runs_test(by_speed);
  // Durbin–Watson in time order when there is a time column.
  std::vector<double> in_time;
  if (const auto* t = data.covariate(time_column)) {
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) {
      return t->values[static_cast<std::size_t>(a)] < t->values[static_cast<std::size_t>(b)];
    });
    for (auto i : order) in_time.push_back(centred(i));
    g.durbin_watson_order = "time_s";
  } else {
    for (Eigen::Index i = 0; i < n; ++i) in_time.push_back(centred(i));
    g.durbin_watson_order = "row order (no time_s column)";
  }
  g.durbin_watson = durbin_watson(in_time);
  g.lack_of_fit = lack_of_fit_test(data.mass_flow_kg_s, predicted, speed_group, fitted_parameters);
  // Breusch–Pagan on deviations from the speed-level means when there are replicates (pure-error residuals), so a
  // wrong mean (a trend the baseline misses) is not mistaken for scatter that changes with speed.
  if (levels < static_cast<std::size_t>(n)) {
    std::map<int, std::pair<double, int>> level_sum;
    for (Eigen::Index i = 0; i < n; ++i) {
      auto& [sum, count] = level_sum[speed_group[static_cast<std::size_t>(i)]];
      sum += g.residuals(i);
      ++count;
    }
    Eigen::VectorXd pure(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& [sum, count] = level_sum[speed_group[static_cast<std::size_t>(i)]];
      pure(i) = g.residuals(i) - sum / count;
    }
    g.breusch_pagan = breusch_pagan_test(pure, data.speed_rpm);
  } else {
    g.breusch_pagan = breusch_pagan_test(g.residuals, data.speed_rpm);
  }
  g.levene = levene_test(g.residuals, speed_group);
  for (const auto& c : data.covariates) {
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(c.values.data(), n);
    g.covariates.push_back({c.name, correlation_test(x, g.residuals)});
  }

  // Words.
  const double mean_flow = data.mass_flow_kg_s.mean();
  const bool trend = g.speed_trend.available && g.speed_trend.p_value < alpha;
  const bool curved = g.curvature_p < alpha;
  if (g.bias_p < alpha && !trend && !curved)
    g.patterns.push_back(std::string(g.bias < 0 ? "constant shortfall" : "constant excess") + ": the measured flow is " +
                         fmt(std::abs(g.bias)) + " kg/s (" + fmt(100 * std::abs(g.bias) / mean_flow, 2) + " % of the mean flow) " +
                         (g.bias < 0 ? "below" : "above") + " the simulation at every speed");
  if (trend) {
    const double per10 = 10 * g.speed_trend.slope;
    const bool grows_short = g.speed_trend.slope < 0;
    g.patterns.push_back(std::string(grows_short ? "the shortfall grows with speed" : "the excess grows with speed") +
                         ": residuals " + (grows_short ? "fall" : "rise") + " by " + fmt(std::abs(per10)) +
                         " kg/s per 10 r/min (r = " + fmt(g.speed_trend.r, 2) + ", p " + fmt_p(g.speed_trend.p_value) + ")");
  }
  if (curved)
    g.patterns.push_back("the residuals bend with speed (quadratic term p " + fmt_p(g.curvature_p) +
                         "): the discrepancy is concentrated in part of the speed range");
  if ((g.breusch_pagan.available && g.breusch_pagan.p_value < alpha) || (g.levene.available && g.levene.p_value < alpha)) {
    const auto c2 = correlation_test(data.speed_rpm, (g.residuals.array() - g.bias).square().matrix());
    g.patterns.push_back(std::string("residual scatter ") + (c2.slope > 0 ? "grows" : "shrinks") +
                         " with speed (Breusch–Pagan p " + fmt_p(g.breusch_pagan.p_value) +
                         (g.levene.available ? ", Levene p " + fmt_p(g.levene.p_value) : std::string()) + ")");
  }
  if (g.runs.available && g.runs.p_value < alpha && g.runs.z < 0)
    g.patterns.push_back("residual signs cluster by speed (" + std::to_string(g.runs.runs) + " runs where " +
                         fmt(g.runs.expected_runs) + " are expected, p " + fmt_p(g.runs.p_value) + ")");
  if (g.durbin_watson.available && g.durbin_watson.p_value < alpha)
    g.patterns.push_back("residuals are " + std::string(g.durbin_watson.statistic < 2 ? "positively" : "negatively") +
                         " correlated in " + g.durbin_watson_order + " (Durbin–Watson d = " + fmt(g.durbin_watson.statistic) +
                         ", p " + fmt_p(g.durbin_watson.p_value) + ")");
  if (g.lack_of_fit.available && g.lack_of_fit.p_value < alpha)
    g.patterns.push_back("lack of fit: the speed-level means depart from the prediction by more than the replicate scatter "
                         "(F = " + fmt(g.lack_of_fit.statistic) + ", p " + fmt_p(g.lack_of_fit.p_value) + ")");
  for (const auto& c : g.covariates)
    if (c.trend.available && c.trend.p_value < alpha)
      g.patterns.push_back("residuals follow " + c.name + " (r = " + fmt(c.trend.r, 2) + ", p " + fmt_p(c.trend.p_value) + ")");
  if (g.patterns.empty()) g.patterns.push_back("no pattern beyond noise at the " + fmt(alpha) + " level");
  return g;
}

DiscrepancyReport analyse_discrepancy(const MeasuredData& data, const DiscrepancyOptions& options) {
  const std::size_t n = data.size();
  if (data.baseline_kg_s.size() != static_cast<Eigen::Index>(n))
    throw InputError(data.source, "no baseline prediction per row", "pass --baseline-column NAME or --model CARD");
  if (!data.baseline_kg_s.allFinite())
    throw InputError(data.source, "a baseline prediction is not finite", "check the baseline column or model card");
  const int kf = freedom_parameter_count(options.freedom);
  if (static_cast<int>(n) < kf + 3)
    throw InputError(data.source, std::to_string(n) + " rows for " + std::to_string(kf) + " baseline parameters (freedom " +
                                      to_string(options.freedom) + ")",
                     "measure at least " + std::to_string(kf + 3) + " rows, or allow less freedom");

  DiscrepancyReport rep;
  rep.source = data.source;
  rep.baseline_name = data.baseline_name;
  rep.freedom = options.freedom;
  rep.options = options;
  rep.n = n;
  rep.speed_group = group_by_value(data.speed_rpm, options.speed_resolution_rpm);
  rep.speed_levels = static_cast<std::size_t>(*std::max_element(rep.speed_group.begin(), rep.speed_group.end())) + 1;
  if (rep.speed_levels < 2)
    throw InputError(data.source, "every row is at one speed (" + fmt(data.speed_rpm(0)) + " r/min)",
                     "the analysis compares speeds: measure at 2 or more speeds (4 or more to test a roll-off)");
  rep.replicates = rep.speed_levels < n;
  rep.loo_scheme = rep.replicates ? "leave one speed level out" : "leave one row out";
  const auto holdouts = holdout_groups(rep.speed_group, rep.replicates);
  std::ostringstream th;
  th << "the baseline is rejected when one of its residual checks (bias, lack of fit, runs by speed, trend and curvature "
        "with speed, trend with time and each covariate; GLS under AR(1) when time_s is given) fails at the family level "
     << options.check_family_alpha << " (Bonferroni); a mechanism explains the data when its nested F test gives p < "
     << options.alpha << " AND it lowers AICc by more than " << options.min_delta_aicc
     << (options.require_loo_gain ? " AND it lowers the " + rep.loo_scheme + " RMSE" : std::string())
     << " AND its parameters have their physical sign AND are identified (95 % intervals exclude zero, a critical speed "
        "inside the measured range) AND its own residuals pass the same checks; mechanisms within "
     << options.ambiguity_delta_aicc << " AICc of the best that explains are tied (ambiguous)";
  rep.threshold = th.str();

  auto library = standard_mechanisms(data, options.settings);
  for (const auto& wanted : options.mechanisms) {
    const auto names = standard_mechanism_names();
    if (std::find(names.begin(), names.end(), wanted) == names.end()) {
      const auto near = closest_match(wanted, names);
      throw InputError("--mechanisms " + wanted, "unknown mechanism '" + wanted + "'",
                       near.empty() ? "known: none, clearance_backflow, intake_saturation, centrifugal_rolloff, "
                                      "bulk_density_drift, moisture_cohesion"
                                    : "did you mean '" + near + "'?");
    }
  }

  for (const auto& m : library) {
    const bool requested = options.mechanisms.empty() || m->name() == "none" ||
                           std::find(options.mechanisms.begin(), options.mechanisms.end(), m->family()) != options.mechanisms.end();
    if (!requested) continue;
    CandidateResult c;
    c.name = m->name();
    c.family = m->family();
    c.explanation = m->explanation();
    c.mechanism_parameters = static_cast<int>(m->parameters().size());
    c.chosen_shape_parameters = m->chosen_shape_parameters();
    c.k = kf + c.mechanism_parameters + c.chosen_shape_parameters;
    c.not_applicable_reason = m->not_applicable_reason(data, options.freedom);
    if (c.not_applicable_reason.empty() && static_cast<int>(n) < c.k + 3)
      c.not_applicable_reason = "fewer rows (" + std::to_string(n) + ") than parameters + 3 (" + std::to_string(c.k + 3) + ")";
    if (!c.not_applicable_reason.empty()) {
      c.applicable = false;
      rep.candidates.push_back(std::move(c));
      continue;
    }
    const auto r = fit(data, options.freedom, *m, {});
    c.converged = r.converged;
    c.parameters = estimates(options.freedom, *m, r, n);
    c.predicted = r.predicted;
    c.rss = r.rss;
    c.rmse = rms(data.mass_flow_kg_s - r.predicted);
    c.bias = (data.mass_flow_kg_s - r.predicted).mean();
    c.aicc = aicc(c.rss, n, c.k);
    c.loo_predicted = loo_predictions(data, options.freedom, *m, r.x, holdouts);
    c.loo_rmse = rms(data.mass_flow_kg_s - c.loo_predicted);
    c.fitted_x = r.x;
    c.checks = check_residuals(data, data.mass_flow_kg_s - r.predicted, c.k, rep.speed_group, options.check_family_alpha);
    if (const auto response = m->fill_response(); response && c.mechanism_parameters > 0) {
      const Eigen::VectorXd q = adjusted_baseline(data, options.freedom, r.x);
      add_checks(c.checks, auxiliary_agreement_checks(data, (r.predicted.array() / q.array()).matrix(), *response));
    }
    if (c.mechanism_parameters > 0) c.implausible = m->implausible(c.parameters);
    if (c.mechanism_parameters > 0 && c.converged) c.unidentified = m->unidentified(c.parameters, data);
    if (c.converged && c.mechanism_parameters > 0) c.reading = m->reading(c.parameters, data, adjusted_baseline(data, options.freedom, r.x));
    else if (c.mechanism_parameters == 0) c.reading = m->reading({}, data, r.predicted);
    else c.reading = "the fit did not reach a stationary point (GSL: " + r.status + ")";
    if (!c.implausible.empty()) c.reading += " — not physical: " + c.implausible;
    rep.candidates.push_back(std::move(c));
  }
  decide_verdict(rep, data, options, library, holdouts);
  return rep;
}

}  // namespace auger::calib

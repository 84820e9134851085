// Residual checks of the discrepancy verdict, GLS under AR(1) in time when time_s is present (discrepancy_checks.hpp).
#include "auger/calib/discrepancy_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "auger/calib/discrepancy_statistics.hpp"
#include "auger/stats/distributions.hpp"

namespace auger::calib {

namespace {

constexpr double kMaxRho = 0.95;
constexpr Eigen::Index kMinRowsForAr1 = 8;

Eigen::VectorXd standardised(const Eigen::VectorXd& x) {
  const double mu = x.mean();
  const double sd = std::sqrt((x.array() - mu).square().sum() / static_cast<double>(x.size()));
  if (!(sd > 0)) return Eigen::VectorXd::Zero(x.size());
  return ((x.array() - mu) / sd).matrix();
}

const NamedColumn* time_of(const MeasuredData& d) { return d.covariate(time_column); }

Eigen::VectorXd column(const NamedColumn& c) {
  return Eigen::Map<const Eigen::VectorXd>(c.values.data(), static_cast<Eigen::Index>(c.values.size()));
}

/// Row indices in time order (row order without a time column).
std::vector<Eigen::Index> time_order(const MeasuredData& d) {
  std::vector<Eigen::Index> order(d.size());
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  if (const auto* t = time_of(d))
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) {
      return t->values[static_cast<std::size_t>(a)] < t->values[static_cast<std::size_t>(b)];
    });
  return order;
}

/// Prais–Winsten transform of the columns of X in time order: row 0 scaled by sqrt(1 - rho^2), row j minus rho times
/// row j-1. The result's rows are in time order.
Eigen::MatrixXd prais_winsten(const Eigen::MatrixXd& x, const std::vector<Eigen::Index>& order, double rho) {
  Eigen::MatrixXd out(x.rows(), x.cols());
  for (std::size_t j = 0; j < order.size(); ++j) {
    const auto r = static_cast<Eigen::Index>(j);
    if (j == 0)
      out.row(r) = std::sqrt(1 - rho * rho) * x.row(order[0]);
    else
      out.row(r) = x.row(order[j]) - rho * x.row(order[j - 1]);
  }
  return out;
}

struct GlsT {
  double t = 0, p = 1;
  bool available = false;
};

/// GLS t test of coefficient `j` in e ~ X (X's first column the intercept).
GlsT gls_t(const Eigen::VectorXd& e, const Eigen::MatrixXd& x, Eigen::Index j, const std::vector<Eigen::Index>& order,
           double rho) {
  GlsT g;
  const auto n = x.rows(), p = x.cols();
  if (n - p < 2) return g;
  const Eigen::MatrixXd xs = prais_winsten(x, order, rho);
  const Eigen::VectorXd es = prais_winsten(e, order, rho);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(xs);
  if (qr.rank() < p) return g;
  const Eigen::VectorXd b = qr.solve(es);
  const double s2 = (es - xs * b).squaredNorm() / static_cast<double>(n - p);
  const Eigen::MatrixXd inv = (xs.transpose() * xs).inverse();
  const double se = std::sqrt(s2 * inv(j, j));
  if (!(se > 0)) return g;
  g.available = true;
  g.t = b(j) / se;
  g.p = stats::t_two_sided_p(g.t, static_cast<double>(n - p));
  return g;
}

/// Weighted least squares with the stated per-row sd as known (w = 1/sd^2): z test of coefficient `j` of e ~ X, its
/// standard error from (X'WX)^-1 alone (no scale estimated from the residuals). Unavailable when X is rank deficient.
GlsT known_sd_z(const Eigen::VectorXd& e, const Eigen::MatrixXd& x, Eigen::Index j, const Eigen::VectorXd& sd) {
  GlsT g;
  const Eigen::VectorXd w = sd.array().square().inverse().matrix();
  const Eigen::MatrixXd xtwx = x.transpose() * w.asDiagonal() * x;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(xtwx);
  if (lu.rank() < x.cols()) return g;
  const Eigen::MatrixXd inv = lu.inverse();
  const Eigen::VectorXd b = inv * (x.transpose() * w.asDiagonal() * e);
  const double se = std::sqrt(inv(j, j));
  if (!(se > 0)) return g;
  g.available = true;
  g.t = b(j) / se;
  g.p = stats::normal_two_sided_p(g.t);
  return g;
}

/// An effect counts only when it stands out both of the residuals' own scatter (GLS t) and of the sd stated for
/// each row (known-variance z): the larger p of the two. Without stated sds, the GLS test alone.
GlsT against_both(const GlsT& gls, const Eigen::VectorXd* sd, const Eigen::VectorXd& e, const Eigen::MatrixXd& x,
                  Eigen::Index j) {
  if (sd == nullptr) return gls;
  const GlsT known = known_sd_z(e, x, j, *sd);
  if (!known.available) return gls;
  if (!gls.available || known.p > gls.p) return known;
  return gls;
}

/// Residuals against the sd stated for each row: chi^2 = sum (e_i / sd_i)^2 on n - k degrees of freedom (upper tail:
/// residuals larger than the measurement's own uncertainty allows).
ResidualCheck fit_against_stated_sd(const Eigen::VectorXd& e, const Eigen::VectorXd& sd, int k) {
  ResidualCheck c;
  c.name = "stated_sd";
  const double dof = static_cast<double>(e.size() - k);
  if (dof < 1) {
    c.note = "no degrees of freedom left";
    return c;
  }
  c.available = true;
  c.statistic = (e.array() / sd.array()).square().sum();
  c.p_value = stats::chi2_upper_p(c.statistic, dof);
  return c;
}

ResidualCheck from_t(const std::string& name, const GlsT& g, const std::string& note) {
  ResidualCheck c;
  c.name = name;
  c.available = g.available;
  c.statistic = g.t;
  c.p_value = g.available ? g.p : 1.0;
  if (!g.available) c.note = note;
  return c;
}

/// Lack of fit against pure error, GLS form: SS_LOF = |P_G e*|^2 (G* the transformed speed-level indicators),
/// SS_PE = |e*|^2 - SS_LOF; with rho = 0 this is the classical test (Draper & Smith ch. 2).
ResidualCheck lack_of_fit(const Eigen::VectorXd& e, const std::vector<int>& group, int k,
                          const std::vector<Eigen::Index>& order, double rho) {
  ResidualCheck c;
  c.name = "lack_of_fit";
  const auto n = e.size();
  const int m = *std::max_element(group.begin(), group.end()) + 1;
  const double df1 = m - k, df2 = static_cast<double>(n - m);
  if (df2 <= 0) {
    c.note = "no replicates: pure error needs repeated rows at one speed";
    return c;
  }
  if (df1 <= 0) {
    c.note = "as many parameters as speed levels";
    return c;
  }
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(n, m);
  for (Eigen::Index i = 0; i < n; ++i) g(i, group[static_cast<std::size_t>(i)]) = 1.0;
  const Eigen::MatrixXd gs = prais_winsten(g, order, rho);
  const Eigen::VectorXd es = prais_winsten(e, order, rho);
  const Eigen::VectorXd fit = gs * gs.colPivHouseholderQr().solve(es);
  const double ss_lof = fit.squaredNorm(), ss_pe = (es - fit).squaredNorm();
  if (!(ss_pe > 0)) {
    c.note = "replicates agree exactly";
    return c;
  }
  c.available = true;
  c.statistic = (ss_lof / df1) / (ss_pe / df2);
  c.p_value = stats::f_upper_p(c.statistic, df1, df2);
  return c;
}

/// Runs test on the signs of the (whitened) residuals ordered by speed; one-sided: too few runs (clustered signs).
ResidualCheck runs_by_speed(const MeasuredData& d, const Eigen::VectorXd& e, const std::vector<Eigen::Index>& order,
                            double rho) {
  ResidualCheck c;
  c.name = "runs_by_speed";
  Eigen::VectorXd w = e;
  if (rho > 0) {
    const Eigen::VectorXd ws = prais_winsten(e, order, rho);
    for (std::size_t j = 0; j < order.size(); ++j) w(order[j]) = ws(static_cast<Eigen::Index>(j));
  }
  w.array() -= w.mean();
  std::vector<Eigen::Index> by_speed(static_cast<std::size_t>(e.size()));
  std::iota(by_speed.begin(), by_speed.end(), Eigen::Index{0});
  std::stable_sort(by_speed.begin(), by_speed.end(), [&](auto a, auto b) { return d.speed_rpm(a) < d.speed_rpm(b); });
  std::vector<double> v;
  v.reserve(by_speed.size());
  for (auto i : by_speed) v.push_back(w(i));
  const auto r = runs_test(v);
  c.available = r.available;
  c.statistic = r.z;
  c.p_value = r.available ? (r.z < 0 ? 0.5 * r.p_value : 1 - 0.5 * r.p_value) : 1.0;
  if (!r.available) c.note = "one sign only";
  return c;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(2);
  s << v;
  return s.str();
}

}  // namespace

std::vector<std::string> ResidualChecks::failed() const {
  std::vector<std::string> out;
  for (const auto& c : checks)
    if (!c.passed) out.push_back(c.name);
  return out;
}

std::string ResidualChecks::failed_text() const {
  std::string s;
  for (const auto& c : checks)
    if (!c.passed)
      s += (s.empty() ? "" : ", ") + c.name + " (p " + (c.p_value < 1e-4 ? std::string("< 0.0001") : fmt(c.p_value)) +
           ")";
  return s.empty() ? "none" : s;
}

double estimate_ar1_rho(const MeasuredData& data, const Eigen::VectorXd& residuals) {
  const auto* t = time_of(data);
  const auto n = residuals.size();
  if (t == nullptr || n < kMinRowsForAr1) return 0.0;
  const Eigen::VectorXd z = standardised(data.speed_rpm);
  const auto order = time_order(data);
  // Nuisance regressors: the mean of each of nb consecutive blocks of the campaign (4 from 24 rows, else 2), so that a
  // level change of the rig between blocks is not read as correlation, and z + z^2 in speed (the blocks carry the
  // mean).
  const Eigen::Index nb = n >= 24 ? 4 : 2;
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, nb + 2);
  for (std::size_t j = 0; j < order.size(); ++j)
    x(order[j], static_cast<Eigen::Index>(j * static_cast<std::size_t>(nb) / order.size())) = 1.0;
  x.col(nb) = z;
  x.col(nb + 1) = z.array().square().matrix();
  // Restricted (residual) maximum likelihood over a grid of rho: REML corrects the downward bias of the lag-one
  // moment estimate after regressors are removed (Patterson & Thompson, Biometrika 58 (1971) 545-554).
  // l(rho) = -(n - p)/2 ln(RSS*/(n - p)) + ln(1 - rho^2)/2 - ln det(X*'X*)/2, * = Prais–Winsten transformed.
  const double dof = static_cast<double>(n - x.cols());
  double best_rho = 0, best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 95; ++i) {
    const double rho = 0.01 * i;
    const Eigen::MatrixXd xs = prais_winsten(x, order, rho);
    const Eigen::VectorXd es = prais_winsten(residuals, order, rho);
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(xs);
    if (qr.rank() < x.cols()) return 0.0;
    const double rss = (es - xs * qr.solve(es)).squaredNorm();
    if (!(rss > 0)) return 0.0;
    const double logdet = 2 * qr.matrixR().topLeftCorner(x.cols(), x.cols()).diagonal().array().abs().log().sum();
    const double l = -0.5 * dof * std::log(rss / dof) + 0.5 * std::log(1 - rho * rho) - 0.5 * logdet;
    if (l > best) {
      best = l;
      best_rho = rho;
    }
  }
  return std::min(best_rho, kMaxRho);
}

ResidualChecks check_residuals(const MeasuredData& data, const Eigen::VectorXd& e, int fitted_parameters,
                               const std::vector<int>& speed_group, double family_alpha) {
  ResidualChecks r;
  r.family_alpha = family_alpha;
  const auto n = e.size();
  const auto order = time_order(data);
  r.ar1_modelled = time_of(data) != nullptr && n >= kMinRowsForAr1;
  r.ar1_rho = r.ar1_modelled ? estimate_ar1_rho(data, e) : 0.0;
  const double rho = r.ar1_rho;
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n), z = standardised(data.speed_rpm);
  const int levels = *std::max_element(speed_group.begin(), speed_group.end()) + 1;
  // Stated per-row sds (std_kg_s, all positive): the tests of a mean effect also judge it against them.
  const bool stated = data.std_kg_s.size() == n && n > 0 && (data.std_kg_s.array() > 0).all();
  r.stated_sd_used = stated;
  const Eigen::VectorXd* sd = stated ? &data.std_kg_s : nullptr;

  r.checks.push_back(from_t("bias", against_both(gls_t(e, ones, 0, order, rho), sd, e, ones, 0), "too few rows"));
  r.checks.push_back(lack_of_fit(e, speed_group, fitted_parameters, order, rho));
  if (stated) r.checks.push_back(fit_against_stated_sd(e, data.std_kg_s, fitted_parameters));
  r.checks.push_back(runs_by_speed(data, e, order, rho));
  Eigen::MatrixXd x2(n, 2);
  x2 << ones, z;
  r.checks.push_back(from_t("speed_trend", against_both(gls_t(e, x2, 1, order, rho), sd, e, x2, 1), "too few rows"));
  if (levels >= 4) {
    Eigen::MatrixXd x3(n, 3);
    x3 << ones, z, z.array().square().matrix();
    r.checks.push_back(
        from_t("speed_curvature", against_both(gls_t(e, x3, 2, order, rho), sd, e, x3, 2), "too few rows"));
  }
  for (const auto& c : data.covariates) {
    const Eigen::VectorXd x = column(c);
    if (!(x.maxCoeff() > x.minCoeff())) continue;
    Eigen::MatrixXd xc(n, 2);
    xc << ones, standardised(x);
    r.checks.push_back(from_t(c.name == time_column ? "time_trend" : "trend_" + c.name,
                              against_both(gls_t(e, xc, 1, order, rho), sd, e, xc, 1), "too few rows"));
  }
  int available = 0;
  for (const auto& c : r.checks) available += c.available ? 1 : 0;
  r.per_check_alpha = family_alpha / std::max(1, available);
  for (auto& c : r.checks) {
    c.passed = !c.available || c.p_value >= r.per_check_alpha;
    r.all_pass = r.all_pass && c.passed;
  }
  return r;
}

}  // namespace auger::calib

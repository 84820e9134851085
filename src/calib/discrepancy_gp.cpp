// Gaussian-process model discrepancy over speed (and time) for the `unexplained` verdict (discrepancy_gp.hpp).
#include "auger/calib/discrepancy_gp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace auger::calib {

namespace {

enum Param { kConstant = 0, kSpeedSd, kSpeedLength, kTimeSd, kTimeLength, kNoise, kParams };
using LogParams = std::array<double, kParams>;

struct Inputs {
  Eigen::VectorXd speed, time;
  bool uses_time = false;
};

struct Bounds {
  LogParams low{}, high{};
};

GpHyperparameters to_hyper(const LogParams& p, bool uses_time) {
  GpHyperparameters h;
  h.constant_sd_kg_s = std::exp(p[kConstant]);
  h.speed_sd_kg_s = std::exp(p[kSpeedSd]);
  h.speed_length_rpm = std::exp(p[kSpeedLength]);
  h.uses_time = uses_time;
  h.time_sd_kg_s = uses_time ? std::exp(p[kTimeSd]) : 0.0;
  h.time_length_s = uses_time ? std::exp(p[kTimeLength]) : 0.0;
  h.noise_sd_kg_s = std::exp(p[kNoise]);
  return h;
}

double speed_cov(const GpHyperparameters& h, double a, double b) {
  const double d = (a - b) / h.speed_length_rpm;
  return h.constant_sd_kg_s * h.constant_sd_kg_s + h.speed_sd_kg_s * h.speed_sd_kg_s * std::exp(-0.5 * d * d);
}
double time_cov(const GpHyperparameters& h, double a, double b) {
  if (!h.uses_time) return 0.0;
  const double d = (a - b) / h.time_length_s;
  return h.time_sd_kg_s * h.time_sd_kg_s * std::exp(-0.5 * d * d);
}

Inputs rows_of(const Inputs& all, const std::vector<std::size_t>& rows) {
  Inputs s;
  s.uses_time = all.uses_time;
  s.speed.resize(static_cast<Eigen::Index>(rows.size()));
  s.time.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    s.speed(static_cast<Eigen::Index>(i)) = all.speed(static_cast<Eigen::Index>(rows[i]));
    s.time(static_cast<Eigen::Index>(i)) = all.time(static_cast<Eigen::Index>(rows[i]));
  }
  return s;
}

Eigen::MatrixXd covariance(const GpHyperparameters& h, const Inputs& a, const Inputs& b, bool speed_part,
                           bool time_part) {
  Eigen::MatrixXd k(a.speed.size(), b.speed.size());
  for (Eigen::Index i = 0; i < k.rows(); ++i)
    for (Eigen::Index j = 0; j < k.cols(); ++j)
      k(i, j) = (speed_part ? speed_cov(h, a.speed(i), b.speed(j)) : 0.0) +
                (time_part ? time_cov(h, a.time(i), b.time(j)) : 0.0);
  return k;
}

struct Posterior {
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::VectorXd alpha;
  double lml = -std::numeric_limits<double>::infinity();
  bool ok = false;
};

Posterior posterior(const GpHyperparameters& h, const Inputs& x, const Eigen::VectorXd& y) {
  Posterior p;
  Eigen::MatrixXd k = covariance(h, x, x, true, true);
  k.diagonal().array() += h.noise_sd_kg_s * h.noise_sd_kg_s * (1 + 1e-10);
  p.llt.compute(k);
  if (p.llt.info() != Eigen::Success) return p;
  p.alpha = p.llt.solve(y);
  const Eigen::MatrixXd l = p.llt.matrixL();
  // log p(y) = -y' K^-1 y / 2 - sum log L_ii - n/2 log(2 pi)  (Rasmussen & Williams eq. 2.30)
  p.lml = -0.5 * y.dot(p.alpha) - l.diagonal().array().log().sum() -
          0.5 * static_cast<double>(y.size()) * std::log(2 * std::numbers::pi);
  p.ok = std::isfinite(p.lml);
  return p;
}

Bounds bounds_for(const Inputs& x, const Eigen::VectorXd& y) {
  const double sd = std::max(std::sqrt(y.squaredNorm() / static_cast<double>(y.size())), 1e-12);
  const double range_n = std::max(x.speed.maxCoeff() - x.speed.minCoeff(), 1e-6);
  const double range_t = x.uses_time ? std::max(x.time.maxCoeff() - x.time.minCoeff(), 1e-6) : 1.0;
  const double spacing_t = range_t / std::max<double>(1, static_cast<double>(y.size()) - 1);
  Bounds b;
  b.low = {std::log(1e-3 * sd), std::log(1e-3 * sd),     std::log(0.1 * range_n),
           std::log(1e-3 * sd), std::log(2 * spacing_t), std::log(1e-3 * sd)};
  b.high = {std::log(10 * sd), std::log(10 * sd),      std::log(10 * range_n),
            std::log(10 * sd), std::log(10 * range_t), std::log(2 * sd)};
  return b;
}

/// Coordinate search on the log parameters from `start`, within `b`.
LogParams maximise(const Inputs& x, const Eigen::VectorXd& y, LogParams start, const Bounds& b, double* best_lml) {
  for (int i = 0; i < kParams; ++i)
    start[static_cast<std::size_t>(i)] = std::clamp(start[static_cast<std::size_t>(i)], b.low[i], b.high[i]);
  double best = posterior(to_hyper(start, x.uses_time), x, y).lml;
  double step = 1.0;
  int evaluations = 0;
  while (step > 0.01 && evaluations < 4000) {
    bool improved = false;
    for (int c = 0; c < kParams; ++c) {
      if (!x.uses_time && (c == kTimeSd || c == kTimeLength)) continue;
      for (double dir : {1.0, -1.0}) {
        LogParams trial = start;
        const auto cc = static_cast<std::size_t>(c);
        trial[cc] = std::clamp(trial[cc] + dir * step, b.low[cc], b.high[cc]);
        if (trial[cc] == start[cc]) continue;
        const double v = posterior(to_hyper(trial, x.uses_time), x, y).lml;
        ++evaluations;
        if (v > best + 1e-9) {
          best = v;
          start = trial;
          improved = true;
          break;
        }
      }
    }
    if (!improved) step *= 0.5;
  }
  *best_lml = best;
  return start;
}

LogParams fit_hyper(const Inputs& x, const Eigen::VectorXd& y, const LogParams* warm, double* lml) {
  const Bounds b = bounds_for(x, y);
  const double sd = std::max(std::sqrt(y.squaredNorm() / static_cast<double>(y.size())), 1e-12);
  const double range_n = std::max(x.speed.maxCoeff() - x.speed.minCoeff(), 1e-6);
  const double range_t = x.uses_time ? std::max(x.time.maxCoeff() - x.time.minCoeff(), 1e-6) : 1.0;
  std::vector<LogParams> starts;
  if (warm) starts.push_back(*warm);  // a leave-one-out refit starts from the full fit only
  if (!warm)
    for (double ln : {0.3, 1.5})
      starts.push_back({std::log(std::max(std::abs(y.mean()), 0.1 * sd)), std::log(0.5 * sd), std::log(ln * range_n),
                        std::log(0.3 * sd), std::log(0.3 * range_t), std::log(0.5 * sd)});
  LogParams best_p = starts.front();
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& s : starts) {
    double v = 0;
    const auto p = maximise(x, y, s, b, &v);
    if (v > best) {
      best = v;
      best_p = p;
    }
  }
  *lml = best;
  return best_p;
}

}  // namespace

GpDiscrepancy fit_gp_discrepancy(const MeasuredData& data, const Eigen::VectorXd& baseline_prediction,
                                 const std::vector<int>& speed_group,
                                 const std::vector<std::vector<std::size_t>>& holdouts, double baseline_loo_rmse) {
  GpDiscrepancy g;
  const auto n = static_cast<Eigen::Index>(data.size());
  if (n < 5) {
    g.note = "fewer than 5 rows: no Gaussian-process discrepancy";
    return g;
  }
  Inputs x;
  x.speed = data.speed_rpm;
  x.time = Eigen::VectorXd::Zero(n);
  if (const auto* t = data.covariate(time_column)) {
    x.time = Eigen::Map<const Eigen::VectorXd>(t->values.data(), n);
    x.uses_time = x.time.maxCoeff() > x.time.minCoeff();
  }
  const Eigen::VectorXd y = data.mass_flow_kg_s - baseline_prediction;
  double lml = 0;
  const LogParams best = fit_hyper(x, y, nullptr, &lml);
  g.hyper = to_hyper(best, x.uses_time);
  g.log_marginal_likelihood = lml;
  const Posterior post = posterior(g.hyper, x, y);
  if (!post.ok) {
    g.note = "the covariance matrix is not positive definite";
    return g;
  }
  // Corrected prediction per speed level: the speed part (constant + speed term) of the posterior.
  const int levels = *std::max_element(speed_group.begin(), speed_group.end()) + 1;
  for (int lv = 0; lv < levels; ++lv) {
    GpLevelPrediction p;
    int count = 0;
    for (Eigen::Index i = 0; i < n; ++i)
      if (speed_group[static_cast<std::size_t>(i)] == lv) {
        if (count == 0) p.speed_rpm = data.speed_rpm(i);
        p.baseline_kg_s += baseline_prediction(i);
        ++count;
      }
    p.baseline_kg_s /= count;
    Inputs star;
    star.speed = Eigen::VectorXd::Constant(1, p.speed_rpm);
    star.time = Eigen::VectorXd::Zero(1);
    star.uses_time = x.uses_time;
    const Eigen::VectorXd ks = covariance(g.hyper, x, star, true, false).col(0);
    p.correction_kg_s = ks.dot(post.alpha);
    const double prior = speed_cov(g.hyper, p.speed_rpm, p.speed_rpm);
    const double var = std::max(0.0, prior - ks.dot(post.llt.solve(ks)));
    p.corrected_kg_s = p.baseline_kg_s + p.correction_kg_s;
    const double half = 1.959963984540054 * std::sqrt(var);
    p.ci95_low = p.corrected_kg_s - half;
    p.ci95_high = p.corrected_kg_s + half;
    const double new_run = 1.959963984540054 * std::sqrt(var + g.hyper.noise_sd_kg_s * g.hyper.noise_sd_kg_s +
                                                         g.hyper.time_sd_kg_s * g.hyper.time_sd_kg_s);
    p.prediction95_low = p.corrected_kg_s - new_run;
    p.prediction95_high = p.corrected_kg_s + new_run;
    if (std::abs(p.correction_kg_s) > std::abs(g.largest_correction_kg_s)) {
      g.largest_correction_kg_s = p.correction_kg_s;
      g.largest_correction_at_rpm = p.speed_rpm;
    }
    g.levels.push_back(p);
  }
  std::sort(g.levels.begin(), g.levels.end(), [](const auto& a, const auto& b) { return a.speed_rpm < b.speed_rpm; });
  if (x.uses_time) {
    const Eigen::VectorXd tp = covariance(g.hyper, x, x, false, true) * post.alpha;
    g.time_part_range_kg_s = tp.maxCoeff() - tp.minCoeff();
  }
  // Leave one group out, hyperparameters refitted on the training rows (warm start from the full fit).
  g.loo_predicted = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  for (const auto& held : holdouts) {
    std::vector<bool> is_held(static_cast<std::size_t>(n), false);
    for (auto i : held) is_held[i] = true;
    std::vector<std::size_t> train;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
      if (!is_held[i]) train.push_back(i);
    if (train.size() < 4) continue;
    const Inputs xt = rows_of(x, train), xh = rows_of(x, held);
    Eigen::VectorXd yt(static_cast<Eigen::Index>(train.size()));
    for (std::size_t i = 0; i < train.size(); ++i)
      yt(static_cast<Eigen::Index>(i)) = y(static_cast<Eigen::Index>(train[i]));
    double v = 0;
    const auto h = to_hyper(fit_hyper(xt, yt, &best, &v), x.uses_time);
    const Posterior pt = posterior(h, xt, yt);
    if (!pt.ok) continue;
    const Eigen::VectorXd mean = covariance(h, xh, xt, true, true) * pt.alpha;
    for (std::size_t j = 0; j < held.size(); ++j) {
      const auto r = static_cast<Eigen::Index>(held[j]);
      g.loo_predicted(r) = baseline_prediction(r) + mean(static_cast<Eigen::Index>(j));
    }
  }
  const Eigen::VectorXd loo_e = data.mass_flow_kg_s - g.loo_predicted;
  g.loo_rmse = loo_e.allFinite() ? std::sqrt(loo_e.squaredNorm() / static_cast<double>(n))
                                 : std::numeric_limits<double>::infinity();
  g.baseline_loo_rmse = baseline_loo_rmse;
  g.loo_gain_percent = 100 * (1 - g.loo_rmse / baseline_loo_rmse);
  g.available = true;
  g.note =
      "Gaussian-process discrepancy over speed" + std::string(x.uses_time ? " and time_s" : "") +
      " (Kennedy & O'Hagan 2001), hyperparameters by maximum marginal likelihood, refitted in every leave-one-out fold";
  return g;
}

}  // namespace auger::calib

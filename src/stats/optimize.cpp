#include "auger/stats/optimize.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <functional>
#include <limits>

#include "auger/core/error.hpp"

namespace auger::stats {

namespace {

using Function = std::function<double(const Eigen::VectorXd&)>;

// 6 significant digits, enough for messages about response values.
std::string short_value(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", value);
  return buf;
}
using Gradient = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// Starting points: the lattice {−r, 0, r}^k (centre included) or, when that exceeds max_starts, the centre, the
// 2k axis points and Halton points filling the region.
std::vector<Eigen::VectorXd> start_points(int k, const DesignRegion& region, int max_starts) {
  std::vector<Eigen::VectorXd> starts;
  const double r = region.radius;
  const double lattice = std::pow(3.0, k);
  if (lattice <= max_starts) {
    std::vector<int> digit(static_cast<std::size_t>(k), 0);
    for (int m = 0; m < static_cast<int>(lattice); ++m) {
      Eigen::VectorXd x(k);
      int code = m;
      for (int i = 0; i < k; ++i) {
        x[i] = r * ((code % 3) - 1);
        code /= 3;
      }
      starts.push_back(region.project(x));
    }
    return starts;
  }
  starts.push_back(Eigen::VectorXd::Zero(k));
  for (int i = 0; i < k; ++i)
    for (double s : {-r, r}) {
      Eigen::VectorXd x = Eigen::VectorXd::Zero(k);
      x[i] = s;
      starts.push_back(x);
    }
  static const int primes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71};
  for (int m = 1; static_cast<int>(starts.size()) < max_starts; ++m) {
    Eigen::VectorXd x(k);
    for (int i = 0; i < k; ++i) {
      const int base = primes[i % 20] + (i / 20) * 2;  // radical inverse (Halton); bases repeat only beyond k = 20
      double f = 1.0, value = 0.0;
      for (int n = m; n > 0; n /= base) {
        f /= base;
        value += f * (n % base);
      }
      x[i] = r * (2.0 * value - 1.0);
    }
    starts.push_back(region.project(x));
  }
  return starts;
}

// Projected gradient descent with Armijo backtracking along the projection arc (Bertsekas §2.3).
Eigen::VectorXd projected_descent(const Function& f, const Gradient& grad, Eigen::VectorXd x,
                                  const DesignRegion& region, int max_iterations = 4000) {
  x = region.project(x);
  double fx = f(x);
  double step = 1.0;
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::VectorXd g = grad(x);
    if (!g.allFinite()) throw NumericalError("optimisation: gradient is not finite at a trial point");
    double alpha = step;
    Eigen::VectorXd next = x;
    double f_next = fx;
    bool accepted = false;
    for (int backtrack = 0; backtrack < 60; ++backtrack) {
      next = region.project(x - alpha * g);
      f_next = f(next);
      if (f_next <= fx - 1e-4 * g.dot(x - next)) {
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) break;
    const double moved = (next - x).norm();
    x = next;
    const double decrease = fx - f_next;
    fx = f_next;
    step = std::min(alpha * 4.0, 1e6);
    if (moved <= 1e-13 * (1.0 + x.norm())) break;
    if (decrease <= 1e-17 * (1.0 + std::abs(fx)) && moved <= 1e-9) break;
  }
  return x;
}

double criterion_value(const RegressionFit& fit, SolutionRule rule, const Eigen::VectorXd& x) {
  if (rule == SolutionRule::nearest_centre) return x.squaredNorm();
  const Eigen::VectorXd m = fit.model_row(x);
  return m.dot(fit.xtx_inverse * m);
}

Eigen::VectorXd criterion_gradient(const RegressionFit& fit, SolutionRule rule, const Eigen::VectorXd& x) {
  if (rule == SolutionRule::nearest_centre) return 2.0 * x;
  const Eigen::Index k = x.size();
  const Eigen::VectorXd m = fit.model_row(x);
  const Eigen::VectorXd w = fit.xtx_inverse * m;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(k);
  for (int j = 0; j < fit.p; ++j)
    for (Eigen::Index i = 0; i < k; ++i)
      g[i] += 2.0 * w[j] * fit.terms[static_cast<std::size_t>(j)].derivative(x, static_cast<int>(i));
  return g;
}

void check_region(const DesignRegion& region) {
  if (!(region.radius > 0.0) || !std::isfinite(region.radius))
    throw InputError("optimisation region", "radius " + format_value(region.radius) + " is not positive",
                     "use radius 1 for the factorial box or e.g. sqrt(k) for a sphere through the corners");
}

std::string rule_text(SolutionRule rule) {
  return rule == SolutionRule::nearest_centre
             ? "of all points in the region with predicted response equal to the target, the one nearest the design "
               "centre in coded units (smallest ||x||^2)"
             : "of all points in the region with predicted response equal to the target, the one with the least "
               "prediction variance x'(X'X)^-1 x";
}

OptimumResult finish(const RegressionFit& fit, const Eigen::VectorXd& x, const OptimizeOptions& options) {
  OptimumResult out;
  out.coded = x;
  out.actual = fit.to_actual(x);
  out.prediction = predict(fit, x, true, options.confidence);
  out.on_boundary = options.region.on_boundary(x);
  return out;
}

}  // namespace

Eigen::VectorXd DesignRegion::project(const Eigen::Ref<const Eigen::VectorXd>& coded) const {
  if (shape == Shape::box) return coded.cwiseMax(-radius).cwiseMin(radius);
  const double norm = coded.norm();
  return norm > radius ? Eigen::VectorXd(coded * (radius / norm)) : Eigen::VectorXd(coded);
}

bool DesignRegion::contains(const Eigen::Ref<const Eigen::VectorXd>& coded, double tolerance) const {
  if (shape == Shape::box) return coded.cwiseAbs().maxCoeff() <= radius + tolerance;
  return coded.norm() <= radius + tolerance;
}

bool DesignRegion::on_boundary(const Eigen::Ref<const Eigen::VectorXd>& coded, double tolerance) const {
  if (shape == Shape::box) return coded.size() > 0 && coded.cwiseAbs().maxCoeff() >= radius - tolerance;
  return coded.norm() >= radius - tolerance;
}

std::string DesignRegion::describe() const {
  return shape == Shape::box ? "coded box [-" + format_value(radius) + ", " + format_value(radius) + "]^k"
                             : "coded sphere ||x|| <= " + format_value(radius);
}

ReachableRange reachable_range(const RegressionFit& fit, const DesignRegion& region) {
  check_region(region);
  const int k = static_cast<int>(fit.factor_names.size());
  ReachableRange out;
  out.min = std::numeric_limits<double>::infinity();
  out.max = -std::numeric_limits<double>::infinity();
  const Function y = [&](const Eigen::VectorXd& x) { return fit.predict_coded(x); };
  const Function minus_y = [&](const Eigen::VectorXd& x) { return -fit.predict_coded(x); };
  const Gradient dy = [&](const Eigen::VectorXd& x) { return fit.gradient_coded(x); };
  const Gradient minus_dy = [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(-fit.gradient_coded(x)); };
  for (const Eigen::VectorXd& start : start_points(k, region, 729)) {
    const Eigen::VectorXd lo = projected_descent(y, dy, start, region);
    const Eigen::VectorXd hi = projected_descent(minus_y, minus_dy, start, region);
    const double ylo = y(lo), yhi = y(hi);
    if (ylo < out.min) {
      out.min = ylo;
      out.argmin = lo;
    }
    if (yhi > out.max) {
      out.max = yhi;
      out.argmax = hi;
    }
  }
  return out;
}

OptimumResult optimize_extreme(const RegressionFit& fit, Goal goal, const OptimizeOptions& options) {
  const ReachableRange range = reachable_range(fit, options.region);
  OptimumResult out = finish(fit, goal == Goal::minimise ? range.argmin : range.argmax, options);
  out.range = range;
  out.target = out.prediction.value;
  out.criterion = criterion_value(fit, options.rule, out.coded);
  out.rule = std::string(goal == Goal::minimise ? "smallest" : "largest") + " predicted response in the " +
             options.region.describe();
  return out;
}

OptimumResult optimize_to_target(const RegressionFit& fit, double target, const OptimizeOptions& options) {
  if (!std::isfinite(target))
    throw InputError("optimisation target", "target is " + format_value(target), "give a finite response value");
  if (!fit.has_residual_df)
    throw ModelError("optimisation reports intervals and needs residual degrees of freedom (fix: add runs)");
  const ReachableRange range = reachable_range(fit, options.region);
  const double scale = std::max(1.0, range.max - range.min);
  const double tolerance = options.target_tolerance * scale;
  if (target < range.min - tolerance || target > range.max + tolerance)
    throw InputError("optimisation target",
                     "target " + format_value(target) + " is outside the reachable range [" +
                         short_value(range.min) + ", " + short_value(range.max) + "] of the fitted " +
                         fit.response_name + " over the " + options.region.describe(),
                     "choose a target inside the reachable range or enlarge the region");
  const int k = static_cast<int>(fit.factor_names.size());
  const double span = std::max(range.max - range.min, 1e-300);

  // Augmented Lagrangian on the scaled constraint c(x) = (ŷ(x) − target)/span.
  Eigen::VectorXd best;
  double best_criterion = std::numeric_limits<double>::infinity();
  for (const Eigen::VectorXd& start : start_points(k, options.region, options.max_starts)) {
    Eigen::VectorXd x = start;
    double lambda = 0.0, mu = 10.0;
    for (int outer = 0; outer < 60; ++outer) {
      const Function lagrangian = [&](const Eigen::VectorXd& z) {
        const double c = (fit.predict_coded(z) - target) / span;
        return criterion_value(fit, options.rule, z) - lambda * c + 0.5 * mu * c * c;
      };
      const Gradient lagrangian_gradient = [&](const Eigen::VectorXd& z) {
        const double c = (fit.predict_coded(z) - target) / span;
        return Eigen::VectorXd(criterion_gradient(fit, options.rule, z) +
                               (mu * c - lambda) / span * fit.gradient_coded(z));
      };
      x = projected_descent(lagrangian, lagrangian_gradient, x, options.region);
      const double c = (fit.predict_coded(x) - target) / span;
      if (std::abs(c) * span <= tolerance) break;
      lambda -= mu * c;
      if (outer > 3) mu = std::min(mu * 2.0, 1e4);
    }
    if (std::abs(fit.predict_coded(x) - target) > tolerance) continue;
    const double crit = criterion_value(fit, options.rule, x);
    if (crit < best_criterion - 1e-12) {
      best_criterion = crit;
      best = x;
    }
  }
  if (best.size() == 0)
    throw NumericalError("optimisation: no start converged onto target " + format_value(target) +
                         " (reachable range [" + format_value(range.min) + ", " + format_value(range.max) +
                         "]); loosen target_tolerance or report this model");
  OptimumResult out = finish(fit, best, options);
  out.target = target;
  out.criterion = best_criterion;
  out.rule = rule_text(options.rule);
  out.range = range;
  return out;
}

double desirability(const DesirabilityGoal& goal, double y) {
  if (!(goal.low < goal.high))
    throw InputError("desirability goal", "low " + format_value(goal.low) + " is not below high " +
                                              format_value(goal.high),
                     "give low < high");
  if (!(goal.weight_low > 0) || !(goal.weight_high > 0) || !(goal.importance > 0))
    throw InputError("desirability goal", "weights and importance must be positive", "use e.g. 1");
  switch (goal.kind) {
    case DesirabilityGoal::Kind::maximise:
      if (y <= goal.low) return 0.0;
      if (y >= goal.high) return 1.0;
      return std::pow((y - goal.low) / (goal.high - goal.low), goal.weight_low);
    case DesirabilityGoal::Kind::minimise:
      if (y <= goal.low) return 1.0;
      if (y >= goal.high) return 0.0;
      return std::pow((goal.high - y) / (goal.high - goal.low), goal.weight_high);
    case DesirabilityGoal::Kind::target:
      if (!(goal.target >= goal.low && goal.target <= goal.high))
        throw InputError("desirability goal", "target " + format_value(goal.target) + " is outside [" +
                                                  format_value(goal.low) + ", " + format_value(goal.high) + "]",
                         "put the target between low and high");
      if (y < goal.low || y > goal.high) return 0.0;
      if (y <= goal.target)
        return goal.target == goal.low ? 1.0 : std::pow((y - goal.low) / (goal.target - goal.low), goal.weight_low);
      return goal.target == goal.high ? 1.0
                                      : std::pow((goal.high - y) / (goal.high - goal.target), goal.weight_high);
  }
  return 0.0;
}

DesirabilityResult optimize_desirability(const std::vector<const RegressionFit*>& fits,
                                         const std::vector<DesirabilityGoal>& goals, const OptimizeOptions& options) {
  check_region(options.region);
  if (fits.empty() || fits.size() != goals.size())
    throw InputError("desirability", std::to_string(fits.size()) + " responses for " +
                                         std::to_string(goals.size()) + " goals",
                     "give one goal per fitted response");
  for (const RegressionFit* f : fits) {
    if (f == nullptr) throw InputError("desirability", "a response fit is missing", "pass every fit");
    bool same_coding = f->factor_names == fits[0]->factor_names && f->coding.size() == fits[0]->coding.size();
    for (std::size_t i = 0; same_coding && i < f->coding.size(); ++i)
      same_coding = f->coding[i].low == fits[0]->coding[i].low && f->coding[i].high == fits[0]->coding[i].high;
    if (!same_coding)
      throw InputError("desirability", "response '" + f->response_name + "' uses other factors or another coding",
                       "fit every response on the same factors with the same low/high coding");
  }
  for (const auto& g : goals) desirability(g, g.low);  // validates each goal
  const int k = static_cast<int>(fits[0]->factor_names.size());
  double importance_sum = 0.0;
  for (const auto& g : goals) importance_sum += g.importance;
  const auto overall = [&](const Eigen::VectorXd& x) {
    double log_d = 0.0;
    for (std::size_t r = 0; r < fits.size(); ++r) {
      const double d = desirability(goals[r], fits[r]->predict_coded(x));
      if (d <= 0.0) return 0.0;
      log_d += goals[r].importance * std::log(d);
    }
    return std::exp(log_d / importance_sum);
  };
  // Nelder–Mead (Nocedal & Wright §9.5) on −D with every vertex projected into the region.
  Eigen::VectorXd best = Eigen::VectorXd::Zero(k);
  double best_value = overall(best);
  for (const Eigen::VectorXd& start : start_points(k, options.region, options.max_starts)) {
    std::vector<Eigen::VectorXd> simplex{start};
    for (int i = 0; i < k; ++i) {
      Eigen::VectorXd v = start;
      v[i] += v[i] > 0 ? -0.25 * options.region.radius : 0.25 * options.region.radius;
      simplex.push_back(options.region.project(v));
    }
    std::vector<double> value;
    value.reserve(simplex.size());
    for (const auto& v : simplex) value.push_back(-overall(v));
    for (int it = 0; it < 400 * k; ++it) {
      std::vector<std::size_t> order(simplex.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return value[a] < value[b]; });
      std::vector<Eigen::VectorXd> s2;
      std::vector<double> v2;
      for (std::size_t i : order) {
        s2.push_back(simplex[i]);
        v2.push_back(value[i]);
      }
      simplex.swap(s2);
      value.swap(v2);
      double size = 0.0;
      for (std::size_t i = 1; i < simplex.size(); ++i) size = std::max(size, (simplex[i] - simplex[0]).norm());
      if (size < 1e-10) break;
      Eigen::VectorXd centroid = Eigen::VectorXd::Zero(k);
      for (std::size_t i = 0; i + 1 < simplex.size(); ++i) centroid += simplex[i];
      centroid /= static_cast<double>(simplex.size() - 1);
      const Eigen::VectorXd& worst = simplex.back();
      const auto trial = [&](double t) { return Eigen::VectorXd(options.region.project(centroid + t * (worst - centroid))); };
      const Eigen::VectorXd reflected = trial(-1.0);
      const double fr = -overall(reflected);
      if (fr < value.front()) {
        const Eigen::VectorXd expanded = trial(-2.0);
        const double fe = -overall(expanded);
        simplex.back() = fe < fr ? expanded : reflected;
        value.back() = std::min(fe, fr);
      } else if (fr < value[value.size() - 2]) {
        simplex.back() = reflected;
        value.back() = fr;
      } else {
        const Eigen::VectorXd contracted = trial(0.5);
        const double fc = -overall(contracted);
        if (fc < value.back()) {
          simplex.back() = contracted;
          value.back() = fc;
        } else {
          for (std::size_t i = 1; i < simplex.size(); ++i) {
            simplex[i] = options.region.project(simplex[0] + 0.5 * (simplex[i] - simplex[0]));
            value[i] = -overall(simplex[i]);
          }
        }
      }
    }
    const std::size_t arg = static_cast<std::size_t>(std::min_element(value.begin(), value.end()) - value.begin());
    if (-value[arg] > best_value + 1e-14) {
      best_value = -value[arg];
      best = simplex[arg];
    }
  }
  DesirabilityResult out;
  out.coded = best;
  out.actual = fits[0]->to_actual(best);
  out.overall = best_value;
  for (std::size_t r = 0; r < fits.size(); ++r) {
    out.predictions.push_back(predict(*fits[r], best, true, options.confidence));
    out.individual.push_back(desirability(goals[r], out.predictions.back().value));
  }
  return out;
}

}  // namespace auger::stats

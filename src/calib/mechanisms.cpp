// The library of named discrepancy mechanisms (equations and sources in mechanisms.hpp and docs/discrepancy.md).
#include "auger/calib/mechanisms.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/core/text.hpp"
#include "auger/core/math.hpp"

namespace auger::calib {

BaselineFreedom parse_baseline_freedom(const std::string& text) {
  if (text == "none") return BaselineFreedom::none;
  if (text == "scale") return BaselineFreedom::scale;
  if (text == "offset") return BaselineFreedom::offset;
  if (text == "scale+offset" || text == "offset+scale") return BaselineFreedom::scale_and_offset;
  throw InputError("--freedom " + text, "unknown calibration freedom '" + text + "'", "use none, scale, offset or scale+offset");
}

std::string to_string(BaselineFreedom freedom) {
  switch (freedom) {
    case BaselineFreedom::none: return "none";
    case BaselineFreedom::scale: return "scale";
    case BaselineFreedom::offset: return "offset";
    case BaselineFreedom::scale_and_offset: return "scale+offset";
  }
  return "none";
}

int freedom_parameter_count(BaselineFreedom freedom) {
  return freedom == BaselineFreedom::none ? 0 : (freedom == BaselineFreedom::scale_and_offset ? 2 : 1);
}

double froude_number_at(double speed_rpm, double radius_m, double gravity_m_s2) {
  const double omega = 2 * std::numbers::pi * speed_rpm / 60.0;
  return omega * omega * radius_m / gravity_m_s2;
}

double smooth_positive_part(double x, double width) { return 0.5 * (x + std::sqrt(x * x + width * width)); }

std::string Mechanism::not_applicable_reason(const MeasuredData&, BaselineFreedom) const { return {}; }
std::string Mechanism::implausible(const std::vector<ParameterEstimate>&) const { return {}; }
std::string Mechanism::unidentified(const std::vector<ParameterEstimate>& estimates, const MeasuredData&) const {
  const std::size_t km = parameters().size();
  for (std::size_t i = estimates.size() - std::min(km, estimates.size()); i < estimates.size(); ++i) {
    const auto& p = estimates[i];
    if (!(p.ci_low > 0 || p.ci_high < 0) || !std::isfinite(p.ci_low) || !std::isfinite(p.ci_high))
      return "the 95 % interval of " + p.name + " (" + format_value(p.ci_low) + " to " + format_value(p.ci_high) + ") includes zero";
  }
  return {};
}

namespace {

std::string fmt(double v, int significant = 3) { return format_significant(v, significant); }
std::string pm(const ParameterEstimate& p) {
  return fmt(p.estimate) + " ± " + fmt(0.5 * (p.ci_high - p.ci_low), 2) + (p.unit.empty() || p.unit == "1" ? "" : " " + p.unit);
}

/// Rows whose speed is closest to `rpm`; the mean of v over them.
double mean_at_speed(const MeasuredData& d, const Eigen::VectorXd& v, double rpm, double* used_rpm) {
  double best = d.speed_rpm(0);
  for (Eigen::Index i = 0; i < d.speed_rpm.size(); ++i)
    if (std::abs(d.speed_rpm(i) - rpm) < std::abs(best - rpm)) best = d.speed_rpm(i);
  double s = 0;
  int c = 0;
  for (Eigen::Index i = 0; i < d.speed_rpm.size(); ++i)
    if (std::abs(d.speed_rpm(i) - best) < 1e-6) {
      s += v(i);
      ++c;
    }
  if (used_rpm) *used_rpm = best;
  return s / c;
}

Eigen::VectorXd column_vector(const NamedColumn& c) {
  return Eigen::Map<const Eigen::VectorXd>(c.values.data(), static_cast<Eigen::Index>(c.values.size()));
}

class NoMechanism final : public Mechanism {
 public:
  std::string name() const override { return "none"; }
  std::string explanation() const override { return "nothing beyond measurement noise: the baseline explains the data"; }
  std::vector<MechanismParameter> parameters() const override { return {}; }
  Eigen::VectorXd initial_guess(const MeasuredData&, const Eigen::VectorXd&) const override { return {}; }
  Eigen::VectorXd apply(const MeasuredData&, const Eigen::VectorXd& q, const Eigen::VectorXd&) const override { return q; }
  std::string reading(const std::vector<ParameterEstimate>&, const MeasuredData&, const Eigen::VectorXd&) const override {
    return "no mechanism: the residuals are consistent with noise";
  }
};

class ClearanceBackflow final : public Mechanism {
 public:
  explicit ClearanceBackflow(const MechanismSettings& s) : s_(s) {}
  std::string name() const override { return "clearance_backflow"; }
  std::string explanation() const override {
    return "powder leaks back through the flight-tube clearance at a rate independent of speed, so the flow is short "
           "by a constant (Owen & Cleary 2009: throughput falls with clearance)";
  }
  std::vector<MechanismParameter> parameters() const override {
    return {{"leak_kg_s", "kg/s", "back-flow through the clearance"}};
  }
  // The flights stay full; powder runs back over their edge (fill kept).
  std::optional<double> fill_response() const override { return 0.0; }
  std::string not_applicable_reason(const MeasuredData&, BaselineFreedom f) const override {
    if (f == BaselineFreedom::offset || f == BaselineFreedom::scale_and_offset)
      return "a constant leak is the same as the offset freedom (not identifiable)";
    return {};
  }
  Eigen::VectorXd initial_guess(const MeasuredData& d, const Eigen::VectorXd& base) const override {
    return Eigen::VectorXd::Constant(1, (base - d.mass_flow_kg_s).mean());
  }
  Eigen::VectorXd apply(const MeasuredData&, const Eigen::VectorXd& q, const Eigen::VectorXd& t) const override {
    return (q.array() - t(0)).matrix();
  }
  std::string implausible(const std::vector<ParameterEstimate>& p) const override {
    return p.back().estimate > 0 ? std::string() : "the fitted leak is negative (the flow exceeds the simulation): not a back-flow";
  }
  std::string reading(const std::vector<ParameterEstimate>& p, const MeasuredData& d, const Eigen::VectorXd&) const override {
    double at = 0;
    const double flow = mean_at_speed(d, d.mass_flow_kg_s, s_.reference_speed_rpm, &at);
    return "the fitted leak is " + pm(p.back()) + ", " + fmt(100 * p.back().estimate / flow, 2) + " % of the flow at " +
           fmt(at) + " r/min";
  }

 private:
  MechanismSettings s_;
};

class IntakeSaturation final : public Mechanism {
 public:
  explicit IntakeSaturation(const MechanismSettings& s) : s_(s) {}
  std::string name() const override { return "intake_saturation"; }
  std::string explanation() const override {
    return "the feed section cannot fill the flights as speed rises: throughput saturates, Q = q / (1 + q / Q_max)";
  }
  std::vector<MechanismParameter> parameters() const override {
    return {{"inverse_capacity_s_per_kg", "s/kg", "1 / Q_max, Q_max the intake capacity of the feed section"}};
  }
  // Q = rho_b phi A p n at a given speed: the lost flow is lost fill, phi/phi_0 = Q/q.
  std::optional<double> fill_response() const override { return 1.0; }
  Eigen::VectorXd initial_guess(const MeasuredData& d, const Eigen::VectorXd& base) const override {
    // First order in s: Q ~ q - s q^2, so s ~ sum((q - Q) q^2) / sum(q^4).
    const Eigen::ArrayXd q = base.array();
    return Eigen::VectorXd::Constant(1, ((q - d.mass_flow_kg_s.array()) * q * q).sum() / (q * q * q * q).sum());
  }
  Eigen::VectorXd apply(const MeasuredData&, const Eigen::VectorXd& q, const Eigen::VectorXd& t) const override {
    return (q.array() / (1.0 + t(0) * q.array())).matrix();
  }
  std::string implausible(const std::vector<ParameterEstimate>& p) const override {
    return p.back().estimate > 0 ? std::string() : "1/Q_max is negative (the flow rises faster than the baseline): not a saturation";
  }
  std::string reading(const std::vector<ParameterEstimate>& p, const MeasuredData& d, const Eigen::VectorXd& q) const override {
    const auto& s = p.back();
    double at = 0;
    const double qa = mean_at_speed(d, q, s_.reference_speed_rpm, &at);
    std::string cap = "Q_max = " + fmt(1 / s.estimate) + " kg/s";
    if (s.ci_low > 0) cap += " (95 % CI " + fmt(1 / s.ci_high) + " to " + fmt(1 / s.ci_low) + " kg/s)";
    else cap += " (95 % CI unbounded above: s = " + pm(s) + ")";
    return "the feed section saturates at " + cap + "; at " + fmt(at) + " r/min it takes " +
           fmt(100 * s.estimate * qa / (1 + s.estimate * qa), 2) + " % off the baseline";
  }

 private:
  MechanismSettings s_;
};

class CentrifugalRolloff final : public Mechanism {
 public:
  explicit CentrifugalRolloff(const MechanismSettings& s) : s_(s) {}
  std::string name() const override { return "centrifugal_rolloff"; }
  std::string explanation() const override {
    return "above a critical Froude number Fr = w^2 R / g the powder rides round with the screw and the volumetric "
           "efficiency falls (Roberts 1999: eta = tan(lambda)/(tan(lambda)+tan(alpha)) drops as the bulk rotates)";
  }
  std::vector<MechanismParameter> parameters() const override {
    return {{"rolloff_slope", "1", "fractional loss of efficiency per unit Froude number above Fr_c"},
            {"critical_froude", "1", "Froude number at which roll-off starts"}};
  }
  // The bulk rotates with the full flights (Roberts 1999: the velocity angle falls, not the fill).
  std::optional<double> fill_response() const override { return 0.0; }
  std::string not_applicable_reason(const MeasuredData& d, BaselineFreedom) const override {
    std::vector<double> speeds(d.speed_rpm.data(), d.speed_rpm.data() + d.speed_rpm.size());
    std::sort(speeds.begin(), speeds.end());
    speeds.erase(std::unique(speeds.begin(), speeds.end()), speeds.end());
    if (speeds.size() < 4) return "needs at least 4 speed levels to place a critical speed";
    return {};
  }
  double factor(double rpm, double k, double fr_c) const {
    return 1.0 - k * smooth_positive_part(froude_number_at(rpm, s_.flight_radius_m, s_.gravity_m_s2) - fr_c, kWidth);
  }
  Eigen::VectorXd initial_guess(const MeasuredData& d, const Eigen::VectorXd& base) const override {
    // Profile: for each candidate Fr_c on the data's Froude range, k by linear least squares; keep the best.
    double fr_lo = 1e300, fr_hi = 0;
    for (Eigen::Index i = 0; i < d.speed_rpm.size(); ++i) {
      const double fr = froude_number_at(d.speed_rpm(i), s_.flight_radius_m, s_.gravity_m_s2);
      fr_lo = std::min(fr_lo, fr);
      fr_hi = std::max(fr_hi, fr);
    }
    Eigen::VectorXd best = Eigen::Vector2d(0.0, 0.5 * (fr_lo + fr_hi));
    double best_rss = 1e300;
    for (int j = 0; j <= 40; ++j) {
      const double fr_c = fr_lo + (fr_hi - fr_lo) * j / 40.0;
      Eigen::VectorXd g(d.speed_rpm.size());
      for (Eigen::Index i = 0; i < g.size(); ++i)
        g(i) = base(i) * smooth_positive_part(froude_number_at(d.speed_rpm(i), s_.flight_radius_m, s_.gravity_m_s2) - fr_c, kWidth);
      const double gg = g.squaredNorm();
      if (!(gg > 0)) continue;
      const double k = g.dot(base - d.mass_flow_kg_s) / gg;
      const double rss = (base - k * g - d.mass_flow_kg_s).squaredNorm();
      if (rss < best_rss) {
        best_rss = rss;
        best = Eigen::Vector2d(k, fr_c);
      }
    }
    return best;
  }
  Eigen::VectorXd apply(const MeasuredData& rows, const Eigen::VectorXd& q, const Eigen::VectorXd& t) const override {
    Eigen::VectorXd out(q.size());
    for (Eigen::Index i = 0; i < q.size(); ++i) out(i) = q(i) * factor(rows.speed_rpm(i), t(0), t(1));
    return out;
  }
  std::string implausible(const std::vector<ParameterEstimate>& p) const override {
    if (!(p[p.size() - 2].estimate > 0)) return "the roll-off slope is not positive: efficiency does not fall";
    if (!(p.back().estimate > 0)) return "the critical Froude number is not positive";
    return {};
  }
  std::string unidentified(const std::vector<ParameterEstimate>& p, const MeasuredData& d) const override {
    if (auto why = Mechanism::unidentified(p, d); !why.empty()) return why;
    const double n_c = critical_speed_rpm(p.back().estimate);
    if (!(n_c > d.speed_rpm.minCoeff() && n_c < d.speed_rpm.maxCoeff()))
      return "the critical speed " + fmt(n_c) + " r/min lies outside the measured range " + fmt(d.speed_rpm.minCoeff()) + "-" +
             fmt(d.speed_rpm.maxCoeff()) + " r/min";
    return {};
  }
  double critical_speed_rpm(double fr_c) const {
    return 60.0 / (2 * std::numbers::pi) * std::sqrt(std::max(0.0, fr_c) * s_.gravity_m_s2 / s_.flight_radius_m);
  }
  std::string reading(const std::vector<ParameterEstimate>& p, const MeasuredData& d, const Eigen::VectorXd&) const override {
    const auto& k = p[p.size() - 2];
    const auto& fr = p.back();
    const double n_c = 60.0 / (2 * std::numbers::pi) * std::sqrt(std::max(0.0, fr.estimate) * s_.gravity_m_s2 / s_.flight_radius_m);
    const double n_max = d.speed_rpm.maxCoeff();
    return "volumetric efficiency starts to fall at Fr_c = " + pm(fr) + " (" + fmt(n_c) + " r/min at R = " +
           fmt(s_.flight_radius_m) + " m) by " + pm(k) + " per unit Fr; at " + fmt(n_max) + " r/min the flow is " +
           fmt(100 * (1 - factor(n_max, k.estimate, fr.estimate)), 2) + " % below the baseline";
  }

 private:
  static constexpr double kWidth = 0.02;  ///< smoothing width of the hinge in Froude units
  MechanismSettings s_;
};

/// Number of distinct speeds (levels closer than 1e-6 r/min are one).
std::size_t speed_level_count(const MeasuredData& d) {
  std::size_t levels = 0;
  for (Eigen::Index i = 0; i < d.speed_rpm.size(); ++i) {
    bool seen = false;
    for (Eigen::Index j = 0; j < i && !seen; ++j) seen = std::abs(d.speed_rpm(i) - d.speed_rpm(j)) < 1e-6;
    levels += seen ? 0 : 1;
  }
  return levels;
}

/// Q = q / (1 + (s q)^2)^(1/2), i.e. Q^-2 = q^-2 + Q_max^-2: the intake saturation with the knee exponent m = 2 of the
/// family Q^-m = q^-m + Q_max^-m (m = 1: intake_saturation, the two limits adding like resistances in series; m = 2
/// adds them in quadrature, a sharper knee). The exponent is chosen from {1, 2}: the choice counts as one parameter.
class IntakeSaturationShaped final : public Mechanism {
 public:
  explicit IntakeSaturationShaped(const MechanismSettings& s) : s_(s) {}
  std::string name() const override { return "intake_saturation_shaped"; }
  std::string family() const override { return "intake_saturation"; }
  int chosen_shape_parameters() const override { return 1; }
  std::string explanation() const override {
    return "the feed section cannot fill the flights as speed rises, with a sharper knee: Q^-2 = q^-2 + Q_max^-2 "
           "(knee exponent 2 of Q^-m = q^-m + Q_max^-m; m = 1 is intake_saturation)";
  }
  std::vector<MechanismParameter> parameters() const override {
    return {{"inverse_capacity_s_per_kg", "s/kg", "1 / Q_max, Q_max the intake capacity of the feed section"}};
  }
  std::optional<double> fill_response() const override { return 1.0; }
  static double value(double q, double s) { return q / std::sqrt(1.0 + (s * q) * (s * q)); }
  Eigen::VectorXd initial_guess(const MeasuredData& d, const Eigen::VectorXd& base) const override {
    // First order in s: Q ~ q - s^2 q^3 / 2, so s^2 ~ 2 sum((q - Q) q^3) / sum(q^6).
    double num = 0, den = 0, qmax = 1e-6;
    for (Eigen::Index i = 0; i < base.size(); ++i) {
      const double q = base(i), q3 = q * q * q;
      num += (q - d.mass_flow_kg_s(i)) * q3;
      den += q3 * q3;
      qmax = std::max(qmax, q);
    }
    const double s2 = den > 0 ? 2 * num / den : 0.0;
    Eigen::VectorXd x(1);
    x(0) = std::sqrt(std::max(s2, 1e-6 / (qmax * qmax)));
    return x;
  }
  Eigen::VectorXd apply(const MeasuredData&, const Eigen::VectorXd& q, const Eigen::VectorXd& t) const override {
    Eigen::VectorXd out(q.size());
    for (Eigen::Index i = 0; i < q.size(); ++i) out(i) = value(q(i), t(0));
    return out;
  }
  std::string implausible(const std::vector<ParameterEstimate>& p) const override {
    return p.back().estimate > 0 ? std::string() : "1/Q_max is not positive: not a saturation";
  }
  std::string reading(const std::vector<ParameterEstimate>& p, const MeasuredData& d, const Eigen::VectorXd& q) const override {
    const auto& s = p.back();
    double at = 0;
    const double qa = mean_at_speed(d, q, s_.reference_speed_rpm, &at);
    std::string cap = "Q_max = " + fmt(1 / s.estimate) + " kg/s";
    if (s.ci_low > 0) cap += " (95 % CI " + fmt(1 / s.ci_high) + " to " + fmt(1 / s.ci_low) + " kg/s)";
    return "the feed section saturates at " + cap + " with the sharper knee (exponent 2); at " + fmt(at) +
           " r/min it takes " + fmt(100 * (1 - value(qa, s.estimate) / qa), 2) + " % off the baseline";
  }

 private:
  MechanismSettings s_;
};

/// Q = q (1 - k smax(Fr - Fr_c)^2): the centrifugal roll-off with a smooth onset (the loss starts with zero slope at
/// Fr_c and grows quadratically, the shape of the reduced model's own roll-off hook), the onset exponent p = 2 of the
/// family q (1 - k smax(Fr - Fr_c)^p) (p = 1: centrifugal_rolloff, a kink). The exponent is chosen from {1, 2}: the
/// choice counts as one parameter.
class CentrifugalRolloffShaped final : public Mechanism {
 public:
  explicit CentrifugalRolloffShaped(const MechanismSettings& s) : s_(s) {}
  std::string name() const override { return "centrifugal_rolloff_shaped"; }
  std::string family() const override { return "centrifugal_rolloff"; }
  int chosen_shape_parameters() const override { return 1; }
  std::string explanation() const override {
    return "above a critical Froude number the powder rides round with the screw, the loss starting smoothly: "
           "Q = q (1 - k (Fr - Fr_c)_+^2) (onset exponent 2; 1 is centrifugal_rolloff)";
  }
  std::vector<MechanismParameter> parameters() const override {
    return {{"rolloff_curvature", "1", "fractional loss of efficiency per squared Froude unit above Fr_c"},
            {"critical_froude", "1", "Froude number at which roll-off starts"}};
  }
  std::optional<double> fill_response() const override { return 0.0; }
  std::string not_applicable_reason(const MeasuredData& d, BaselineFreedom) const override {
    if (speed_level_count(d) < 4) return "needs at least 4 speed levels to place a critical speed";
    return {};
  }
  double factor(double rpm, double k, double fr_c) const {
    const double x = smooth_positive_part(froude_number_at(rpm, s_.flight_radius_m, s_.gravity_m_s2) - fr_c, kWidth);
    return 1.0 - k * x * x;
  }
  Eigen::VectorXd initial_guess(const MeasuredData& d, const Eigen::VectorXd& base) const override {
    // Profile over Fr_c on the data's Froude range, k by linear least squares.
    double fr_lo = 1e300, fr_hi = 0;
    for (Eigen::Index i = 0; i < d.speed_rpm.size(); ++i) {
      const double fr = froude_number_at(d.speed_rpm(i), s_.flight_radius_m, s_.gravity_m_s2);
      fr_lo = std::min(fr_lo, fr);
      fr_hi = std::max(fr_hi, fr);
    }
    Eigen::VectorXd best = Eigen::Vector2d(0.0, 0.5 * (fr_lo + fr_hi));
    double best_rss = 1e300;
    for (int j = 0; j <= 40; ++j) {
      const double fr_c = fr_lo + (fr_hi - fr_lo) * j / 40.0;
      Eigen::VectorXd g(d.speed_rpm.size());
      for (Eigen::Index i = 0; i < g.size(); ++i) g(i) = base(i) * (1.0 - factor(d.speed_rpm(i), 1.0, fr_c));
      const double gg = g.squaredNorm();
      if (!(gg > 0)) continue;
      const double k = g.dot(base - d.mass_flow_kg_s) / gg;
      const double rss = (base - k * g - d.mass_flow_kg_s).squaredNorm();
      if (rss < best_rss) {
        best_rss = rss;
        best = Eigen::Vector2d(k, fr_c);
      }
    }
    return best;
  }
  Eigen::VectorXd apply(const MeasuredData& rows, const Eigen::VectorXd& q, const Eigen::VectorXd& t) const override {
    Eigen::VectorXd out(q.size());
    for (Eigen::Index i = 0; i < q.size(); ++i) out(i) = q(i) * factor(rows.speed_rpm(i), t(0), t(1));
    return out;
  }
  std::string implausible(const std::vector<ParameterEstimate>& p) const override {
    if (!(p[p.size() - 2].estimate > 0)) return "the roll-off curvature is not positive: efficiency does not fall";
    if (!(p.back().estimate > 0)) return "the critical Froude number is not positive";
    return {};
  }
  std::string unidentified(const std::vector<ParameterEstimate>& p, const MeasuredData& d) const override {
    if (auto why = Mechanism::unidentified(p, d); !why.empty()) return why;
    const double n_c = critical_speed_rpm(p.back().estimate);
    if (!(n_c > d.speed_rpm.minCoeff() && n_c < d.speed_rpm.maxCoeff()))
      return "the critical speed " + fmt(n_c) + " r/min lies outside the measured range " + fmt(d.speed_rpm.minCoeff()) + "-" +
             fmt(d.speed_rpm.maxCoeff()) + " r/min";
    return {};
  }
  double critical_speed_rpm(double fr_c) const {
    return 60.0 / (2 * std::numbers::pi) * std::sqrt(std::max(0.0, fr_c) * s_.gravity_m_s2 / s_.flight_radius_m);
  }
  std::string reading(const std::vector<ParameterEstimate>& p, const MeasuredData& d, const Eigen::VectorXd&) const override {
    const auto& k = p[p.size() - 2];
    const auto& fr = p.back();
    const double n_max = d.speed_rpm.maxCoeff();
    return "volumetric efficiency starts to fall smoothly at Fr_c = " + pm(fr) + " (" + fmt(critical_speed_rpm(fr.estimate)) +
           " r/min at R = " + fmt(s_.flight_radius_m) + " m) as " + pm(k) + " (Fr - Fr_c)^2; at " + fmt(n_max) +
           " r/min the flow is " + fmt(100 * (1 - factor(n_max, k.estimate, fr.estimate)), 2) + " % below the baseline";
  }

 private:
  static constexpr double kWidth = 0.02;  ///< smoothing width of the hinge in Froude units (as centrifugal_rolloff)
  MechanismSettings s_;
};

/// Q = q (1 + c (x - x_mean)) for a covariate x: bulk density drift (hopper head or time), moisture cohesion.
class LinearCovariateScaling final : public Mechanism {
 public:
  LinearCovariateScaling(std::string name, std::string explanation, std::vector<std::string> columns, std::string unit,
                         const MeasuredData& full)
      : name_(std::move(name)), explanation_(std::move(explanation)), unit_(std::move(unit)) {
    for (const auto& c : columns)
      if (const auto* col = full.covariate(c)) {
        column_ = c;
        centre_ = column_vector(*col).mean();
        break;
      }
    candidates_ = std::move(columns);
  }
  std::string name() const override { return name_; }
  std::string explanation() const override { return explanation_; }
  std::vector<MechanismParameter> parameters() const override {
    const std::string col = column_.empty() ? candidates_.front() : column_;
    return {{"coefficient_per_" + col, "1/" + unit_for(col), "fractional change of flow per unit of " + col}};
  }
  std::string not_applicable_reason(const MeasuredData& d, BaselineFreedom) const override {
    if (column_.empty()) {
      std::string names;
      for (const auto& c : candidates_) names += (names.empty() ? "" : " or ") + c;
      return "needs a " + names + " column, which the data lacks (add the column to test this mechanism)";
    }
    const auto x = column_vector(*d.covariate(column_));
    if (!(x.maxCoeff() > x.minCoeff())) return "column " + column_ + " is constant";
    return {};
  }
  Eigen::VectorXd initial_guess(const MeasuredData& d, const Eigen::VectorXd& base) const override {
    const Eigen::VectorXd g = (base.array() * (column_vector(*d.covariate(column_)).array() - centre_)).matrix();
    const double gg = g.squaredNorm();
    return Eigen::VectorXd::Constant(1, gg > 0 ? g.dot(d.mass_flow_kg_s - base) / gg : 0.0);
  }
  Eigen::VectorXd apply(const MeasuredData& rows, const Eigen::VectorXd& q, const Eigen::VectorXd& t) const override {
    const Eigen::ArrayXd x = column_vector(*rows.covariate(column_)).array();
    return (q.array() * (1.0 + t(0) * (x - centre_))).matrix();
  }
  std::string reading(const std::vector<ParameterEstimate>& p, const MeasuredData& d, const Eigen::VectorXd&) const override {
    const auto x = column_vector(*d.covariate(column_));
    const auto& c = p.back();
    return "the flow changes by " + fmt(100 * c.estimate) + " ± " + fmt(50 * (c.ci_high - c.ci_low), 2) + " % per " +
           unit_for(column_) + " of " + column_ + " (" + fmt(100 * c.estimate * (x.maxCoeff() - x.minCoeff()), 2) +
           " % over the measured range " + fmt(x.minCoeff()) + " to " + fmt(x.maxCoeff()) + " " + unit_for(column_) + ")";
  }

 private:
  static std::string unit_for(const std::string& col) {
    if (col == hopper_level_column) return "m";
    if (col == time_column) return "s";
    if (col == moisture_column) return "percent";
    return "unit";
  }
  std::string name_, explanation_, unit_, column_;
  std::vector<std::string> candidates_;
  double centre_ = 0;
};

}  // namespace

std::vector<std::string> standard_mechanism_names() {
  return {"none", "clearance_backflow", "intake_saturation", "centrifugal_rolloff", "bulk_density_drift", "moisture_cohesion"};
}

std::vector<std::unique_ptr<Mechanism>> standard_mechanisms(const MeasuredData& data, const MechanismSettings& settings) {
  std::vector<std::unique_ptr<Mechanism>> m;
  m.push_back(std::make_unique<NoMechanism>());
  m.push_back(std::make_unique<ClearanceBackflow>(settings));
  m.push_back(std::make_unique<IntakeSaturation>(settings));
  m.push_back(std::make_unique<CentrifugalRolloff>(settings));
  m.push_back(std::make_unique<IntakeSaturationShaped>(settings));
  m.push_back(std::make_unique<CentrifugalRolloffShaped>(settings));
  m.push_back(std::make_unique<LinearCovariateScaling>(
      "bulk_density_drift",
      "bulk density varies with the hopper head (consolidation under the head) or drifts with time (aeration, "
      "segregation), and the flow scales with it: Q = q (1 + b (h - h_mean))",
      std::vector<std::string>{std::string(hopper_level_column), std::string(time_column)}, "m", data));
  m.push_back(std::make_unique<LinearCovariateScaling>(
      "moisture_cohesion",
      "moisture raises cohesion (liquid bridges), lowering bulk density and fill: Q = q (1 + c (w - w_mean))",
      std::vector<std::string>{std::string(moisture_column)}, "percent", data));
  return m;
}

}  // namespace auger::calib

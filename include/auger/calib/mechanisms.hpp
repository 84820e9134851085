#pragma once
// Library of named physical mechanisms that can explain why measured screw-conveyor throughput departs from a
// simulation. Each is an extension of the (freedom-adjusted) baseline prediction q with one or two parameters:
//   none                 Q = q
//   clearance_backflow   Q = q - L                                 (constant leak through the flight-tube clearance)
//   intake_saturation    Q = q / (1 + s q), s = 1/Q_max            (feed section cannot fill the flights)
//   centrifugal_rolloff  Q = q (1 - k smax(Fr - Fr_c)), Fr = w^2 R/g (powder rides with the screw above Fr_c)
//   bulk_density_drift   Q = q (1 + b (h - h_mean)) or (1 + b (t - t_mean))   (needs hopper_level_m or time_s)
//   moisture_cohesion    Q = q (1 + c (w - w_mean))                (needs moisture_percent)
// and two shaped members of the speed families (reported under the family's name, docs/discrepancy.md "Families"),
// each with its shape exponent chosen from {1, 2} (the choice counts as one parameter in AICc):
//   intake_saturation_shaped   Q^-2 = q^-2 + Q_max^-2           (family Q^-m = q^-m + Q_max^-m; m = 1 the nested form)
//   centrifugal_rolloff_shaped Q = q (1 - k smax(Fr - Fr_c)^2)   (family exponent p; p = 1 the nested kink)
// Physics: Roberts, Powder Technol. 104 (1999) 56-67 (volumetric efficiency eta = tan(lambda)/(tan(lambda)+tan(alpha)),
// falling as the bulk rotates with the screw); Owen & Cleary, Powder Technol. 193 (2009) 274-288 (throughput vs speed
// and clearance). See docs/discrepancy.md.
#include <Eigen/Dense>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auger/calib/discrepancy_data.hpp"

namespace auger::calib {

/// The calibration freedom the user allows the baseline: q = a * baseline + b with a and/or b fitted.
enum class BaselineFreedom { none, scale, offset, scale_and_offset };
/// "none", "scale", "offset", "scale+offset"; InputError otherwise.
BaselineFreedom parse_baseline_freedom(const std::string& text);
std::string to_string(BaselineFreedom freedom);
/// Number of fitted baseline parameters (0, 1 or 2).
int freedom_parameter_count(BaselineFreedom freedom);

struct MechanismParameter {
  std::string name;   ///< e.g. "leak_kg_s"
  std::string unit;   ///< e.g. "kg/s"
  std::string meaning;
};

/// A fitted parameter with its 95 % confidence interval (t quantile, n - k df).
struct ParameterEstimate {
  std::string name, unit;
  double estimate = 0, std_error = 0, ci_low = 0, ci_high = 0;
};

/// Settings the mechanisms need beyond the data.
struct MechanismSettings {
  double flight_radius_m = 0.06;       ///< R in Fr = w^2 R / g (the study's 0.12 m flight)
  double gravity_m_s2 = 9.80665;
  double reference_speed_rpm = 100.0;  ///< speed at which readings quote percentages
};

class Mechanism {
 public:
  virtual ~Mechanism() = default;
  virtual std::string name() const = 0;
  /// The family the mechanism belongs to: its own name, or for a shaped member the nested member's name. Members of a
  /// family count once in the verdict and are reported under the family's name.
  virtual std::string family() const { return name(); }
  /// Shape parameters chosen from a discrete set rather than fitted (0 for a family's nested member, 1 for a shaped
  /// member whose exponent was chosen from {1, 2}); counted in k for AICc and the F test. A shaped member explains only
  /// when the likelihood-ratio interval of its exponent excludes the nested value (docs/discrepancy.md "Families").
  virtual int chosen_shape_parameters() const { return 0; }
  /// Predicted response of the auxiliary columns `fill` and `torque_Nm` to the mechanism: the slope of the relative
  /// column (value / its mean) against the mechanism's flow ratio Q/q over the rows. 1 when the flights carry less
  /// powder in proportion to the lost flow (intake saturation: under-filled flights), 0 when the flights stay as full
  /// as the baseline's (roll-off, clearance leak); nullopt when the mechanism predicts nothing about them.
  virtual std::optional<double> fill_response() const { return std::nullopt; }
  /// One line of physics, for reports.
  virtual std::string explanation() const = 0;
  virtual std::vector<MechanismParameter> parameters() const = 0;
  /// Empty when the mechanism can be fitted to this data with this freedom; otherwise why not.
  virtual std::string not_applicable_reason(const MeasuredData& data, BaselineFreedom freedom) const;
  /// Start values from the measurements and the (unadjusted) baseline of `data`.
  virtual Eigen::VectorXd initial_guess(const MeasuredData& data, const Eigen::VectorXd& baseline) const = 0;
  /// Extended prediction for every row of `rows` from the adjusted baseline q (same length).
  virtual Eigen::VectorXd apply(const MeasuredData& rows, const Eigen::VectorXd& q, const Eigen::VectorXd& theta) const = 0;
  /// Empty when the fitted parameters are physically meaningful (e.g. a leak must be positive: a negative one is an
  /// excess flow, not a back-flow); otherwise why not. A mechanism with implausible parameters is never chosen.
  virtual std::string implausible(const std::vector<ParameterEstimate>& estimates) const;
  /// Empty when the mechanism's parameters are identified inside the data: every mechanism parameter's 95 % interval
  /// excludes zero (and, for a roll-off, the critical speed lies inside the measured speed range); otherwise why not.
  /// An unidentified mechanism never gets the verdict `explained`.
  virtual std::string unidentified(const std::vector<ParameterEstimate>& estimates, const MeasuredData& data) const;
  /// The physical reading of fitted parameters, in words with numbers (e.g. "the fitted leak is 0.031 ± 0.004 kg/s,
  /// 3.9 % of the flow at 100 r/min"). `data` is the full data set, `q` its adjusted baseline.
  virtual std::string reading(const std::vector<ParameterEstimate>& estimates, const MeasuredData& data,
                              const Eigen::VectorXd& q) const = 0;
};

/// The standard library of mechanisms for this data set (covariate centres are taken from `data`), `none` first.
std::vector<std::unique_ptr<Mechanism>> standard_mechanisms(const MeasuredData& data, const MechanismSettings& settings = {});
/// The names of the standard library, `none` first.
std::vector<std::string> standard_mechanism_names();

/// Froude number w^2 R / g at speed n (r/min).
double froude_number_at(double speed_rpm, double radius_m, double gravity_m_s2 = 9.80665);
/// Smooth max(0, x): 0.5 (x + sqrt(x^2 + w^2)); tends to 0 as x -> -inf and to x as x -> +inf, w/2 at x = 0.
double smooth_positive_part(double x, double width);

}  // namespace auger::calib

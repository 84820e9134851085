#include "auger/reduced/compartment_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "auger/core/error.hpp"
#include "auger/core/units.hpp"

namespace auger::reduced {
namespace {

void require(bool ok, const std::string& name, double value, const std::string& range) {
  if (!ok) {
    throw InputError("reduced model parameters: " + name, name + " = " + format_value(value) + " is not " + range,
                     "set " + name + " " + range);
  }
}

// Placeholder used when no Jacobian entries are wanted.
struct NoEntries {
  void operator()(Eigen::Index, Eigen::Index, double) const {}
};

}  // namespace

double ScrewGeometry::flight_area_m2() const {
  return units::pi / 4.0 * (flight_diameter_m * flight_diameter_m - shaft_diameter_m * shaft_diameter_m);
}
double ScrewGeometry::clearance_area_m2() const {
  return units::pi / 4.0 * (tube_diameter_m * tube_diameter_m - flight_diameter_m * flight_diameter_m);
}

void validate(const ReducedModelParameters& p) {
  const ScrewGeometry& g = p.geometry;
  require(g.pitch_m > 0, "geometry.pitch_m", g.pitch_m, "> 0");
  require(g.shaft_diameter_m >= 0, "geometry.shaft_diameter_m", g.shaft_diameter_m, ">= 0");
  require(g.flight_diameter_m > g.shaft_diameter_m, "geometry.flight_diameter_m", g.flight_diameter_m,
          "> shaft_diameter_m (" + format_value(g.shaft_diameter_m) + ")");
  require(g.tube_diameter_m >= g.flight_diameter_m, "geometry.tube_diameter_m", g.tube_diameter_m,
          ">= flight_diameter_m (" + format_value(g.flight_diameter_m) + ")");
  require(g.feed_length_m > 0, "geometry.feed_length_m", g.feed_length_m, "> 0");
  require(g.screw_length_m >= g.feed_length_m, "geometry.screw_length_m", g.screw_length_m,
          ">= feed_length_m (" + format_value(g.feed_length_m) + ")");
  require(p.bulk_density_kg_m3 > 0, "bulk_density_kg_m3", p.bulk_density_kg_m3, "> 0");
  require(p.cells_per_pitch >= 1 && p.cells_per_pitch <= 64, "cells_per_pitch", p.cells_per_pitch, "in 1..64");
  require(p.volumetric_efficiency > 0 && p.volumetric_efficiency <= 1.5, "volumetric_efficiency",
          p.volumetric_efficiency, "in (0, 1.5]");
  require(p.fill_efficiency_slope > -2 && p.fill_efficiency_slope < 1, "fill_efficiency_slope",
          p.fill_efficiency_slope, "in (-2, 1)");
  require(p.max_fill > 0 && p.max_fill <= 2.0, "max_fill", p.max_fill, "in (0, 2]");
  require(p.intake_speed_exponent >= 0 && p.intake_speed_exponent <= 2.0, "intake_speed_exponent",
          p.intake_speed_exponent, "in [0, 2]");
  require(p.intake_time_constant_s > 0, "intake_time_constant_s", p.intake_time_constant_s, "> 0");
  require(p.backflow_coefficient >= 0, "backflow_coefficient", p.backflow_coefficient, ">= 0");
  require(std::isfinite(p.efficiency_speed_slope), "efficiency_speed_slope", p.efficiency_speed_slope, "finite");
  require(p.reference_speed_rpm > 0, "reference_speed_rpm", p.reference_speed_rpm, "> 0");
  if (p.clearance_leak.enabled) {
    require(p.clearance_leak.leak_mass_flow_kg_s >= 0, "clearance_leak.leak_mass_flow_kg_s",
            p.clearance_leak.leak_mass_flow_kg_s, ">= 0");
    require(p.clearance_leak.half_fill > 0, "clearance_leak.half_fill", p.clearance_leak.half_fill, "> 0");
  }
  if (p.intake_saturation.enabled) {
    require(p.intake_saturation.max_intake_mass_flow_kg_s > 0, "intake_saturation.max_intake_mass_flow_kg_s",
            p.intake_saturation.max_intake_mass_flow_kg_s, "> 0");
  }
  if (p.centrifugal_roll_off.enabled) {
    require(p.centrifugal_roll_off.critical_froude > 0, "centrifugal_roll_off.critical_froude",
            p.centrifugal_roll_off.critical_froude, "> 0");
    require(p.centrifugal_roll_off.strength >= 0, "centrifugal_roll_off.strength", p.centrifugal_roll_off.strength,
            ">= 0");
  }
  if (p.bulk_density_drift.enabled) {
    require(p.bulk_density_drift.aeration_coefficient > -1, "bulk_density_drift.aeration_coefficient",
            p.bulk_density_drift.aeration_coefficient, "> -1");
  }
}

double full_fill_capacity_kg_s(const ReducedModelParameters& p, double speed_rpm) {
  return p.bulk_density_kg_m3 * p.geometry.flight_area_m2() * p.geometry.pitch_m * units::rpm_to_rev_s(speed_rpm);
}

double froude_number(const ScrewGeometry& g, double speed_rpm) {
  const double omega = units::rpm_to_rad_s(speed_rpm);
  return omega * omega * g.flight_radius_m() / units::standard_gravity_m_s2;
}

double roberts_volumetric_efficiency(double pitch_m, double radius_m, double bulk_velocity_angle_rad) {
  // Roberts, Powder Technol. 104 (1999) 56-67: tan(alpha) = p / (2 pi r), eta = tan(lambda) / (tan(lambda) + tan(alpha)).
  if (!(pitch_m > 0) || !(radius_m > 0) || !(bulk_velocity_angle_rad > 0 && bulk_velocity_angle_rad < units::pi / 2)) {
    throw InputError("roberts_volumetric_efficiency",
                     "pitch " + format_value(pitch_m) + " m, radius " + format_value(radius_m) + " m, angle " +
                         format_value(bulk_velocity_angle_rad) + " rad",
                     "use pitch > 0, radius > 0 and 0 < lambda < pi/2");
  }
  const double tan_alpha = pitch_m / (2.0 * units::pi * radius_m);
  const double tan_lambda = std::tan(bulk_velocity_angle_rad);
  return tan_lambda / (tan_lambda + tan_alpha);
}

SpeedSchedule SpeedSchedule::constant(double speed_rpm) {
  SpeedSchedule s;
  s.start_times_s = {0.0};
  s.speeds_rpm = {speed_rpm};
  return s;
}

double SpeedSchedule::speed_rpm_at(double t_s) const {
  // Last segment whose start time is <= t (segments are right-open; before the first start, the first speed).
  auto it = std::upper_bound(start_times_s.begin(), start_times_s.end(), t_s);
  const std::size_t index = it == start_times_s.begin() ? 0 : static_cast<std::size_t>(it - start_times_s.begin()) - 1;
  return speeds_rpm[index];
}

void SpeedSchedule::validate() const {
  if (start_times_s.empty() || start_times_s.size() != speeds_rpm.size()) {
    throw InputError("speed schedule",
                     std::to_string(start_times_s.size()) + " start times for " + std::to_string(speeds_rpm.size()) +
                         " speeds",
                     "give one start time per speed, at least one");
  }
  for (std::size_t i = 0; i < speeds_rpm.size(); ++i) {
    if (!(speeds_rpm[i] >= 0) || !std::isfinite(speeds_rpm[i])) {
      throw InputError("speed schedule: segment " + std::to_string(i), "speed " + format_value(speeds_rpm[i]) + " r/min",
                       "use finite speeds >= 0");
    }
    if (i > 0 && !(start_times_s[i] > start_times_s[i - 1])) {
      throw InputError("speed schedule: segment " + std::to_string(i),
                       "start time " + format_value(start_times_s[i]) + " s is not after " +
                           format_value(start_times_s[i - 1]) + " s",
                       "list segments in increasing time order");
    }
  }
}

CompartmentModel::CompartmentModel(const ReducedModelParameters& parameters, SpeedSchedule schedule)
    : parameters_(parameters), schedule_(std::move(schedule)) {
  validate(parameters_);
  schedule_.validate();
  const ScrewGeometry& g = parameters_.geometry;
  cell_length_m_ = g.pitch_m / parameters_.cells_per_pitch;
  cell_count_ = std::max<Eigen::Index>(1, std::lround(g.screw_length_m / cell_length_m_));
  feed_cell_count_ = std::clamp<Eigen::Index>(std::lround(g.feed_length_m / cell_length_m_), 1, cell_count_);
}

void CompartmentModel::set_schedule(SpeedSchedule schedule) {
  schedule.validate();
  schedule_ = std::move(schedule);
}

JacobianBandwidth CompartmentModel::bandwidth() const {
  // Cells couple to their neighbours; the inserted-mass row couples to every feed cell.
  return {1, std::max<Eigen::Index>(1, feed_cell_count_)};
}

Eigen::VectorXd CompartmentModel::empty_state() const { return Eigen::VectorXd::Zero(size()); }

double CompartmentModel::cell_capacity_kg(double speed_rpm) const {
  double density = parameters_.bulk_density_kg_m3;
  if (parameters_.bulk_density_drift.enabled) {
    density /= 1.0 + parameters_.bulk_density_drift.aeration_coefficient * froude_number(parameters_.geometry, speed_rpm);
  }
  return density * parameters_.geometry.flight_area_m2() * cell_length_m_;
}

double CompartmentModel::volumetric_efficiency(double fill, double speed_rpm) const {
  const Rates r = rates_at(speed_rpm);
  const double base = r.rev_per_s > 0 ? r.forward_rate_per_s / (r.rev_per_s * parameters_.cells_per_pitch) : 0.0;
  return base * (1.0 - parameters_.fill_efficiency_slope * fill);
}

CompartmentModel::Rates CompartmentModel::rates_at(double speed_rpm) const {
  Rates r{};
  r.speed_rpm = speed_rpm;
  r.rev_per_s = units::rpm_to_rev_s(speed_rpm);
  r.froude = froude_number(parameters_.geometry, speed_rpm);
  r.cell_capacity_kg = cell_capacity_kg(speed_rpm);
  r.fill_target_kg = parameters_.max_fill * r.cell_capacity_kg;
  double roll_off = 1.0;
  const CentrifugalRollOffOption& c = parameters_.centrifugal_roll_off;
  if (c.enabled && r.froude > c.critical_froude) {
    const double excess = r.froude - c.critical_froude;
    roll_off = 1.0 / (1.0 + c.strength * excess * excess);
  }
  const double passages_per_s = r.rev_per_s * parameters_.cells_per_pitch;  // n k: cell lengths advanced per second
  r.base_efficiency = parameters_.volumetric_efficiency +
                      parameters_.efficiency_speed_slope * (speed_rpm / parameters_.reference_speed_rpm - 1.0);
  if (!(r.base_efficiency > 0)) {
    throw InputError("reduced model at " + format_value(speed_rpm) + " r/min",
                     "volumetric efficiency eta0 + s_eta (n/n_ref - 1) = " + format_value(r.base_efficiency) +
                         " is not positive (eta0 " + format_value(parameters_.volumetric_efficiency) + ", s_eta " +
                         format_value(parameters_.efficiency_speed_slope) + ")",
                     "use speeds inside the calibrated range or a smaller efficiency_speed_slope");
  }
  r.forward_rate_per_s = r.base_efficiency * roll_off * passages_per_s;
  r.backflow_rate_per_s = parameters_.backflow_coefficient * passages_per_s;
  // A speed-driven intake (beta > 0) stops with the screw: tau_in(0) is infinite.
  if (parameters_.intake_speed_exponent == 0.0)
    r.intake_time_constant_s = parameters_.intake_time_constant_s;
  else if (speed_rpm <= 0.0)
    r.intake_time_constant_s = std::numeric_limits<double>::infinity();
  else
    r.intake_time_constant_s = parameters_.intake_time_constant_s *
                               std::pow(parameters_.reference_speed_rpm / speed_rpm, parameters_.intake_speed_exponent);
  return r;
}

double CompartmentModel::forward_flux(const Rates& r, double m, double* derivative) const {
  // F = eta0 R n k m (1 - c_phi m / M_cell)
  const double c = parameters_.fill_efficiency_slope / r.cell_capacity_kg;
  *derivative = r.forward_rate_per_s * (1.0 - 2.0 * c * m);
  return r.forward_rate_per_s * m * (1.0 - c * m);
}

double CompartmentModel::backflow_flux(const Rates& r, double m_downstream, double* derivative) const {
  double flux = r.backflow_rate_per_s * m_downstream;
  *derivative = r.backflow_rate_per_s;
  const ClearanceLeakOption& leak = parameters_.clearance_leak;
  if (leak.enabled && m_downstream > 0) {
    // leak = q_L phi / (phi + phi_h): constant for a well-filled cell, vanishing for an empty one.
    const double fill = m_downstream / r.cell_capacity_kg;
    const double denominator = fill + leak.half_fill;
    flux += leak.leak_mass_flow_kg_s * fill / denominator;
    *derivative += leak.leak_mass_flow_kg_s * leak.half_fill / (denominator * denominator) / r.cell_capacity_kg;
  }
  return flux;
}

double CompartmentModel::intake_flux(const Rates& r, double m, double* derivative) const {
  const double linear = (r.fill_target_kg - m) / r.intake_time_constant_s;
  const IntakeSaturationOption& s = parameters_.intake_saturation;
  if (!s.enabled) {
    *derivative = -1.0 / r.intake_time_constant_s;
    return linear;
  }
  // q = q_lin / (1 + |q_lin| / q_max): linear for small q, bounded by q_max (per feed cell).
  const double q_max = s.max_intake_mass_flow_kg_s / static_cast<double>(feed_cell_count_);
  const double denominator = 1.0 + std::abs(linear) / q_max;
  *derivative = -1.0 / r.intake_time_constant_s / (denominator * denominator);
  return linear / denominator;
}

template <class AddEntry>
void CompartmentModel::evaluate(const Rates& r, const ConstVectorRef& m, double* dm, double* inserted_rate,
                                double* discharged_rate, AddEntry* add) const {
  // State indices: cell i (0-based) is 1 + i; inserted 0; discharged N + 1.
  const Eigen::Index n = cell_count_;
  for (Eigen::Index i = 0; i < n; ++i) dm[i] = 0.0;
  double intake_total = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    double dforward = 0.0;
    const double forward = forward_flux(r, m[i], &dforward);
    dm[i] -= forward;
    if (add) (*add)(1 + i, 1 + i, -dforward);
    if (i + 1 < n) {
      dm[i + 1] += forward;
      if (add) (*add)(2 + i, 1 + i, dforward);
      double dback = 0.0;
      const double back = backflow_flux(r, m[i + 1], &dback);  // from cell i+1 to cell i
      dm[i] += back;
      dm[i + 1] -= back;
      if (add) {
        (*add)(1 + i, 2 + i, dback);
        (*add)(2 + i, 2 + i, -dback);
      }
    } else {
      *discharged_rate = forward;
      if (add) (*add)(n + 1, n, dforward);
    }
    if (i < feed_cell_count_) {
      double dintake = 0.0;
      const double intake = intake_flux(r, m[i], &dintake);
      dm[i] += intake;
      intake_total += intake;
      if (add) {
        (*add)(1 + i, 1 + i, dintake);
        (*add)(0, 1 + i, dintake);
      }
    }
  }
  *inserted_rate = intake_total;
}

void CompartmentModel::rhs(double t, const ConstVectorRef& y, VectorRef ydot) const {
  const Rates r = rates_at(schedule_.speed_rpm_at(t));
  const Eigen::Index n = cell_count_;
  double inserted = 0.0, discharged = 0.0;
  evaluate<NoEntries>(r, y.segment(1, n), ydot.data() + 1, &inserted, &discharged, nullptr);
  ydot[0] = inserted;
  ydot[n + 1] = discharged;
}

void CompartmentModel::jacobian(double t, const ConstVectorRef& y, JacobianSink& jacobian) const {
  const Rates r = rates_at(schedule_.speed_rpm_at(t));
  const Eigen::Index n = cell_count_;
  Eigen::VectorXd scratch(n);
  double inserted = 0.0, discharged = 0.0;
  auto add = [&jacobian](Eigen::Index row, Eigen::Index col, double value) { jacobian.add(row, col, value); };
  evaluate(r, y.segment(1, n), scratch.data(), &inserted, &discharged, &add);
}

void CompartmentModel::cell_rhs(const Rates& r, const ConstVectorRef& holdup, VectorRef holdup_rate) const {
  double inserted = 0.0, discharged = 0.0;
  evaluate<NoEntries>(r, holdup, holdup_rate.data(), &inserted, &discharged, nullptr);
}

void CompartmentModel::cell_jacobian(const Rates& r, const ConstVectorRef& holdup, Eigen::MatrixXd& jacobian_cells) const {
  const Eigen::Index n = cell_count_;
  jacobian_cells.setZero(n, n);
  Eigen::VectorXd scratch(n);
  double inserted = 0.0, discharged = 0.0;
  auto add = [&jacobian_cells, n](Eigen::Index row, Eigen::Index col, double value) {
    if (row >= 1 && row <= n) jacobian_cells(row - 1, col - 1) += value;
  };
  evaluate(r, holdup, scratch.data(), &inserted, &discharged, &add);
}

void CompartmentModel::parameter_derivative(double t, const ConstVectorRef& y, Eigen::Index j, VectorRef dfdp) const {
  if (j < 0 || j >= parameter_count()) {
    throw ModelError("CompartmentModel::parameter_derivative: parameter index " + std::to_string(j) + " of " +
                     std::to_string(parameter_count()) + "; call set_sensitivity_parameters first");
  }
  const Rates r = rates_at(schedule_.speed_rpm_at(t));
  const Eigen::Index n = cell_count_;
  dfdp.setZero();
  double derivative = 0.0;
  switch (sensitivity_parameters_[static_cast<std::size_t>(j)]) {
    case SensitivityParameter::volumetric_efficiency:
      // F is proportional to eta0(n) = eta0 + s_eta (n/n_ref - 1): dF/deta0 = F / eta0(n).
      for (Eigen::Index i = 0; i < n; ++i) {
        const double d = forward_flux(r, y[1 + i], &derivative) / r.base_efficiency;
        dfdp[1 + i] -= d;
        dfdp[2 + i] += d;  // next cell, or the discharged mass for i = N - 1
      }
      break;
    case SensitivityParameter::backflow_coefficient:
      // B_i = kappa_b n k m_{i+1} (+ leak, independent of kappa_b).
      for (Eigen::Index i = 0; i + 1 < n; ++i) {
        const double d = r.rev_per_s * parameters_.cells_per_pitch * y[2 + i];
        dfdp[1 + i] += d;
        dfdp[2 + i] -= d;
      }
      break;
    case SensitivityParameter::max_fill:
    case SensitivityParameter::intake_time_constant_s:
      // q = g(q_lin), q_lin = (phi_max M_cell - m) / tau, dq/dm = -g'/tau; so dq/dphi_max = -(dq/dm) M_cell and
      // dq/dtau = (dq/dm) q_lin; with tau(n) = tau f(n), dq/dtau = (dq/dm) (phi_max M_cell - m) / tau.
      for (Eigen::Index i = 0; i < feed_cell_count_; ++i) {
        intake_flux(r, y[1 + i], &derivative);
        const double d = sensitivity_parameters_[static_cast<std::size_t>(j)] == SensitivityParameter::max_fill
                             ? -derivative * r.cell_capacity_kg
                             : derivative * (r.fill_target_kg - y[1 + i]) / parameters_.intake_time_constant_s;
        dfdp[1 + i] += d;
        dfdp[0] += d;
      }
      break;
  }
}

Eigen::VectorXd CompartmentModel::outflow_gradient(double t, const ConstVectorRef& y, const Eigen::MatrixXd& s) const {
  const Rates r = rates_at(schedule_.speed_rpm_at(t));
  double slope = 0.0;
  forward_flux(r, y[cell_count_], &slope);
  Eigen::VectorXd gradient(parameter_count()), dfdp(size());
  for (Eigen::Index j = 0; j < parameter_count(); ++j) {
    parameter_derivative(t, y, j, dfdp);
    // The discharged-mass row of df/dp is exactly dF_N/dp_j.
    gradient[j] = slope * s(cell_count_, j) + dfdp[cell_count_ + 1];
  }
  return gradient;
}

double CompartmentModel::outflow_kg_s(double t, const ConstVectorRef& y) const {
  const Rates r = rates_at(schedule_.speed_rpm_at(t));
  double derivative = 0.0;
  return forward_flux(r, y[cell_count_], &derivative);
}

double CompartmentModel::intake_kg_s(double t, const ConstVectorRef& y) const {
  const Rates r = rates_at(schedule_.speed_rpm_at(t));
  double total = 0.0, derivative = 0.0;
  for (Eigen::Index i = 0; i < feed_cell_count_; ++i) total += intake_flux(r, y[1 + i], &derivative);
  return total;
}

double CompartmentModel::holdup_kg(const ConstVectorRef& y) const { return y.segment(1, cell_count_).sum(); }

double CompartmentModel::mass_balance_defect_kg(const ConstVectorRef& y) const {
  return y[0] - holdup_kg(y) - y[cell_count_ + 1];
}

double CompartmentModel::steady_state_indicator(double t, const ConstVectorRef& y, double relative_rate) const {
  Eigen::VectorXd ydot(size());
  rhs(t, y, ydot);
  return relative_rate * outflow_kg_s(t, y) - ydot.segment(1, cell_count_).cwiseAbs().sum();
}

}  // namespace auger::reduced

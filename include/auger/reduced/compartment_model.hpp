#pragma once
// Reduced screw-throughput model: a chain of well-mixed cells along the screw (upwind finite-volume form of the
// 1-D axial transport equation), fed from the hopper in the feed section, discharging at the end.
//
// State layout (size cell_count() + 2), all in kg:
//   y[0]                 inserted mass: cumulative net intake from the hopper
//   y[1 .. N]            holdup of cell 1 (closed, hopper end) .. cell N (discharge end)
//   y[N + 1]             discharged mass
// so inserted = sum(holdup) + discharged holds exactly (linear invariant, preserved by BDF to round-off).
//
// Fluxes (n = speed in rev/s, k = cells per pitch, M_cell = rho_b A dx the cell's full-fill mass):
//   forward   F_i = eta(phi_i, n) * n * k * m_i, eta = eta0 (1 - c_phi phi) R(Fr)   [bulk moves p*eta per rev]
//   back-flow B_i (cell i+1 -> i) = kappa_b * n * k * m_{i+1}  (+ constant clearance leak, option)
//   intake    q_i = (phi_max M_cell - m_i) / tau_in(n) in feed cells (negative: spill back to the hopper),
//             tau_in(n) = tau_in (n_ref / n)^beta
// Volumetric efficiency after Roberts, Powder Technol. 104 (1999) 56-67: eta = tan(lambda)/(tan(lambda)+tan(alpha)).
#include <string>
#include <vector>

#include "auger/reduced/ode.hpp"

namespace auger::reduced {

/// Conveyor geometry. Defaults: the reference study's conveyor (pitch 0.1 m, shaft 0.035 m, flight OD 0.12 m,
/// tube ID 0.13 m, feed section 0.5 m). The study does not give the total screw length: 1.0 m is an assumption.
struct ScrewGeometry {
  double pitch_m = 0.1;
  double shaft_diameter_m = 0.035;
  double flight_diameter_m = 0.12;
  double tube_diameter_m = 0.13;
  double feed_length_m = 0.5;   ///< length of the feed (intake) section under the hopper
  double screw_length_m = 1.0;  ///< feed section + conveying section (assumed, not in the study)

  /// Flight annulus pi/4 (D_f^2 - d_s^2), m^2 (0.010348 m^2 for the study's screw).
  double flight_area_m2() const;
  /// Clearance annulus pi/4 (D_t^2 - D_f^2), m^2.
  double clearance_area_m2() const;
  double flight_radius_m() const { return 0.5 * flight_diameter_m; }
};

/// Named extensions for the discrepancy analysis; each is off by default and has few parameters.
struct ClearanceLeakOption {  ///< speed-independent leak back through the flight-tube clearance
  bool enabled = false;
  double leak_mass_flow_kg_s = 0.0;  ///< leak from cell i+1 back to cell i when cell i+1 is well filled, kg/s
  double half_fill = 0.05;           ///< fill at which the leak is half of leak_mass_flow_kg_s (leak = q phi/(phi+phi_h))
};
struct IntakeSaturationOption {  ///< hopper discharge limit: q -> q / (1 + |q| / q_max_cell)
  bool enabled = false;
  double max_intake_mass_flow_kg_s = 1.0;  ///< total over the feed section, shared equally by the feed cells
};
struct CentrifugalRollOffOption {  ///< eta *= 1 / (1 + c (Fr - Fr_c)^2) for Fr > Fr_c, Fr = omega^2 R / g
  bool enabled = false;
  double critical_froude = 1.0;
  double strength = 1.0;  ///< c, dimensionless
};
struct BulkDensityDriftOption {  ///< aeration at speed: rho_b,eff = rho_b / (1 + c_a Fr)
  bool enabled = false;
  double aeration_coefficient = 0.0;  ///< c_a, dimensionless
};

/// Physical parameters of the reduced model, SI. Defaults are illustrative, hand-set so that 100 r/min gives
/// about 0.805 kg/s (the study's measured flow); calibrate them with auger::calib.
struct ReducedModelParameters {
  ScrewGeometry geometry;
  double bulk_density_kg_m3 = 500.13;  ///< loose bulk density of the powder (study: 500.13 kg/m^3)
  int cells_per_pitch = 1;             ///< k: finite-volume cells per pitch (dx = p / k)
  double volumetric_efficiency = 0.933;  ///< eta0: axial bulk advance per revolution / pitch at low fill (Roberts)
  double fill_efficiency_slope = 0.0;    ///< c_phi: eta falls linearly with fill, eta = eta0 (1 - c_phi phi)
  double max_fill = 1.0;                 ///< phi_max: fill the feed cells tend to, fraction of the flight volume
  double intake_time_constant_s = 0.05;  ///< tau_in: time for a feed cell to fill from the hopper (at n_ref)
  /// beta: tau_in(n) = tau_in (n_ref / n)^beta. 0: a filling time in seconds whatever the speed; 1: a fixed number
  /// of revolutions (the flights sweep the powder under the hopper into the pitch). In [0, 2].
  double intake_speed_exponent = 0.0;
  double backflow_coefficient = 0.0;     ///< kappa_b: fraction of a cell's holdup slipping back per cell passage
  /// s_eta: speed dependence of the efficiency, eta0(n) = eta0 + s_eta (n / n_ref - 1) (a calibrated closure's
  /// speed term; 0 = speed-independent). Must keep eta0(n) > 0 at every speed used.
  double efficiency_speed_slope = 0.0;
  double reference_speed_rpm = 100.0;    ///< n_ref of efficiency_speed_slope, r/min
  ClearanceLeakOption clearance_leak;
  IntakeSaturationOption intake_saturation;
  CentrifugalRollOffOption centrifugal_roll_off;
  BulkDensityDriftOption bulk_density_drift;
};

/// Throws InputError (naming the parameter, its value and the allowed range) when a parameter is unusable.
void validate(const ReducedModelParameters& parameters);

/// Full-fill capacity rho_b A p n in kg/s (0.8625 kg/s at 100 r/min for the study's conveyor).
double full_fill_capacity_kg_s(const ReducedModelParameters& parameters, double speed_rpm);
/// Froude number omega^2 R / g at the flight tip.
double froude_number(const ScrewGeometry& geometry, double speed_rpm);
/// Roberts (1999): eta = tan(lambda) / (tan(lambda) + tan(alpha)), tan(alpha) = p / (2 pi r).
double roberts_volumetric_efficiency(double pitch_m, double radius_m, double bulk_velocity_angle_rad);

/// Piecewise-constant speed: speeds_rpm[i] applies from start_times_s[i] to start_times_s[i + 1].
struct SpeedSchedule {
  std::vector<double> start_times_s{0.0};
  std::vector<double> speeds_rpm{100.0};

  static SpeedSchedule constant(double speed_rpm);
  double speed_rpm_at(double t_s) const;
  /// Throws InputError when times are not increasing or sizes differ, or a speed is negative.
  void validate() const;
};

/// Model parameters a sensitivity analysis can differentiate by.
enum class SensitivityParameter { volumetric_efficiency, max_fill, intake_time_constant_s, backflow_coefficient };

/// The compartment chain as an OdeOperator, with analytic banded Jacobian and analytic parameter derivatives
/// (for CVODES forward sensitivities; choose the parameters with set_sensitivity_parameters).
class CompartmentModel final : public ParametricOdeOperator {
 public:
  CompartmentModel(const ReducedModelParameters& parameters, SpeedSchedule schedule);

  Eigen::Index size() const override { return cell_count_ + 2; }
  void rhs(double t, const ConstVectorRef& y, VectorRef ydot) const override;
  bool has_jacobian() const override { return true; }
  void jacobian(double t, const ConstVectorRef& y, JacobianSink& jacobian) const override;
  JacobianBandwidth bandwidth() const override;
  Eigen::Index parameter_count() const override { return static_cast<Eigen::Index>(sensitivity_parameters_.size()); }
  void parameter_derivative(double t, const ConstVectorRef& y, Eigen::Index j, VectorRef dfdp) const override;
  void set_sensitivity_parameters(std::vector<SensitivityParameter> parameters) {
    sensitivity_parameters_ = std::move(parameters);
  }
  /// d(outflow)/dp_j = F'(m_N) dm_N/dp_j + dF_N/dp_j from the state sensitivities S (size() x parameter_count()).
  Eigen::VectorXd outflow_gradient(double t, const ConstVectorRef& y, const Eigen::MatrixXd& state_sensitivities) const;

  Eigen::Index cell_count() const { return cell_count_; }
  Eigen::Index feed_cell_count() const { return feed_cell_count_; }
  static constexpr Eigen::Index inserted_index() { return 0; }
  static constexpr Eigen::Index cell_index(Eigen::Index cell) { return 1 + cell; }  ///< cell = 0 .. N-1
  Eigen::Index discharged_index() const { return cell_count_ + 1; }
  double cell_length_m() const { return cell_length_m_; }

  const ReducedModelParameters& parameters() const { return parameters_; }
  const SpeedSchedule& schedule() const { return schedule_; }
  void set_schedule(SpeedSchedule schedule);

  /// Empty screw, nothing inserted or discharged.
  Eigen::VectorXd empty_state() const;
  /// Full-fill mass of one cell rho_b,eff A dx (kg) at this speed (speed only matters with density drift).
  double cell_capacity_kg(double speed_rpm) const;
  /// eta(phi, n) including the fill slope and the centrifugal roll-off.
  double volumetric_efficiency(double fill, double speed_rpm) const;
  /// Discharge mass flow F_N at (t, y), kg/s.
  double outflow_kg_s(double t, const ConstVectorRef& y) const;
  /// Total intake from the hopper at (t, y), kg/s.
  double intake_kg_s(double t, const ConstVectorRef& y) const;
  /// Sum of cell holdups, kg.
  double holdup_kg(const ConstVectorRef& y) const;
  /// inserted - holdup - discharged, kg (zero up to round-off).
  double mass_balance_defect_kg(const ConstVectorRef& y) const;
  /// Steady-state indicator g = rate_tolerance * F_out - sum_i |dm_i/dt| (kg/s): positive once every cell's holdup
  /// changes by less than `relative_rate` of the throughput in total; a root function for CVODE.
  double steady_state_indicator(double t, const ConstVectorRef& y, double relative_rate) const;

  /// Fluxes for one speed (exposed for the steady-state solver and tests). All in kg/s, m in kg.
  struct Rates {
    double speed_rpm, rev_per_s, froude, cell_capacity_kg, fill_target_kg, forward_rate_per_s, backflow_rate_per_s;
    double base_efficiency;  ///< eta0(n), before fill slope and roll-off
    double intake_time_constant_s;  ///< tau_in(n) = tau_in (n_ref / n)^beta
  };
  Rates rates_at(double speed_rpm) const;
  /// Cell-holdup part of the right-hand side at a fixed speed (sizes: N); jacobian_cells is N x N.
  void cell_rhs(const Rates& rates, const ConstVectorRef& holdup, VectorRef holdup_rate) const;
  void cell_jacobian(const Rates& rates, const ConstVectorRef& holdup, Eigen::MatrixXd& jacobian_cells) const;

  /// Single fluxes (kg/s) and their derivatives (1/s) with respect to the holdup they depend on (kg):
  /// forward out of a cell holding m, back-flow out of the downstream cell holding m_downstream, intake of a feed cell.
  double forward_flux(const Rates& r, double m, double* derivative) const;
  double backflow_flux(const Rates& r, double m_downstream, double* derivative) const;
  double intake_flux(const Rates& r, double m, double* derivative) const;

 private:
  template <class AddEntry>
  void evaluate(const Rates& r, const ConstVectorRef& holdup, double* holdup_rate, double* inserted_rate,
                double* discharged_rate, AddEntry* add_entry) const;

  ReducedModelParameters parameters_;
  SpeedSchedule schedule_;
  std::vector<SensitivityParameter> sensitivity_parameters_;
  Eigen::Index cell_count_ = 0;
  Eigen::Index feed_cell_count_ = 0;
  double cell_length_m_ = 0.0;
};

}  // namespace auger::reduced

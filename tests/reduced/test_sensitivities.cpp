// CVODES forward sensitivities: exact solution of a linear decay, the compartment model against finite differences
// of whole simulations, and the steady-state limit against the derivative of the closed-form throughput.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "auger/core/error.hpp"
#include "auger/core/units.hpp"
#include "auger/reduced/ode_integrator.hpp"
#include "auger/reduced/simulation.hpp"

namespace {

using namespace auger::reduced;

// y' = -k y, y(0) = 1: y = e^{-kt}, s = dy/dk = -t e^{-kt}.
class Decay final : public ParametricOdeOperator {
 public:
  explicit Decay(bool analytic) : analytic_(analytic) {}
  static constexpr double k = 0.7;
  Eigen::Index size() const override { return 1; }
  void rhs(double, const ConstVectorRef& y, VectorRef ydot) const override { ydot[0] = -k * y[0]; }
  bool has_jacobian() const override { return analytic_; }
  void jacobian(double, const ConstVectorRef&, JacobianSink& j) const override { j.add(0, 0, -k); }
  Eigen::Index parameter_count() const override { return 1; }
  void parameter_derivative(double, const ConstVectorRef& y, Eigen::Index, VectorRef dfdp) const override { dfdp[0] = -y[0]; }

 private:
  bool analytic_;
};

TEST(Sensitivities, LinearDecayMatchesExactSensitivity) {
  for (bool analytic : {true, false}) {
    Decay op(analytic);
    OdeIntegratorOptions o;
    o.relative_tolerance = 1e-10;
    o.absolute_tolerance = 1e-14;
    o.linear_solver = LinearSolverKind::dense;
    auto integ = make_cvode_integrator(o);
    integ->init(op, 0.0, Eigen::VectorXd::Ones(1));
    integ->enable_sensitivities(Eigen::MatrixXd::Zero(1, 1));
    for (double t : {0.5, 1.0, 3.0, 6.0}) {
      integ->advance_to(t);
      // Sensitivities are error-controlled with the state's tolerances: 1e-8 absolute is ample.
      EXPECT_NEAR(integ->sensitivities()(0, 0), -t * std::exp(-Decay::k * t), 1e-8) << "analytic J " << analytic;
    }
  }
}

TEST(Sensitivities, NeedAParametricOperator) {
  class Plain final : public OdeOperator {
   public:
    Eigen::Index size() const override { return 1; }
    void rhs(double, const ConstVectorRef&, VectorRef ydot) const override { ydot[0] = 0; }
  } op;
  auto integ = make_cvode_integrator();
  integ->init(op, 0.0, Eigen::VectorXd::Zero(1));
  EXPECT_THROW(integ->enable_sensitivities(Eigen::MatrixXd::Zero(1, 1)), auger::ModelError);
}

const std::vector<SensitivityParameter> kAll = {SensitivityParameter::volumetric_efficiency,
                                                SensitivityParameter::max_fill,
                                                SensitivityParameter::intake_time_constant_s,
                                                SensitivityParameter::backflow_coefficient};

double& member(ReducedModelParameters& p, SensitivityParameter which) {
  switch (which) {
    case SensitivityParameter::volumetric_efficiency: return p.volumetric_efficiency;
    case SensitivityParameter::max_fill: return p.max_fill;
    case SensitivityParameter::intake_time_constant_s: return p.intake_time_constant_s;
    case SensitivityParameter::backflow_coefficient: return p.backflow_coefficient;
  }
  return p.max_fill;
}

TEST(Sensitivities, StartUpOutflowMatchesFiniteDifferencesOfSimulations) {
  ReducedModelParameters p;
  p.backflow_coefficient = 0.08;
  p.intake_time_constant_s = 0.3;
  p.intake_saturation = {true, 1.2};
  p.fill_efficiency_slope = 0.1;
  SpeedSchedule schedule;  // includes a speed step: sensitivities must carry across the restart
  schedule.start_times_s = {0.0, 6.0};
  schedule.speeds_rpm = {100.0, 130.0};
  SimulationOptions o;
  o.end_time_s = 12.0;
  o.output_interval_s = 0.5;
  o.integrator.relative_tolerance = 1e-10;
  o.integrator.absolute_tolerance = 1e-13;
  o.sensitivity_parameters = kAll;
  const Trajectory tr = simulate(p, schedule, o);
  o.sensitivity_parameters.clear();
  for (std::size_t j = 0; j < kAll.size(); ++j) {
    ReducedModelParameters plus = p, minus = p;
    const double h = 1e-4 * std::max(member(p, kAll[j]), 0.1);
    member(plus, kAll[j]) += h;
    member(minus, kAll[j]) -= h;
    const Trajectory tp = simulate(plus, schedule, o), tm = simulate(minus, schedule, o);
    ASSERT_EQ(tp.time_s.size(), tr.time_s.size());
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k < tr.time_s.size(); ++k) {
      const double fd = (tp.outflow_kg_s[k] - tm.outflow_kg_s[k]) / (2 * h);
      worst = std::max(worst, std::abs(tr.outflow_sensitivity[k][static_cast<Eigen::Index>(j)] - fd));
      scale = std::max(scale, std::abs(fd));
    }
    // Central difference O(h^2) ~ 1e-8 relative; integration noise 1e-10 / 1e-4 = 1e-6 relative: 1e-4 is ample.
    EXPECT_LT(worst, 1e-4 * scale) << "parameter " << j;
    std::printf("parameter %zu: max |dF/dp| %.4g, max deviation from finite differences %.2g\n", j, scale, worst);
  }
}

TEST(Sensitivities, SteadyLimitMatchesDerivativeOfClosedForm) {
  for (const double beta : {0.0, 1.0}) {  // tau_in(n) = tau_in (n_ref / n)^beta at 80 r/min when beta = 1
    // Q = r_f M_f (1 - s^Nf), r_f = eta0 n k, M_f = phi_max M_cell, a = r_f tau, s = a / (1 + a).
    ReducedModelParameters p;
    p.intake_time_constant_s = 0.4;
    p.intake_speed_exponent = beta;
    const double rpm = beta == 0.0 ? 100.0 : 80.0;
    const double tau_factor = std::pow(p.reference_speed_rpm / rpm, beta);
    SimulationOptions o;
    o.end_time_s = 150.0;  // ~50 residence times
    o.output_interval_s = 50.0;
    o.integrator.relative_tolerance = 1e-10;
    o.integrator.absolute_tolerance = 1e-13;
    o.sensitivity_parameters = {SensitivityParameter::volumetric_efficiency, SensitivityParameter::max_fill,
                                SensitivityParameter::intake_time_constant_s};
    const Trajectory tr = simulate(p, SpeedSchedule::constant(rpm), o);
    const CompartmentModel model(p, SpeedSchedule::constant(rpm));
    const double nk = auger::units::rpm_to_rev_s(rpm) * p.cells_per_pitch;
    const double rf = p.volumetric_efficiency * nk, tau = p.intake_time_constant_s * tau_factor;
    const double m_cell = p.bulk_density_kg_m3 * p.geometry.flight_area_m2() * model.cell_length_m();
    const double mf = p.max_fill * m_cell, a = rf * tau, s = a / (1 + a);
    const double nf = static_cast<double>(model.feed_cell_count());
    const double ds_da = 1 / ((1 + a) * (1 + a));
    const double dq_deta = nk * mf * (1 - std::pow(s, nf)) - rf * mf * nf * std::pow(s, nf - 1) * ds_da * nk * tau;
    const double dq_dphi = rf * m_cell * (1 - std::pow(s, nf));
    const double dq_dtau = -rf * mf * nf * std::pow(s, nf - 1) * ds_da * rf * tau_factor;  // d/d(tau_in)
    const Eigen::VectorXd& g = tr.outflow_sensitivity.back();
    EXPECT_NEAR(g[0], dq_deta, 1e-6 * std::abs(dq_deta));
    EXPECT_NEAR(g[1], dq_dphi, 1e-6 * std::abs(dq_dphi));
    EXPECT_NEAR(g[2], dq_dtau, 1e-6 * std::abs(dq_dtau));
    std::printf("steady dQ/deta0 %.6f (closed form %.6f), dQ/dphi_max %.6f (%.6f), dQ/dtau %.6f (%.6f)\n", g[0],
                dq_deta, g[1], dq_dphi, g[2], dq_dtau);
  }
}

}  // namespace

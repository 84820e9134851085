// Convergence of the CVODE integrator by MEASURED order on problems with exact solutions (in the spirit of
// MFEM's tests/unit/linalg/test_ode.cpp: halve the step, measure the slope of log(error)).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/reduced/ode_integrator.hpp"

namespace {

using namespace auger::reduced;

// y' = A y with A = [[-a, w], [-w, -a]]: exact y(t) = e^{-a t} R(-w t) y0 (damped rotation).
class DampedRotation final : public OdeOperator {
 public:
  static constexpr double a = 0.5, w = 2.0;
  Eigen::Index size() const override { return 2; }
  void rhs(double, const ConstVectorRef& y, VectorRef ydot) const override {
    ydot[0] = -a * y[0] + w * y[1];
    ydot[1] = -w * y[0] - a * y[1];
  }
  bool has_jacobian() const override { return true; }
  void jacobian(double, const ConstVectorRef&, JacobianSink& j) const override {
    j.add(0, 0, -a);
    j.add(0, 1, w);
    j.add(1, 0, -w);
    j.add(1, 1, -a);
  }
  static Eigen::Vector2d exact(double t) {  // y0 = (1, 0)
    return std::exp(-a * t) * Eigen::Vector2d(std::cos(w * t), -std::sin(w * t));
  }
};

// Logistic equation y' = r y (1 - y / K): exact y = K / (1 + (K / y0 - 1) e^{-r t}).
class Logistic final : public OdeOperator {
 public:
  static constexpr double r = 1.5, K = 2.0, y0 = 0.1;
  Eigen::Index size() const override { return 1; }
  void rhs(double, const ConstVectorRef& y, VectorRef ydot) const override { ydot[0] = r * y[0] * (1 - y[0] / K); }
  bool has_jacobian() const override { return true; }
  void jacobian(double, const ConstVectorRef& y, JacobianSink& j) const override { j.add(0, 0, r * (1 - 2 * y[0] / K)); }
  static double exact(double t) { return K / (1 + (K / y0 - 1) * std::exp(-r * t)); }
};

double slope(const std::vector<double>& x, const std::vector<double>& y) {  // least-squares slope of log y vs log x
  const std::size_t n = x.size();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

double fixed_step_error(int order, double h, double t_end) {
  DampedRotation op;
  OdeIntegratorOptions o;
  o.max_order = order;
  o.fixed_step_s = h;
  o.linear_solver = LinearSolverKind::dense;
  auto integ = make_cvode_integrator(o);
  integ->init(op, 0.0, Eigen::Vector2d(1.0, 0.0));
  integ->advance_to(t_end);
  return (integ->state() - DampedRotation::exact(t_end)).norm();
}

TEST(CvodeIntegrator, BackwardEulerFixedStepHasMeasuredOrderOne) {
  std::vector<double> h, e;
  for (int k = 6; k <= 9; ++k) {
    h.push_back(2.0 / std::pow(2.0, k));
    e.push_back(fixed_step_error(1, h.back(), 2.0));
  }
  std::printf("fixed-step backward Euler: slope %.3f\n", slope(h, e));
  // BDF1 is first order: slope 1. 0.1 allows the pre-asymptotic drift over a factor 8 in h.
  EXPECT_NEAR(slope(h, e), 1.0, 0.1);
}

// Adaptive BDF of fixed order q: the global error falls like N^-q with the number of steps N as the tolerance is
// tightened (work-precision slope). Measures q for q = 1, 2, 3 with CVODE's own step control.
class FixedOrderWorkPrecision : public ::testing::TestWithParam<int> {};

TEST_P(FixedOrderWorkPrecision, ErrorFallsLikeStepsToMinusOrder) {
  const int order = GetParam();
  std::vector<double> steps, err;
  for (double rtol : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
    DampedRotation op;
    OdeIntegratorOptions o;
    o.max_order = order;
    o.relative_tolerance = rtol;
    o.absolute_tolerance = rtol * 1e-2;
    o.linear_solver = LinearSolverKind::dense;
    auto integ = make_cvode_integrator(o);
    integ->init(op, 0.0, Eigen::Vector2d(1.0, 0.0));
    integ->advance_to(4.0);
    steps.push_back(static_cast<double>(integ->statistics().steps));
    err.push_back((integ->state() - DampedRotation::exact(4.0)).norm());
  }
  const double s = slope(steps, err);
  std::printf("BDF order %d: work-precision slope %.3f\n", order, s);
  // Slope -q; +-0.35 for the variable-step heuristics (start-up at order 1, step-size ratios).
  EXPECT_NEAR(s, -order, 0.35);
}

INSTANTIATE_TEST_SUITE_P(CvodeIntegrator, FixedOrderWorkPrecision, ::testing::Values(1, 2, 3));

TEST(CvodeIntegrator, AdaptiveErrorIsProportionalToTolerance) {
  // Tolerance proportionality: for an adaptive BDF the global error scales like the tolerance (slope ~1).
  std::vector<double> tol, err;
  for (double rtol : {1e-5, 1e-6, 1e-7, 1e-8, 1e-9}) {
    Logistic op;
    OdeIntegratorOptions o;
    o.relative_tolerance = rtol;
    o.absolute_tolerance = rtol * 1e-3;
    o.linear_solver = LinearSolverKind::dense;
    auto integ = make_cvode_integrator(o);
    integ->init(op, 0.0, Eigen::VectorXd::Constant(1, Logistic::y0));
    double max_error = 0;
    for (double t = 0.5; t <= 6.0 + 1e-12; t += 0.5) {
      integ->advance_to(t);
      max_error = std::max(max_error, std::abs(integ->state()[0] - Logistic::exact(t)));
    }
    tol.push_back(rtol);
    err.push_back(max_error);
    EXPECT_LT(max_error, 100 * rtol * Logistic::K) << "rtol " << rtol;  // error within two decades of the request
  }
  const double s = slope(tol, err);
  std::printf("error vs tolerance: slope %.3f\n", s);
  // CVODE's step/order heuristics give 0.8..1.1 in practice; a broken error control gives ~0 or wildly off.
  EXPECT_GT(s, 0.7);
  EXPECT_LT(s, 1.3);
}

TEST(CvodeIntegrator, RootFindingLocatesHalfLife) {
  // y' = -y from 1 crosses 0.5 at t = ln 2.
  class Decay final : public OdeOperator {
   public:
    Eigen::Index size() const override { return 1; }
    void rhs(double, const ConstVectorRef& y, VectorRef ydot) const override { ydot[0] = -y[0]; }
  } op;
  OdeIntegratorOptions o;
  o.relative_tolerance = 1e-10;
  o.absolute_tolerance = 1e-14;
  o.linear_solver = LinearSolverKind::dense;
  auto integ = make_cvode_integrator(o);
  integ->set_root_functions(1, [](double, const ConstVectorRef& y, VectorRef g) { g[0] = y[0] - 0.5; });
  integ->init(op, 0.0, Eigen::VectorXd::Ones(1));
  const AdvanceResult r = integ->advance_to(5.0);
  ASSERT_TRUE(r.root_found);
  EXPECT_EQ(r.root_directions[0], -1);
  EXPECT_NEAR(r.time_s, std::log(2.0), 1e-8);  // root located to CVODE's root tolerance ~ 100 eps t + error 1e-10
  const AdvanceResult rest = integ->advance_to(5.0);
  EXPECT_FALSE(rest.root_found);
  EXPECT_NEAR(integ->state()[0], std::exp(-5.0), 1e-8);
}

TEST(CvodeIntegrator, BandedAndDenseAndDifferenceQuotientAgree) {
  DampedRotation op;
  Eigen::Vector2d results[3];
  for (int variant = 0; variant < 3; ++variant) {
    OdeIntegratorOptions o;
    o.relative_tolerance = 1e-10;
    o.absolute_tolerance = 1e-14;
    o.linear_solver = variant == 0 ? LinearSolverKind::banded : LinearSolverKind::dense;
    o.use_analytic_jacobian = variant != 2;
    auto integ = make_cvode_integrator(o);
    integ->init(op, 0.0, Eigen::Vector2d(1.0, 0.0));
    integ->advance_to(3.0);
    results[variant] = integ->state();
    EXPECT_LT((results[variant] - DampedRotation::exact(3.0)).norm(), 1e-8);
  }
}

TEST(CvodeIntegrator, ExceptionsFromTheOperatorPropagateTyped) {
  class Bad final : public OdeOperator {
   public:
    Eigen::Index size() const override { return 1; }
    void rhs(double t, const ConstVectorRef&, VectorRef ydot) const override {
      if (t > 0.5) throw auger::ModelError("bad operator");
      ydot[0] = 1.0;
    }
  } op;
  auto integ = make_cvode_integrator();
  integ->init(op, 0.0, Eigen::VectorXd::Zero(1));
  EXPECT_THROW(integ->advance_to(1.0), auger::ModelError);
}

TEST(CvodeIntegrator, NanRightHandSideIsANumericalError) {
  class NanOp final : public OdeOperator {
   public:
    Eigen::Index size() const override { return 1; }
    void rhs(double, const ConstVectorRef&, VectorRef ydot) const override { ydot[0] = std::nan(""); }
  } op;
  auto integ = make_cvode_integrator();
  integ->init(op, 0.0, Eigen::VectorXd::Zero(1));
  EXPECT_THROW(integ->advance_to(1.0), auger::NumericalError);
}

TEST(CvodeIntegrator, SolverFailureIsANumericalErrorWithCvodesMessage) {
  // Finite-time blow-up y' = y^2, y(0) = 1 (y = 1/(1 - t)): CVODE cannot pass t = 1.
  class BlowUp final : public OdeOperator {
   public:
    Eigen::Index size() const override { return 1; }
    void rhs(double, const ConstVectorRef& y, VectorRef ydot) const override { ydot[0] = y[0] * y[0]; }
  } op;
  OdeIntegratorOptions o;
  o.max_steps_per_advance = 2000;
  o.linear_solver = LinearSolverKind::dense;
  auto integ = make_cvode_integrator(o);
  integ->init(op, 0.0, Eigen::VectorXd::Ones(1));
  try {
    integ->advance_to(2.0);
    FAIL() << "expected NumericalError";
  } catch (const auger::NumericalError& e) {
    std::printf("%s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("CV_"), std::string::npos) << e.what();  // the CVODE flag name is given
  }
}

TEST(CvodeIntegrator, RejectsBadOptions) {
  OdeIntegratorOptions o;
  o.max_order = 6;
  EXPECT_THROW(make_cvode_integrator(o), auger::InputError);
  o.max_order = 2;
  o.relative_tolerance = 0;
  EXPECT_THROW(make_cvode_integrator(o), auger::InputError);
}

}  // namespace

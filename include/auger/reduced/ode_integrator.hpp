#pragma once
// One interface for time integrators of an OdeOperator: init, advance to an output time, root functions for
// events. The implementation (CVODE BDF, see cvode_integrator.hpp) is the only code that sees SUNDIALS.
#include <functional>
#include <memory>
#include <vector>

#include "auger/reduced/ode.hpp"

namespace auger::reduced {

enum class LinearSolverKind {
  dense,   ///< dense LU of the Newton matrix
  banded,  ///< banded LU using OdeOperator::bandwidth()
};

struct OdeIntegratorOptions {
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-12;  ///< in the state's units (kg for the compartment model)
  int max_order = 5;                  ///< BDF order limit, 1..5 (1 = backward Euler)
  long max_steps_per_advance = 500000;
  double max_step_s = 0.0;            ///< 0: no limit
  /// > 0: verification mode. Every step has this size (CVODE's min = max = initial step) and the local error
  /// test is effectively switched off, so the method's order can be measured by halving the step.
  double fixed_step_s = 0.0;
  LinearSolverKind linear_solver = LinearSolverKind::banded;
  bool use_analytic_jacobian = true;  ///< false: difference-quotient Jacobian (also when the operator has none)
};

/// g(t, y) -> values; an event is a zero crossing of a component of g. g has the size given to set_root_functions.
using RootFunction = std::function<void(double t, const ConstVectorRef& y, VectorRef g)>;

struct AdvanceResult {
  double time_s = 0.0;    ///< where the integrator stopped (t_out, or the root)
  bool root_found = false;
  /// One entry per root function: 0 no crossing, +1 crossing upwards, -1 crossing downwards.
  std::vector<int> root_directions;
};

struct IntegratorStatistics {
  long steps = 0;
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;
  long error_test_failures = 0;
  long nonlinear_convergence_failures = 0;
  int last_order = 0;
  double last_step_s = 0.0;
};

class OdeIntegrator {
 public:
  virtual ~OdeIntegrator() = default;
  /// Starts a new problem. The operator must outlive the integrator (or the next init).
  virtual void init(const OdeOperator& op, double t0, const Eigen::VectorXd& y0) = 0;
  /// Restarts the same problem from (t0, y0), e.g. after a discontinuity in the forcing. Keeps root functions.
  virtual void reinit(double t0, const Eigen::VectorXd& y0) = 0;
  /// Sets `count` root functions (count 0 removes them). May be called before or after init.
  virtual void set_root_functions(int count, RootFunction g) = 0;
  /// Integrates to t_out (never beyond it), or stops earlier at a root.
  virtual AdvanceResult advance_to(double t_out) = 0;
  virtual double time() const = 0;
  virtual const Eigen::VectorXd& state() const = 0;
  virtual IntegratorStatistics statistics() const = 0;
  /// Turns on forward sensitivities s_j = dy/dp_j (the operator given to init must be a ParametricOdeOperator).
  /// Call after init; s0 is size() x parameter_count() (zero when y0 does not depend on p). reinit keeps the
  /// current sensitivities (the state is continuous across a restart).
  virtual void enable_sensitivities(const Eigen::MatrixXd& s0) = 0;
  /// dy/dp at time(), size() x parameter_count(); empty when sensitivities are off.
  virtual const Eigen::MatrixXd& sensitivities() const = 0;
};

/// CVODE (SUNDIALS 6) variable-order BDF with Newton iteration and a banded or dense direct linear solver.
std::unique_ptr<OdeIntegrator> make_cvode_integrator(const OdeIntegratorOptions& options = {});

}  // namespace auger::reduced

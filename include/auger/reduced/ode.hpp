#pragma once
// A right-hand side f(t, y) of an ODE system y' = f(t, y) as a plain operator, with an optional analytic
// Jacobian (in the spirit of MFEM's TimeDependentOperator). Integrators (see ode_integrator.hpp) only see this.
#include <Eigen/Dense>

namespace auger::reduced {

using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
using VectorRef = Eigen::Ref<Eigen::VectorXd>;

/// Receives the nonzero entries of a Jacobian df/dy. The receiver starts from an all-zero matrix;
/// `add` accumulates, so an operator may add several contributions to one entry.
class JacobianSink {
 public:
  virtual ~JacobianSink() = default;
  virtual void add(Eigen::Index row, Eigen::Index col, double value) = 0;
};

/// Writes the Jacobian into a dense Eigen matrix (tests, small steady-state Newton solves).
class DenseJacobianSink final : public JacobianSink {
 public:
  explicit DenseJacobianSink(Eigen::MatrixXd& matrix) : matrix_(matrix) {}
  void add(Eigen::Index row, Eigen::Index col, double value) override { matrix_(row, col) += value; }

 private:
  Eigen::MatrixXd& matrix_;
};

/// Half-bandwidths of the Jacobian: df_i/dy_j may be nonzero only for i - lower <= j <= i + upper.
struct JacobianBandwidth {
  Eigen::Index lower = 0;
  Eigen::Index upper = 0;
};

/// y' = f(t, y). Implementations must be pure functions of (t, y): the integrator may call them in any order.
class OdeOperator {
 public:
  virtual ~OdeOperator() = default;
  /// Number of state components.
  virtual Eigen::Index size() const = 0;
  /// ydot = f(t, y); ydot has size() entries and is overwritten.
  virtual void rhs(double t, const ConstVectorRef& y, VectorRef ydot) const = 0;
  /// True when jacobian() is implemented.
  virtual bool has_jacobian() const { return false; }
  /// Adds df/dy at (t, y) into `jacobian` (entries outside bandwidth() must be zero).
  /// The default throws ModelError: operators without an analytic Jacobian use difference quotients.
  virtual void jacobian(double t, const ConstVectorRef& y, JacobianSink& jacobian) const;
  /// Jacobian half-bandwidths; the default is a full (dense) matrix.
  virtual JacobianBandwidth bandwidth() const { return {size() - 1, size() - 1}; }
};

/// An operator with parameters p, for forward sensitivity analysis: s_j = dy/dp_j obeys s_j' = J s_j + df/dp_j.
class ParametricOdeOperator : public OdeOperator {
 public:
  virtual Eigen::Index parameter_count() const = 0;
  /// df/dp_j at (t, y), written into dfdp (size() entries, overwritten).
  virtual void parameter_derivative(double t, const ConstVectorRef& y, Eigen::Index j, VectorRef dfdp) const = 0;
};

}  // namespace auger::reduced

#include "auger/reduced/ode.hpp"

#include "auger/core/error.hpp"

namespace auger::reduced {

void OdeOperator::jacobian(double /*t*/, const ConstVectorRef& /*y*/, JacobianSink& /*jacobian*/) const {
  throw ModelError("OdeOperator::jacobian: this operator has no analytic Jacobian (has_jacobian() is false); "
                   "let the integrator use difference quotients");
}

}  // namespace auger::reduced

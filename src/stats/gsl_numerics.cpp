// The one translation unit of auger that includes GSL: distributions and nonlinear least squares.
#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include <cmath>
#include <limits>

#include "auger/core/error.hpp"
#include "auger/stats/distributions.hpp"
#include "auger/stats/nonlinear_least_squares.hpp"

namespace auger::stats {

namespace {
// GSL's default error handler aborts; auger reports errors through return codes and exceptions instead.
struct GslErrorHandlerOff {
  GslErrorHandlerOff() { gsl_set_error_handler_off(); }
};
const GslErrorHandlerOff gsl_error_handler_off;

double nan() { return std::numeric_limits<double>::quiet_NaN(); }
}  // namespace

double f_upper_p(double f, double df1, double df2) {
  if (!(df1 > 0) || !(df2 > 0) || std::isnan(f)) return nan();
  if (f <= 0) return 1.0;
  if (std::isinf(f)) return 0.0;
  return gsl_cdf_fdist_Q(f, df1, df2);
}

double t_two_sided_p(double t, double df) {
  if (!(df > 0) || std::isnan(t)) return nan();
  if (std::isinf(t)) return 0.0;
  return 2.0 * gsl_cdf_tdist_Q(std::abs(t), df);
}

double t_quantile(double p, double df) {
  if (!(df > 0) || !(p > 0 && p < 1)) return nan();
  return gsl_cdf_tdist_Pinv(p, df);
}

double chi2_upper_p(double x, double df) {
  if (!(df > 0) || std::isnan(x)) return nan();
  if (x <= 0) return 1.0;
  return gsl_cdf_chisq_Q(x, df);
}

double normal_quantile(double p) {
  if (!(p > 0 && p < 1)) return nan();
  return gsl_cdf_ugaussian_Pinv(p);
}

double normal_two_sided_p(double z) {
  if (std::isnan(z)) return nan();
  return 2.0 * gsl_cdf_ugaussian_Q(std::abs(z));
}

namespace {
struct NlsContext {
  const NonlinearLeastSquaresProblem* problem;
  bool saw_nan = false;
};

Eigen::Map<const Eigen::VectorXd> as_eigen(const gsl_vector* v) {
  return {v->data, static_cast<Eigen::Index>(v->size)};  // stride 1 for vectors GSL allocates
}

int nls_f(const gsl_vector* x, void* params, gsl_vector* f) {
  auto* ctx = static_cast<NlsContext*>(params);
  const Eigen::VectorXd r = ctx->problem->residuals(as_eigen(x));
  if (r.size() != static_cast<Eigen::Index>(f->size)) return GSL_EBADLEN;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    if (!std::isfinite(r[i])) {
      ctx->saw_nan = true;
      return GSL_EDOM;
    }
    gsl_vector_set(f, static_cast<size_t>(i), r[i]);
  }
  return GSL_SUCCESS;
}

int nls_df(const gsl_vector* x, void* params, gsl_matrix* J) {
  auto* ctx = static_cast<NlsContext*>(params);
  const Eigen::MatrixXd jac = ctx->problem->jacobian(as_eigen(x));
  if (jac.rows() != static_cast<Eigen::Index>(J->size1) || jac.cols() != static_cast<Eigen::Index>(J->size2))
    return GSL_EBADLEN;
  for (Eigen::Index i = 0; i < jac.rows(); ++i)
    for (Eigen::Index j = 0; j < jac.cols(); ++j) gsl_matrix_set(J, static_cast<size_t>(i), static_cast<size_t>(j), jac(i, j));
  return GSL_SUCCESS;
}
}  // namespace

NonlinearLeastSquaresResult nonlinear_least_squares(const NonlinearLeastSquaresProblem& problem,
                                                    const Eigen::VectorXd& x0,
                                                    const NonlinearLeastSquaresOptions& options) {
  const auto n = static_cast<size_t>(problem.n_residuals);
  const auto p = static_cast<size_t>(x0.size());
  if (!problem.residuals) throw ModelError("nonlinear_least_squares: no residual function given");
  if (p == 0) throw ModelError("nonlinear_least_squares: no parameters to fit");
  if (n < p)
    throw ModelError("nonlinear_least_squares: " + std::to_string(n) + " residuals cannot determine " +
                     std::to_string(p) + " parameters; supply more data or fix some parameters");

  NlsContext ctx{&problem};
  gsl_multifit_nlinear_fdf fdf;
  fdf.f = nls_f;
  fdf.df = problem.jacobian ? nls_df : nullptr;
  fdf.fvv = nullptr;
  fdf.n = n;
  fdf.p = p;
  fdf.params = &ctx;

  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  params.trs = gsl_multifit_nlinear_trs_lm;
  params.scale = gsl_multifit_nlinear_scale_more;
  gsl_multifit_nlinear_workspace* w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, p);
  if (!w) throw NumericalError("nonlinear_least_squares: cannot allocate the GSL workspace");

  gsl_vector* x = gsl_vector_alloc(p);
  for (size_t i = 0; i < p; ++i) gsl_vector_set(x, i, x0[static_cast<Eigen::Index>(i)]);
  NonlinearLeastSquaresResult res;
  int info = 0;
  int status = gsl_multifit_nlinear_init(x, &fdf, w);
  if (status == GSL_SUCCESS)
    status = gsl_multifit_nlinear_driver(static_cast<size_t>(options.max_iterations), options.x_tol, options.g_tol,
                                         options.f_tol, nullptr, nullptr, &info, w);
  gsl_vector_free(x);
  if (ctx.saw_nan && status != GSL_SUCCESS) {
    gsl_multifit_nlinear_free(w);
    throw NumericalError("nonlinear_least_squares: the model returned NaN or inf residuals during the fit; "
                         "check the starting point and parameter ranges");
  }
  res.converged = (status == GSL_SUCCESS);
  res.status = gsl_strerror(status);
  res.iterations = static_cast<int>(gsl_multifit_nlinear_niter(w));

  const gsl_vector* xf = gsl_multifit_nlinear_position(w);
  const gsl_vector* f = gsl_multifit_nlinear_residual(w);
  gsl_matrix* J = gsl_multifit_nlinear_jac(w);
  res.x = as_eigen(xf);
  double chisq = 0;
  gsl_blas_ddot(f, f, &chisq);
  res.rss = chisq;

  Eigen::MatrixXd jac(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(p));
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < p; ++j) jac(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = gsl_matrix_get(J, i, j);
  gsl_multifit_nlinear_free(w);

  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  res.condition_number = sv.size() && sv(sv.size() - 1) > 0 ? sv(0) / sv(sv.size() - 1)
                                                            : std::numeric_limits<double>::infinity();
  const double s2 = n > p ? chisq / static_cast<double>(n - p) : 1.0;
  // Pseudo-inverse of JᵀJ through the SVD of J (robust for nearly unidentifiable parameters).
  Eigen::VectorXd inv_sv2(sv.size());
  const double cutoff = sv.size() ? sv(0) * 1e-14 : 0.0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) inv_sv2(i) = sv(i) > cutoff ? 1.0 / (sv(i) * sv(i)) : 0.0;
  const Eigen::MatrixXd& V = svd.matrixV();
  res.covariance = s2 * V * inv_sv2.asDiagonal() * V.transpose();
  res.std_error = res.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  res.correlation = res.covariance;
  for (Eigen::Index i = 0; i < res.correlation.rows(); ++i)
    for (Eigen::Index j = 0; j < res.correlation.cols(); ++j) {
      const double d = res.std_error(i) * res.std_error(j);
      res.correlation(i, j) = d > 0 ? res.covariance(i, j) / d : (i == j ? 1.0 : 0.0);
    }
  return res;
}

}  // namespace auger::stats

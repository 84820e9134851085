// Agreement of the auxiliary columns (fill, torque) with a mechanism's prediction (discrepancy_auxiliary.hpp).
#include "auger/calib/discrepancy_auxiliary.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "auger/stats/distributions.hpp"

namespace auger::calib {

namespace {

ResidualCheck agreement(const std::string& name, const Eigen::VectorXd& column, const Eigen::VectorXd& speed_rpm,
                        const Eigen::VectorXd& ratio, double predicted_slope) {
  ResidualCheck c;
  c.name = name;
  const auto n = column.size();
  const double mean = column.mean();
  if (n < 5 || !(std::abs(mean) > 0)) {
    c.note = n < 5 ? "fewer than 5 rows" : "the column's mean is zero";
    return c;
  }
  // column / mean = a + b_n z + b Q/q: the linear term in speed (z standardised) stands in for the baseline's own
  // change of fill or torque with speed, which the data do not give.
  Eigen::MatrixXd x(n, 3);
  const double mu = speed_rpm.mean();
  const double sd = std::sqrt((speed_rpm.array() - mu).square().mean());
  x.col(0).setOnes();
  x.col(1) = ((speed_rpm.array() - mu) / (sd > 0 ? sd : 1.0)).matrix();
  x.col(2) = (ratio.array() - ratio.mean()).matrix();
  const Eigen::VectorXd y = column / mean;
  const Eigen::MatrixXd xtx = x.transpose() * x;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(xtx);
  if (!(sd > 0) || lu.rank() < 3 || !(x.col(2).squaredNorm() > 1e-14 * static_cast<double>(n))) {
    c.note = "the mechanism's flow ratio Q/q does not vary apart from a straight line in speed";
    return c;
  }
  const Eigen::VectorXd b = lu.solve(x.transpose() * y);
  const double rss = (y - x * b).squaredNorm();
  const double se = std::sqrt(rss / static_cast<double>(n - 3) * lu.inverse()(2, 2));
  // A noise-free column (e.g. a synthetic torque exactly linear in speed) leaves only round-off: nothing to test.
  if (!(se > 0) || !(rss > 1e-12 * (y.array() - y.mean()).square().sum())) {
    c.note = "the column is exactly a line in speed and Q/q";
    return c;
  }
  c.available = true;
  c.statistic = (b(2) - predicted_slope) / se;
  c.p_value = stats::t_two_sided_p(c.statistic, static_cast<double>(n - 3));
  return c;
}

}  // namespace

std::vector<ResidualCheck> auxiliary_agreement_checks(const MeasuredData& data, const Eigen::VectorXd& flow_ratio,
                                                      double predicted_slope) {
  std::vector<ResidualCheck> out;
  for (const auto& [column, check] :
       {std::pair{fill_column, "fill_agreement"}, std::pair{torque_column, "torque_agreement"}})
    if (const auto* c = data.covariate(column)) {
      const Eigen::VectorXd x =
          Eigen::Map<const Eigen::VectorXd>(c->values.data(), static_cast<Eigen::Index>(c->values.size()));
      out.push_back(agreement(check, x, data.speed_rpm, flow_ratio, predicted_slope));
    }
  return out;
}

void add_checks(ResidualChecks& checks, const std::vector<ResidualCheck>& extra) {
  if (extra.empty()) return;
  checks.checks.insert(checks.checks.end(), extra.begin(), extra.end());
  int available = 0;
  for (const auto& c : checks.checks) available += c.available ? 1 : 0;
  checks.per_check_alpha = checks.family_alpha / std::max(1, available);
  checks.all_pass = true;
  for (auto& c : checks.checks) {
    c.passed = !c.available || c.p_value >= checks.per_check_alpha;
    checks.all_pass = checks.all_pass && c.passed;
  }
}

}  // namespace auger::calib

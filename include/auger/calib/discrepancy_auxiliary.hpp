#pragma once
// Auxiliary measurements that tell mechanisms apart when the flow alone cannot: a mechanism that predicts how the fill
// (and with it the drive torque) changes must agree with the measured `fill` and `torque_Nm` columns, else its fit
// fails a residual check and it cannot explain the data (docs/discrepancy.md, "Families and auxiliary columns").
#include <Eigen/Dense>
#include <string_view>
#include <vector>

#include "auger/calib/discrepancy_checks.hpp"
#include "auger/calib/discrepancy_data.hpp"

namespace auger::calib {

inline constexpr std::string_view fill_column = "fill";
inline constexpr std::string_view torque_column = "torque_Nm";

/// For each of `fill` and `torque_Nm` present in `data`: the least-squares coefficient b of the mechanism's flow ratio
/// Q/q per row (`flow_ratio`) in column / its mean = a + c z + b Q/q (z the standardised speed: a straight line in
/// speed stands in for the baseline's own change of fill or torque with speed), against the predicted `predicted_slope`
/// (Mechanism::fill_response): t = (b - predicted) / se(b) on n - 3 df. Named `fill_agreement` and `torque_agreement`;
/// unavailable (with a note) with fewer than 5 rows or when Q/q is a straight line in speed. The torque is taken to
/// follow the mass of powder in the flights at a given speed, as the fill does.
std::vector<ResidualCheck> auxiliary_agreement_checks(const MeasuredData& data, const Eigen::VectorXd& flow_ratio,
                                                      double predicted_slope);

/// Appends `extra` to `checks` and re-applies the Bonferroni split over every available check (passed, all_pass).
void add_checks(ResidualChecks& checks, const std::vector<ResidualCheck>& extra);

}  // namespace auger::calib

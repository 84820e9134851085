#pragma once
// The verdict step of the discrepancy analysis (docs/discrepancy.md, "Verdicts"): from the fitted candidates of a
// DiscrepancyReport decide none | explained | ambiguous | unexplained, name the measurement that would separate tied
// mechanisms, fit the Gaussian-process discrepancy when nothing explains the data, and write the summary sentences.
#include <cstddef>
#include <memory>
#include <vector>

#include "auger/calib/discrepancy.hpp"

namespace auger::calib {

/// Fills rep.verdict, selected, chosen, ambiguous_with, separating_measurement, what_is_wrong, gp, before, after and
/// summary. `library` holds the mechanisms by name as fitted into rep.candidates; `holdouts` the leave-one-out groups.
void decide_verdict(DiscrepancyReport& rep, const MeasuredData& data, const DiscrepancyOptions& options,
                    const std::vector<std::unique_ptr<Mechanism>>& library,
                    const std::vector<std::vector<std::size_t>>& holdouts);

}  // namespace auger::calib

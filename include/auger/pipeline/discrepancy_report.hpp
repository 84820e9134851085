#pragma once
// The discrepancy analysis from a measured table to its report: the baseline from a column or a reduced-model card,
// the analysis, the mechanism built into the reduced model, and the report as JSON (keys in docs/json-output.md).
// Shared by `auger discrepancy` and the Python module.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "auger/calib/discrepancy.hpp"
#include "auger/calib/discrepancy_model.hpp"
#include "auger/io/json.hpp"

namespace auger::pipeline {

struct DiscrepancyRun {
  calib::MeasuredData data;
  calib::DiscrepancyReport report;
  std::optional<calib::EmbeddedMechanismFit> embedded;  ///< with a model card and the verdict `explained`
  std::vector<std::string> notes;                       ///< remarks on the data (dropped columns, row order, ...)
};

/// Runs the analysis on the table's numeric columns. The baseline is the column `baseline_column` or, when that is
/// empty, the steady prediction of the reduced-model card `model_card` at each row's speed (exactly one must be
/// given: InputError otherwise). `notes` are carried into the result; `progress` receives progress lines.
DiscrepancyRun run_discrepancy(const std::vector<calib::NamedColumn>& columns, const std::string& source,
                               const std::string& baseline_column, const std::filesystem::path& model_card,
                               const calib::DiscrepancyOptions& options, std::vector<std::string> notes = {},
                               const std::function<void(const std::string&)>& progress = {});

/// The report as JSON (what `auger discrepancy --format json` writes).
io::Json discrepancy_report_json(const calib::DiscrepancyReport& report, const std::vector<std::string>& notes,
                                 const calib::EmbeddedMechanismFit* embedded);

}  // namespace auger::pipeline

// Measured data of the discrepancy analysis: validation of named columns.
#include "auger/calib/discrepancy_data.hpp"

#include <cmath>

#include "auger/core/error.hpp"
#include "auger/core/math.hpp"

namespace auger::calib {

const NamedColumn* MeasuredData::covariate(std::string_view name) const {
  for (const auto& c : covariates)
    if (c.name == name) return &c;
  return nullptr;
}

MeasuredData MeasuredData::subset(const std::vector<std::size_t>& rows) const {
  MeasuredData s;
  s.source = source;
  s.baseline_name = baseline_name;
  const auto pick = [&](const Eigen::VectorXd& v) {
    if (v.size() == 0) return Eigen::VectorXd();
    Eigen::VectorXd out(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i) out(static_cast<Eigen::Index>(i)) = v(static_cast<Eigen::Index>(rows[i]));
    return out;
  };
  s.speed_rpm = pick(speed_rpm);
  s.mass_flow_kg_s = pick(mass_flow_kg_s);
  s.baseline_kg_s = pick(baseline_kg_s);
  s.std_kg_s = pick(std_kg_s);
  for (const auto& c : covariates) {
    NamedColumn nc{c.name, {}};
    for (auto r : rows) nc.values.push_back(c.values.at(r));
    s.covariates.push_back(std::move(nc));
  }
  return s;
}

MeasuredData make_measured_data(const std::vector<NamedColumn>& columns, const std::string& baseline_column,
                                const std::string& source) {
  std::vector<std::string> names;
  names.reserve(columns.size());
  for (const auto& c : columns) names.push_back(c.name);
  const auto find = [&](std::string_view name) -> const NamedColumn* {
    for (const auto& c : columns)
      if (c.name == name) return &c;
    return nullptr;
  };
  const auto require = [&](std::string_view name, const std::string& role) -> const NamedColumn& {
    if (const auto* c = find(name)) return *c;
    const auto near = closest_match(name, names);
    std::string have;
    for (const auto& n : names) have += (have.empty() ? "" : ", ") + n;
    throw InputError(source, "no column '" + std::string(name) + "' (" + role + "); columns are: " + have,
                     near.empty() ? "add a column named '" + std::string(name) + "'"
                                  : "did you mean '" + near + "'? rename the column or pass that name");
  };
  const auto& rpm = require(speed_column, "screw speed, r/min");
  const auto& flow = require(mass_flow_column, "measured mass flow, kg/s");
  const NamedColumn* base = nullptr;
  if (!baseline_column.empty()) base = &require(baseline_column, "--baseline-column: the simulation's prediction per row");
  const std::size_t n = rpm.values.size();
  for (const auto& c : columns) {
    if (c.values.size() != n)
      throw InputError(source, "column '" + c.name + "' has " + std::to_string(c.values.size()) + " values, '" +
                                   std::string(speed_column) + "' has " + std::to_string(n),
                       "give every column one value per row");
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(c.values[i]))
        throw InputError(source + ": row " + std::to_string(i + 1) + ", column '" + c.name + "'",
                         "value is not a finite number (" + format_value(c.values[i]) + ")",
                         "replace it with a measured value or delete the row");
  }
  if (n < 3)
    throw InputError(source, "only " + std::to_string(n) + " data rows", "the analysis needs at least 3 rows (and more than its parameters)");
  for (std::size_t i = 0; i < n; ++i)
    if (!(rpm.values[i] > 0))
      throw InputError(source + ": row " + std::to_string(i + 1) + ", column 'rpm'",
                       "screw speed must be positive, got " + format_value(rpm.values[i]), "remove standstill rows");
  for (std::size_t i = 0; i < n; ++i)
    if (flow.values[i] < 0)
      throw InputError(source + ": row " + std::to_string(i + 1) + ", column 'mass_flow_kg_s'",
                       "a measured mass flow cannot be negative, got " + format_value(flow.values[i]) + " kg/s",
                       "check the sign and unit of the column (kg/s, discharge positive) or delete the row");
  MeasuredData d;
  d.source = source;
  d.baseline_name = baseline_column;
  const auto vec = [](const std::vector<double>& v) {
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  d.speed_rpm = vec(rpm.values);
  d.mass_flow_kg_s = vec(flow.values);
  if (base) d.baseline_kg_s = vec(base->values);
  if (const auto* s = find(std_column)) {
    for (std::size_t i = 0; i < n; ++i)
      if (s->values[i] < 0)
        throw InputError(source + ": row " + std::to_string(i + 1) + ", column 'std_kg_s'",
                         "a standard deviation cannot be negative, got " + format_value(s->values[i]), "fix the value");
    d.std_kg_s = vec(s->values);
  }
  for (const auto& c : columns) {
    if (c.name == speed_column || c.name == mass_flow_column || c.name == std_column || c.name == baseline_column) continue;
    d.covariates.push_back(c);
  }
  return d;
}

}  // namespace auger::calib

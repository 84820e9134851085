#include "auger/calib/reduced_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/reduced/ode_integrator.hpp"
#include "auger/reduced/steady_state.hpp"
#include "auger/stats/distributions.hpp"
#include "auger/stats/nonlinear_least_squares.hpp"

namespace auger::calib {
namespace {

constexpr const char* kWhere = "reduced-model calibration";
constexpr double kPenaltyResidual = 1e3;  // residual for parameter sets the model rejects (trust region backs off)

double& field(reduced::ReducedModelParameters& p, CalibratedParameter which) {
  switch (which) {
    case CalibratedParameter::volumetric_efficiency: return p.volumetric_efficiency;
    case CalibratedParameter::max_fill: return p.max_fill;
    case CalibratedParameter::backflow_coefficient: return p.backflow_coefficient;
    case CalibratedParameter::intake_time_constant_s: return p.intake_time_constant_s;
    case CalibratedParameter::fill_efficiency_slope: return p.fill_efficiency_slope;
    case CalibratedParameter::clearance_leak_mass_flow_kg_s: return p.clearance_leak.leak_mass_flow_kg_s;
    case CalibratedParameter::intake_saturation_max_kg_s: return p.intake_saturation.max_intake_mass_flow_kg_s;
    case CalibratedParameter::roll_off_critical_froude: return p.centrifugal_roll_off.critical_froude;
    case CalibratedParameter::roll_off_strength: return p.centrifugal_roll_off.strength;
    case CalibratedParameter::aeration_coefficient: return p.bulk_density_drift.aeration_coefficient;
  }
  throw ModelError("calib: unknown CalibratedParameter");
}

// The extension a parameter belongs to must be switched on, else fitting it would silently do nothing.
void require_enabled(const reduced::ReducedModelParameters& p, CalibratedParameter which) {
  const char* option = nullptr;
  bool enabled = true;
  switch (which) {
    case CalibratedParameter::clearance_leak_mass_flow_kg_s: option = "clearance_leak"; enabled = p.clearance_leak.enabled; break;
    case CalibratedParameter::intake_saturation_max_kg_s: option = "intake_saturation"; enabled = p.intake_saturation.enabled; break;
    case CalibratedParameter::roll_off_critical_froude:
    case CalibratedParameter::roll_off_strength: option = "centrifugal_roll_off"; enabled = p.centrifugal_roll_off.enabled; break;
    case CalibratedParameter::aeration_coefficient: option = "bulk_density_drift"; enabled = p.bulk_density_drift.enabled; break;
    default: break;
  }
  if (!enabled) {
    throw InputError(kWhere, "closure of " + to_string(which) + " but the option '" + option + "' is off",
                     "set base." + std::string(option) + ".enabled = true");
  }
}

// (c_j - c_j,ref) / c_j,scale of contact j (reference 0 and scale 1 where the setup has none).
double normalised_contact(const CalibrationSetup& setup, const std::vector<double>& contacts, std::size_t j) {
  const double ref = j < setup.contact_reference.size() ? setup.contact_reference[j] : 0.0;
  const double scale = j < setup.contact_scale.size() ? setup.contact_scale[j] : 1.0;
  return (contacts.at(j) - ref) / scale;
}

// Every contact index a closure's terms use (with repeats).
std::vector<std::size_t> closure_contacts(const ParameterClosure& c) {
  std::vector<std::size_t> all = c.contact_terms;
  all.insert(all.end(), c.square_terms.begin(), c.square_terms.end());
  for (const auto& [j, l] : c.product_terms) all.insert(all.end(), {j, l});
  all.insert(all.end(), c.cube_terms.begin(), c.cube_terms.end());
  all.insert(all.end(), c.speed_contact_terms.begin(), c.speed_contact_terms.end());
  return all;
}

std::vector<std::string> coefficient_names(const CalibrationSetup& setup, const std::vector<std::string>& contacts) {
  std::vector<std::string> names;
  for (const ParameterClosure& c : setup.closures) {
    const std::string stem = to_string(c.parameter);
    names.push_back(stem + ".base");
    if (c.speed_term) names.push_back(stem + ".speed");
    for (std::size_t j : c.contact_terms) names.push_back(stem + "." + contacts.at(j));
    for (std::size_t j : c.square_terms) names.push_back(stem + "." + contacts.at(j) + "^2");
    for (const auto& [j, l] : c.product_terms) names.push_back(stem + "." + contacts.at(j) + "*" + contacts.at(l));
    for (std::size_t j : c.cube_terms) names.push_back(stem + "." + contacts.at(j) + "^3");
    for (std::size_t j : c.speed_contact_terms) names.push_back(stem + ".speed*" + contacts.at(j));
  }
  return names;
}

struct Predicted {
  double mass_flow, fill, axial_velocity, backflow;
};

Predicted predict(const CalibrationSetup& setup, const Eigen::VectorXd& x, const DemObservation& row) {
  const reduced::ReducedModelParameters p = apply_closures(setup, x, row.speed_rpm, row.contact_parameters);
  const reduced::SteadyState s = reduced::solve_steady_state(p, row.speed_rpm);
  return {s.mass_flow_kg_s, s.conveying_fill, s.axial_velocity_m_s, s.backflow_kg_s};
}

void check_table(const DemTable& table, const CalibrationSetup& setup) {
  if (table.rows.empty()) throw InputError(kWhere, "the DEM table has no rows", "give at least one averaged DEM run");
  if (setup.closures.empty()) {
    throw InputError(kWhere, "no parameter closures to fit", "list at least one ParameterClosure");
  }
  const std::size_t nc = table.contact_parameter_names.size();
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const DemObservation& row = table.rows[r];
    if (row.contact_parameters.size() != nc) {
      throw InputError(std::string(kWhere) + ": row " + std::to_string(r),
                       std::to_string(row.contact_parameters.size()) + " contact parameters for " + std::to_string(nc) +
                           " names",
                       "give one value per contact_parameter_names entry");
    }
    if (!(row.speed_rpm > 0)) {
      throw InputError(std::string(kWhere) + ": row " + std::to_string(r), "speed " + format_value(row.speed_rpm) + " r/min",
                       "use rows with speed > 0");
    }
  }
  for (const ParameterClosure& c : setup.closures) {
    require_enabled(setup.base, c.parameter);
    for (std::size_t j : closure_contacts(c)) {
      if (j >= nc) {
        throw InputError(kWhere, "closure of " + to_string(c.parameter) + " uses contact term " + std::to_string(j) +
                                     " but the table has " + std::to_string(nc),
                         "use indices into contact_parameter_names");
      }
    }
  }
}

// The coefficient table of a finished least-squares fit, shared by the steady and the start-up calibration:
// estimates, standard errors, t-intervals at `confidence_level`, and "identified" = the interval excludes zero, the
// standard error is at most half of `base_of[i]` (the coefficient's closure base value) and no correlation above 0.98
// with another coefficient.
CalibrationResult result_from_fit(const stats::NonlinearLeastSquaresResult& fit, const CalibrationSetup& setup,
                                  const std::vector<std::string>& names, const std::vector<double>& base_of,
                                  int degrees_of_freedom, double confidence_level) {
  CalibrationResult out;
  out.setup = setup;
  out.covariance = fit.covariance;
  out.correlation = fit.correlation;
  out.condition_number = fit.condition_number;
  out.rss = fit.rss;
  out.degrees_of_freedom = degrees_of_freedom;
  out.converged = fit.converged;
  const double t = stats::t_quantile(0.5 * (1.0 + confidence_level), out.degrees_of_freedom);
  const Eigen::Index p_count = fit.x.size();
  for (Eigen::Index i = 0; i < p_count; ++i) {
    FittedCoefficient c;
    c.name = names[static_cast<std::size_t>(i)];
    c.estimate = fit.x[i];
    c.std_error = fit.std_error[i];
    c.ci_low = c.estimate - t * c.std_error;
    c.ci_high = c.estimate + t * c.std_error;
    // identified: the interval excludes zero (a coefficient the data cannot tell from zero is not identified,
    // whatever its size against the closure's base value), and the standard error is at most half the base value
    c.identified = std::isfinite(c.std_error) && (c.ci_low > 0 || c.ci_high < 0) &&
                   c.std_error <= 0.5 * base_of[static_cast<std::size_t>(i)];
    for (Eigen::Index j = 0; j < p_count; ++j) {
      if (j != i && std::abs(fit.correlation(i, j)) > 0.98) c.identified = false;
    }
    out.coefficients.push_back(c);
  }
  return out;
}

}  // namespace

std::size_t coefficient_count(const ParameterClosure& c) {
  return 1 + (c.speed_term ? 1 : 0) + c.contact_terms.size() + c.square_terms.size() + c.product_terms.size() +
         c.cube_terms.size() + c.speed_contact_terms.size();
}

std::string to_string(CalibratedParameter parameter) {
  switch (parameter) {
    case CalibratedParameter::volumetric_efficiency: return "volumetric_efficiency";
    case CalibratedParameter::max_fill: return "max_fill";
    case CalibratedParameter::backflow_coefficient: return "backflow_coefficient";
    case CalibratedParameter::intake_time_constant_s: return "intake_time_constant_s";
    case CalibratedParameter::fill_efficiency_slope: return "fill_efficiency_slope";
    case CalibratedParameter::clearance_leak_mass_flow_kg_s: return "clearance_leak.leak_mass_flow_kg_s";
    case CalibratedParameter::intake_saturation_max_kg_s: return "intake_saturation.max_intake_mass_flow_kg_s";
    case CalibratedParameter::roll_off_critical_froude: return "centrifugal_roll_off.critical_froude";
    case CalibratedParameter::roll_off_strength: return "centrifugal_roll_off.strength";
    case CalibratedParameter::aeration_coefficient: return "bulk_density_drift.aeration_coefficient";
  }
  return "unknown";
}

reduced::ReducedModelParameters apply_closures(const CalibrationSetup& setup, const Eigen::VectorXd& x, double speed_rpm,
                                               const std::vector<double>& contacts) {
  reduced::ReducedModelParameters p = setup.base;
  Eigen::Index k = 0;
  const double x_speed = speed_rpm / setup.reference_speed_rpm - 1.0;
  auto normalised = [&](std::size_t j) { return normalised_contact(setup, contacts, j); };
  for (const ParameterClosure& c : setup.closures) {
    double value = x[k++];
    if (c.speed_term) value += x[k++] * x_speed;
    for (std::size_t j : c.contact_terms) value += x[k++] * normalised(j);
    for (std::size_t j : c.square_terms) value += x[k++] * normalised(j) * normalised(j);
    for (const auto& [j, l] : c.product_terms) value += x[k++] * normalised(j) * normalised(l);
    for (std::size_t j : c.cube_terms) value += x[k++] * std::pow(normalised(j), 3);
    for (std::size_t j : c.speed_contact_terms) value += x[k++] * x_speed * normalised(j);
    field(p, c.parameter) = value;
  }
  if (k != x.size()) {
    throw ModelError("apply_closures: " + std::to_string(x.size()) + " coefficients for closures needing " +
                     std::to_string(k));
  }
  return p;
}

reduced::ReducedModelParameters CalibrationResult::parameters_at(double speed_rpm,
                                                                 const std::vector<double>& contacts) const {
  Eigen::VectorXd x(static_cast<Eigen::Index>(coefficients.size()));
  for (std::size_t i = 0; i < coefficients.size(); ++i) x[static_cast<Eigen::Index>(i)] = coefficients[i].estimate;
  return apply_closures(setup, x, speed_rpm, contacts);
}

reduced::ReducedModelParameters CalibrationResult::model_parameters(const std::vector<double>& contacts) const {
  reduced::ReducedModelParameters p = parameters_at(setup.reference_speed_rpm, contacts);
  std::size_t k = 0;
  for (const ParameterClosure& c : setup.closures) {
    ++k;  // base
    if (c.speed_term) {
      if (c.parameter != CalibratedParameter::volumetric_efficiency) {
        throw ModelError("model_parameters: the closure of " + to_string(c.parameter) +
                         " has a speed term, which ReducedModelParameters cannot carry; use parameters_at(speed, ...) "
                         "per speed, or refit without that speed term");
      }
      if (setup.base.efficiency_speed_slope != 0.0) {
        throw ModelError("model_parameters: the base parameters already have efficiency_speed_slope = " +
                         format_value(setup.base.efficiency_speed_slope) +
                         " and the efficiency closure has a speed term too; keep only one");
      }
      p.efficiency_speed_slope = coefficients[k].estimate;
      p.reference_speed_rpm = setup.reference_speed_rpm;
      ++k;
    }
    k += c.contact_terms.size() + c.square_terms.size() + c.product_terms.size() + c.cube_terms.size();
    // s_eta(contacts) = c_speed + sum_j c_speed,j x_j: the speed slope at this contact point
    for (std::size_t j : c.speed_contact_terms)
      p.efficiency_speed_slope += coefficients[k++].estimate * normalised_contact(setup, contacts, j);
  }
  return p;
}

ReducedModelCard card_from_calibration(const CalibrationResult& result, const std::vector<std::string>& contact_names) {
  const CalibrationSetup& setup = result.setup;
  if (setup.contact_reference.size() != contact_names.size() || setup.contact_scale.size() != contact_names.size()) {
    throw InputError("card_from_calibration",
                     std::to_string(contact_names.size()) + " contact names for " +
                         std::to_string(setup.contact_reference.size()) + " fitted contact references",
                     "pass the DemTable's contact_parameter_names");
  }
  ReducedModelCard card;
  card.parameters = result.model_parameters(setup.contact_reference);
  for (std::size_t j = 0; j < contact_names.size(); ++j)
    card.contacts.push_back({contact_names[j], setup.contact_reference[j], setup.contact_scale[j], ""});
  std::size_t k = 0;
  for (const ParameterClosure& c : setup.closures) {
    k += c.speed_term ? 2 : 1;
    for (std::size_t j : c.contact_terms)
      card.contact_terms.push_back({to_string(c.parameter), contact_names.at(j), result.coefficients.at(k++).estimate, 1});
    for (std::size_t j : c.square_terms)
      card.contact_terms.push_back({to_string(c.parameter), contact_names.at(j), result.coefficients.at(k++).estimate, 2});
    for (const auto& [j, l] : c.product_terms)
      card.contact_terms.push_back(
          {to_string(c.parameter), contact_names.at(j), result.coefficients.at(k++).estimate, 1, contact_names.at(l)});
    for (std::size_t j : c.cube_terms)
      card.contact_terms.push_back({to_string(c.parameter), contact_names.at(j), result.coefficients.at(k++).estimate, 3});
    for (std::size_t j : c.speed_contact_terms)  // model_parameters() checked: only the efficiency closure has these
      card.contact_terms.push_back({"efficiency_speed_slope", contact_names.at(j), result.coefficients.at(k++).estimate, 1});
  }
  return card;
}

void attach_fit_uncertainty(ReducedModelCard& card, const CalibrationResult& result) {
  CardUncertainty u;
  const auto n = static_cast<Eigen::Index>(result.coefficients.size());
  if (result.covariance.rows() != n || result.covariance.cols() != n || n == 0) return;
  for (const FittedCoefficient& c : result.coefficients) u.coefficients.push_back(c.name);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) u.covariance.push_back(result.covariance(i, j));
  u.degrees_of_freedom = result.degrees_of_freedom;
  const CalibrationSetup& s = result.setup;
  const bool flow_only = s.use_mass_flow && !s.use_fill && !s.use_axial_velocity && !s.use_backflow;
  if (flow_only && result.degrees_of_freedom > 0)
    u.residual_sd_kg_s = s.uncertainty.mass_flow_kg_s * std::sqrt(result.rss / static_cast<double>(result.degrees_of_freedom));
  card.uncertainty = u;
  uncertainty_coefficients(card);  // the names match the card's closures (throws otherwise)
}

CalibrationResult calibrate_reduced_model(const DemTable& table, const CalibrationSetup& setup_in) {
  check_table(table, setup_in);
  CalibrationSetup setup = setup_in;
  const std::size_t nc = table.contact_parameter_names.size();
  // Default reference point and scale of each contact parameter: the table's mean and half-range.
  const bool given = !setup.contact_reference.empty() || !setup.contact_scale.empty();
  if (given && (setup.contact_reference.size() != nc || setup.contact_scale.size() != nc)) {
    throw InputError(kWhere,
                     std::to_string(setup.contact_reference.size()) + " contact references and " +
                         std::to_string(setup.contact_scale.size()) + " scales for " + std::to_string(nc) +
                         " contact parameters",
                     "give one reference and one scale per contact parameter, or leave both empty for the table's "
                     "mean and half-range");
  }
  for (double scale : setup.contact_scale) {
    if (!(scale > 0)) {
      throw InputError(kWhere, "contact scale " + format_value(scale), "give positive contact scales");
    }
  }
  if (!given) {
    setup.contact_reference.assign(nc, 0.0);
    setup.contact_scale.assign(nc, 1.0);
    for (std::size_t j = 0; j < nc; ++j) {
      double lo = table.rows[0].contact_parameters[j], hi = lo, sum = 0;
      for (const DemObservation& row : table.rows) {
        lo = std::min(lo, row.contact_parameters[j]);
        hi = std::max(hi, row.contact_parameters[j]);
        sum += row.contact_parameters[j];
      }
      setup.contact_reference[j] = sum / static_cast<double>(table.rows.size());
      setup.contact_scale[j] = hi > lo ? 0.5 * (hi - lo) : 1.0;
    }
  }
  for (const ParameterClosure& c : setup.closures) {
    for (std::size_t j : closure_contacts(c)) {
      bool varies = false;
      for (const DemObservation& row : table.rows) varies |= row.contact_parameters[j] != table.rows[0].contact_parameters[j];
      if (!varies) {
        throw InputError(kWhere, "contact parameter '" + table.contact_parameter_names[j] + "' has the same value (" +
                                     format_value(table.rows[0].contact_parameters[j]) + ") in every row",
                         "remove it from the closure of " + to_string(c.parameter) + " or add runs that vary it");
      }
    }
  }
  bool speed_varies = false;
  for (const DemObservation& row : table.rows) speed_varies |= row.speed_rpm != table.rows[0].speed_rpm;
  for (const ParameterClosure& c : setup.closures) {
    if (!c.speed_contact_terms.empty() && !c.speed_term) {
      throw InputError(kWhere, "the closure of " + to_string(c.parameter) + " has speed x contact terms but no speed term",
                       "add the speed term (speed_term = true) or drop the speed x contact terms");
    }
    if (!c.speed_contact_terms.empty() && c.parameter != CalibratedParameter::volumetric_efficiency) {
      throw InputError(kWhere, "speed x contact terms in the closure of " + to_string(c.parameter),
                       "only the volumetric efficiency's speed slope can depend on the contacts: drop them");
    }
    if (c.speed_term && !speed_varies) {
      throw InputError(kWhere, "the speed term of " + to_string(c.parameter) + " cannot be fitted: every row runs at " +
                                   format_value(table.rows[0].speed_rpm) + " r/min",
                       "drop speed_term or add runs at other speeds");
    }
  }

  // Residual layout: per row, each used and measured observable.
  struct Slot {
    std::size_t row;
    int what;  // 0 mass flow, 1 fill, 2 axial velocity, 3 back-flow
  };
  std::vector<Slot> slots;
  const bool use[4] = {setup.use_mass_flow, setup.use_fill, setup.use_axial_velocity, setup.use_backflow};
  const double sd[4] = {setup.uncertainty.mass_flow_kg_s, setup.uncertainty.conveying_fill,
                        setup.uncertainty.axial_velocity_m_s, setup.uncertainty.backflow_kg_s};
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const DemObservation& row = table.rows[r];
    const double data[4] = {row.mass_flow_kg_s, row.conveying_fill, row.axial_velocity_m_s, row.backflow_kg_s};
    for (int w = 0; w < 4; ++w) {
      if (use[w] && std::isfinite(data[w])) {
        if (!(sd[w] > 0)) {
          throw InputError(kWhere, "observation standard deviation " + format_value(sd[w]) + " for observable " +
                                       std::to_string(w),
                           "give positive standard deviations in CalibrationSetup::uncertainty");
        }
        slots.push_back({r, w});
      }
    }
  }
  const std::vector<std::string> names = coefficient_names(setup, table.contact_parameter_names);
  const auto p_count = static_cast<Eigen::Index>(names.size());
  const auto n_count = static_cast<Eigen::Index>(slots.size());
  if (n_count <= p_count) {
    throw InputError(kWhere,
                     std::to_string(n_count) + " measured values for " + std::to_string(p_count) + " coefficients",
                     "add DEM runs or observables, or fit fewer closure terms");
  }

  stats::NonlinearLeastSquaresProblem problem;
  problem.n_residuals = n_count;
  problem.parameter_names = names;
  problem.residuals = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd res(n_count);
    std::size_t current_row = static_cast<std::size_t>(-1);
    Predicted pred{};
    bool ok = true;
    for (Eigen::Index i = 0; i < n_count; ++i) {
      const Slot& s = slots[static_cast<std::size_t>(i)];
      if (s.row != current_row) {
        current_row = s.row;
        try {
          pred = predict(setup, x, table.rows[s.row]);
          ok = true;
        } catch (const InputError&) {  // parameters outside the model's range: penalise, the trust region backs off
          ok = false;
        } catch (const NumericalError&) {
          ok = false;
        }
      }
      const DemObservation& row = table.rows[s.row];
      const double model[4] = {pred.mass_flow, pred.fill, pred.axial_velocity, pred.backflow};
      const double data[4] = {row.mass_flow_kg_s, row.conveying_fill, row.axial_velocity_m_s, row.backflow_kg_s};
      res[i] = ok ? (model[s.what] - data[s.what]) / sd[s.what] : kPenaltyResidual;
    }
    return res;
  };

  // Central-difference Jacobian: the steady state is solved to ~1e-13, so GSL's forward differences (step ~1.5e-8)
  // would leave ~1e-5 relative noise in J, enough to hide a near-collinearity (a non-identified pair). With a
  // step of 1e-5 the truncation (~1e-10) and the noise (~1e-8) both stay small.
  problem.jacobian = [&](const Eigen::VectorXd& x) {
    Eigen::MatrixXd jac(n_count, p_count);
    for (Eigen::Index j = 0; j < p_count; ++j) {
      const double h = 1e-5 * std::max(std::abs(x[j]), 1e-2);
      Eigen::VectorXd xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      jac.col(j) = (problem.residuals(xp) - problem.residuals(xm)) / (2 * h);
    }
    return jac;
  };

  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(p_count);
  {
    Eigen::Index k = 0;
    for (const ParameterClosure& c : setup.closures) {
      x0[k++] = c.initial_value;
      k += static_cast<Eigen::Index>(coefficient_count(c)) - 1;
    }
  }
  const stats::NonlinearLeastSquaresResult fit = stats::nonlinear_least_squares(problem, x0);

  // Scale for "relative" standard errors: each closure's base value.
  std::vector<double> base_of(names.size(), 1.0);
  {
    std::size_t k = 0;
    for (const ParameterClosure& c : setup.closures) {
      const double base = std::abs(fit.x[static_cast<Eigen::Index>(k)]);
      const std::size_t terms = coefficient_count(c);
      for (std::size_t i = 0; i < terms; ++i) base_of[k + i] = base > 0 ? base : 1.0;
      k += terms;
    }
  }
  CalibrationResult out = result_from_fit(fit, setup, names, base_of, static_cast<int>(n_count - p_count),
                                          setup.confidence_level);
  // A coefficient whose +-1e-3 relative perturbation leaves the model's valid range sits at a bound: its
  // covariance is meaningless (typically the fit slid along an unidentified ridge to the bound).
  std::vector<bool> at_bound(static_cast<std::size_t>(p_count), false);
  for (Eigen::Index j = 0; j < p_count; ++j) {
    for (double sign : {-1.0, 1.0}) {
      Eigen::VectorXd xt = fit.x;
      xt[j] += sign * 1e-3 * std::max(std::abs(xt[j]), 1e-2);
      if ((problem.residuals(xt).array() == kPenaltyResidual).any()) at_bound[static_cast<std::size_t>(j)] = true;
    }
    if (at_bound[static_cast<std::size_t>(j)]) {
      out.coefficients[static_cast<std::size_t>(j)].identified = false;
      out.findings.push_back(names[static_cast<std::size_t>(j)] + " = " + format_value(fit.x[j]) +
                             " lies at the edge of the model's valid range; its uncertainty is not meaningful");
    }
  }

  // Plain-language findings for the report.
  std::ostringstream note;
  note << "condition number of the weighted Jacobian " << format_value(fit.condition_number);
  if (fit.condition_number > 1e6) note << " (> 1e6: some combination of coefficients is not determined by the data)";
  out.findings.push_back(note.str());
  for (Eigen::Index i = 0; i < p_count; ++i) {
    for (Eigen::Index j = i + 1; j < p_count; ++j) {
      if (std::abs(fit.correlation(i, j)) > 0.9) {
        out.findings.push_back(names[static_cast<std::size_t>(i)] + " and " + names[static_cast<std::size_t>(j)] +
                               " are correlated (r = " + format_value(fit.correlation(i, j)) +
                               "): the data constrain a combination of them, not each");
      }
    }
  }
  for (const FittedCoefficient& c : out.coefficients) {
    if (!c.identified) {
      out.findings.push_back(c.name + " is not identified by these data (estimate " + format_value(c.estimate) +
                             " +- " + format_value(c.std_error) + ")");
    }
  }
  if (out.degrees_of_freedom > 0) {
    const double reduced_chi2 = fit.rss / out.degrees_of_freedom;
    if (reduced_chi2 > 2.0) {
      out.findings.push_back("weighted RSS / dof = " + format_value(reduced_chi2) +
                             " > 2: the model misses structure in the data, or the standard deviations are too small");
    }
  }
  if (!fit.converged) out.findings.push_back("the least-squares fit stopped without converging: " + fit.status);
  return out;
}

namespace {

CalibratedParameter as_calibrated(reduced::SensitivityParameter p) {
  switch (p) {
    case reduced::SensitivityParameter::volumetric_efficiency: return CalibratedParameter::volumetric_efficiency;
    case reduced::SensitivityParameter::max_fill: return CalibratedParameter::max_fill;
    case reduced::SensitivityParameter::intake_time_constant_s: return CalibratedParameter::intake_time_constant_s;
    case reduced::SensitivityParameter::backflow_coefficient: return CalibratedParameter::backflow_coefficient;
  }
  throw ModelError("calib: unknown SensitivityParameter");
}

// Outflow of a start-up run at its sample times, and d(outflow)/dp (rows: samples) from forward sensitivities.
void start_up_outflow(const reduced::ReducedModelParameters& parameters,
                      const std::vector<reduced::SensitivityParameter>& which, const StartUpRun& run,
                      const reduced::OdeIntegratorOptions& options, Eigen::VectorXd& outflow,
                      Eigen::MatrixXd* gradient) {
  reduced::CompartmentModel model(parameters, reduced::SpeedSchedule::constant(run.speed_rpm));
  model.set_sensitivity_parameters(which);
  auto integrator = reduced::make_cvode_integrator(options);
  integrator->init(model, 0.0, model.empty_state());
  if (gradient) integrator->enable_sensitivities(Eigen::MatrixXd::Zero(model.size(), model.parameter_count()));
  const auto n = static_cast<Eigen::Index>(run.time_s.size());
  outflow.resize(n);
  if (gradient) gradient->resize(n, model.parameter_count());
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = run.time_s[static_cast<std::size_t>(i)];
    if (t > 0) integrator->advance_to(t);
    outflow[i] = model.outflow_kg_s(t, integrator->state());
    if (gradient) gradient->row(i) = model.outflow_gradient(t, integrator->state(), integrator->sensitivities());
  }
}

}  // namespace

CalibrationResult calibrate_start_up(const std::vector<StartUpRun>& runs, const StartUpCalibrationSetup& setup) {
  if (runs.empty() || setup.parameters.empty()) {
    throw InputError(kWhere, std::to_string(runs.size()) + " start-up runs, " + std::to_string(setup.parameters.size()) +
                                 " parameters to fit",
                     "give at least one run and one parameter");
  }
  if (!(setup.outflow_sd_kg_s > 0)) {
    throw InputError(kWhere, "outflow_sd_kg_s = " + format_value(setup.outflow_sd_kg_s), "give a positive sd");
  }
  Eigen::Index n_count = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const StartUpRun& run = runs[r];
    if (run.time_s.size() != run.outflow_kg_s.size() || run.time_s.empty()) {
      throw InputError(std::string(kWhere) + ": start-up run " + std::to_string(r),
                       std::to_string(run.time_s.size()) + " times for " + std::to_string(run.outflow_kg_s.size()) +
                           " outflow values",
                       "give one outflow value per sample time");
    }
    for (std::size_t i = 0; i < run.time_s.size(); ++i) {
      if (run.time_s[i] < 0 || (i > 0 && !(run.time_s[i] > run.time_s[i - 1]))) {
        throw InputError(std::string(kWhere) + ": start-up run " + std::to_string(r) + ", sample " + std::to_string(i),
                         "time " + format_value(run.time_s[i]) + " s is negative or not increasing",
                         "sort the samples by time, starting at t >= 0");
      }
    }
    n_count += static_cast<Eigen::Index>(run.time_s.size());
  }
  const auto p_count = static_cast<Eigen::Index>(setup.parameters.size());
  if (n_count <= p_count) {
    throw InputError(kWhere, std::to_string(n_count) + " samples for " + std::to_string(p_count) + " parameters",
                     "add samples");
  }
  // Express the fit as base-only closures so the result carries a usable setup.
  CalibrationSetup closures;
  closures.base = setup.base;
  closures.confidence_level = setup.confidence_level;
  std::vector<std::string> names;
  Eigen::VectorXd x0(p_count);
  for (Eigen::Index j = 0; j < p_count; ++j) {
    const CalibratedParameter c = as_calibrated(setup.parameters[static_cast<std::size_t>(j)]);
    closures.closures.push_back({c, field(closures.base, c), false, {}, {}});
    names.push_back(to_string(c) + ".base");
    x0[j] = field(closures.base, c);
  }

  stats::NonlinearLeastSquaresProblem problem;
  problem.n_residuals = n_count;
  problem.parameter_names = names;
  // Residuals and Jacobian share one sensitivity run per parameter vector.
  Eigen::VectorXd cached_x, cached_r;
  Eigen::MatrixXd cached_j;
  bool cached_ok = false;
  auto evaluate = [&](const Eigen::VectorXd& x) {
    if (cached_x.size() == x.size() && cached_x == x) return;
    cached_x = x;
    cached_r.resize(n_count);
    cached_j.setZero(n_count, p_count);
    cached_ok = true;
    try {
      const reduced::ReducedModelParameters p = apply_closures(closures, x, 100.0, {});
      Eigen::Index row = 0;
      for (const StartUpRun& run : runs) {
        Eigen::VectorXd outflow;
        Eigen::MatrixXd gradient;
        start_up_outflow(p, setup.parameters, run, setup.integrator, outflow, &gradient);
        const auto n = outflow.size();
        for (Eigen::Index i = 0; i < n; ++i) {
          cached_r[row + i] = (outflow[i] - run.outflow_kg_s[static_cast<std::size_t>(i)]) / setup.outflow_sd_kg_s;
        }
        cached_j.middleRows(row, n) = gradient / setup.outflow_sd_kg_s;
        row += n;
      }
    } catch (const InputError&) {  // outside the model's range: penalise
      cached_ok = false;
    } catch (const NumericalError&) {
      cached_ok = false;
    }
    if (!cached_ok) {
      cached_r.setConstant(kPenaltyResidual);
      cached_j.setZero();
    }
  };
  problem.residuals = [&](const Eigen::VectorXd& x) {
    evaluate(x);
    return cached_r;
  };
  problem.jacobian = [&](const Eigen::VectorXd& x) {
    evaluate(x);
    return cached_j;
  };
  const stats::NonlinearLeastSquaresResult fit = stats::nonlinear_least_squares(problem, x0);

  std::vector<double> base_of(names.size());
  for (Eigen::Index i = 0; i < p_count; ++i) base_of[static_cast<std::size_t>(i)] = std::abs(fit.x[i]);
  CalibrationResult out = result_from_fit(fit, closures, names, base_of, static_cast<int>(n_count - p_count),
                                          setup.confidence_level);
  for (const FittedCoefficient& c : out.coefficients) {
    if (!c.identified) {
      out.findings.push_back(c.name + " is not identified by these start-up data (estimate " + format_value(c.estimate) +
                             " +- " + format_value(c.std_error) + ")");
    }
  }
  out.findings.insert(out.findings.begin(),
                      "condition number of the weighted Jacobian (from forward sensitivities) " +
                          format_value(fit.condition_number));
  if (!fit.converged) out.findings.push_back("the least-squares fit stopped without converging: " + fit.status);
  return out;
}

StartUpRun synthesize_start_up_run(const reduced::ReducedModelParameters& parameters, double speed_rpm,
                                   const std::vector<double>& times_s, double noise_sd_kg_s, std::uint64_t seed) {
  StartUpRun run;
  run.speed_rpm = speed_rpm;
  run.time_s = times_s;
  Eigen::VectorXd outflow;
  start_up_outflow(parameters, {}, run, reduced::OdeIntegratorOptions{}, outflow, nullptr);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Eigen::Index i = 0; i < outflow.size(); ++i) run.outflow_kg_s.push_back(outflow[i] + noise_sd_kg_s * normal(rng));
  return run;
}

std::string format_calibration_report(const CalibrationResult& r) {
  const auto g4 = [](double v) {  // four significant digits for a readable table
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.4g", v);
    return std::string(buffer);
  };
  std::ostringstream out;
  out << "| coefficient | estimate | std. error | " << format_value(100 * r.setup.confidence_level)
      << " % interval | identified |\n|---|---|---|---|---|\n";
  for (const FittedCoefficient& c : r.coefficients) {
    out << "| " << c.name << " | " << g4(c.estimate) << " | " << g4(c.std_error) << " | ["
        << g4(c.ci_low) << ", " << g4(c.ci_high) << "] | " << (c.identified ? "yes" : "**no**")
        << " |\n";
  }
  out << "\nWeighted RSS " << g4(r.rss) << " on " << r.degrees_of_freedom << " degrees of freedom; "
      << (r.converged ? "converged" : "NOT converged") << ".\n\n";
  for (const std::string& f : r.findings) out << "- " << f << "\n";
  return out.str();
}

DemTable synthesize_dem_table(const CalibrationSetup& truth, const Eigen::VectorXd& planted,
                              const std::vector<std::string>& contact_names, const std::vector<double>& speeds_rpm,
                              const std::vector<std::vector<double>>& contact_points, std::uint64_t seed) {
  DemTable table;
  table.contact_parameter_names = contact_names;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const ObservationUncertainty& u = truth.uncertainty;
  for (double rpm : speeds_rpm) {
    for (const std::vector<double>& contacts : contact_points) {
      DemObservation row;
      row.speed_rpm = rpm;
      row.contact_parameters = contacts;
      const Predicted p = predict(truth, planted, row);
      row.mass_flow_kg_s = p.mass_flow + u.mass_flow_kg_s * normal(rng);
      row.conveying_fill = p.fill + u.conveying_fill * normal(rng);
      row.axial_velocity_m_s = p.axial_velocity + u.axial_velocity_m_s * normal(rng);
      row.backflow_kg_s = p.backflow + u.backflow_kg_s * normal(rng);
      table.rows.push_back(row);
    }
  }
  return table;
}

}  // namespace auger::calib

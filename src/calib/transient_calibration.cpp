#include "auger/calib/transient_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "auger/calib/model_card.hpp"
#include "auger/core/error.hpp"
#include "auger/io/csv.hpp"
#include "auger/io/json.hpp"
#include "auger/reduced/simulation.hpp"
#include "auger/stats/distributions.hpp"
#include "auger/stats/nonlinear_least_squares.hpp"

namespace auger::calib {

namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

// Linear interpolation of a series sampled at increasing times (clamped at the ends).
double interpolate(const std::vector<double>& t, const std::vector<double>& v, double at) {
  if (at <= t.front()) return v.front();
  if (at >= t.back()) return v.back();
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  const auto i = static_cast<std::size_t>(it - t.begin());
  const double w = (at - t[i - 1]) / (t[i] - t[i - 1]);
  return v[i - 1] + w * (v[i] - v[i - 1]);
}

double mean_of(const std::vector<double>& v, std::size_t first, std::size_t end) {
  double s = 0.0;
  std::size_t n = 0;
  for (std::size_t i = first; i < end; ++i) {
    if (std::isnan(v[i])) continue;
    s += v[i];
    ++n;
  }
  return n ? s / static_cast<double>(n) : not_a_number;
}

// Scatter of a series over its second half: the noise scale of a settled transient (at least 0.5 % of its mean).
double second_half_scatter(const std::vector<double>& v) {
  const std::size_t first = v.size() / 2;
  const double mean = mean_of(v, first, v.size());
  double ss = 0.0;
  std::size_t n = 0;
  for (std::size_t i = first; i < v.size(); ++i) {
    if (std::isnan(v[i])) continue;
    ss += (v[i] - mean) * (v[i] - mean);
    ++n;
  }
  const double sd = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1)) : 0.0;
  return std::max(sd, 0.005 * std::abs(mean));
}

// True when a 0.1 % move of the parameter (either way; 1e-9 from zero) leaves the model's valid range.
bool at_range_edge(const reduced::ReducedModelParameters& p, const std::string& name) {
  for (const double sign : {1.0, -1.0}) {
    reduced::ReducedModelParameters moved = p;
    double& v = settable_parameter(moved, name);
    v += sign * (v != 0.0 ? 1e-3 * std::abs(v) : 1e-9);
    try {
      reduced::validate(moved);
    } catch (const InputError&) {
      return true;
    }
  }
  return false;
}

// Parameters that may take either sign are fitted as they are; the others through their logarithm.
bool is_signed_parameter(const std::string& name) {
  return name == "fill_efficiency_slope" || name == "efficiency_speed_slope" || name == "intake_speed_exponent";
}

void check_observation(const TransientObservation& o) {
  const std::string where = "transient observation '" + o.name + "'";
  if (!(o.window_s > 0.0) || !std::isfinite(o.window_s))
    throw InputError(where, "window length " + format_value(o.window_s) + " s", "give a window length > 0");
  if (o.mass_flow_kg_s.size() < 2)
    throw InputError(where, std::to_string(o.mass_flow_kg_s.size()) + " windows",
                     "give a run of at least two windows (a start-up needs several revolutions)");
  if (!o.window_end_s.empty()) {
    if (o.window_end_s.size() != o.mass_flow_kg_s.size())
      throw InputError(where, std::to_string(o.window_end_s.size()) + " window ends for " +
                                  std::to_string(o.mass_flow_kg_s.size()) + " flows",
                       "give one end time per window, or none for windows of equal length");
    for (std::size_t j = 0; j < o.window_end_s.size(); ++j)
      if (!(o.window_end_s[j] > (j > 0 ? o.window_end_s[j - 1] : 0.0)))
        throw InputError(where, "window " + std::to_string(j) + " ends at " + format_value(o.window_end_s[j]) + " s",
                         "give increasing window end times after t = 0");
  }
  if (o.conveying_holdup_kg.size() != o.mass_flow_kg_s.size())
    throw InputError(where,
                     std::to_string(o.conveying_holdup_kg.size()) + " holdups for " +
                         std::to_string(o.mass_flow_kg_s.size()) + " flows",
                     "give one holdup (NaN when not measured) per window");
  o.schedule.validate();
}

}  // namespace

TransientObservation read_dem_transient(const std::filesystem::path& samples_csv, double speed_rpm,
                                        int revolutions_per_window) {
  const std::string where = samples_csv.string();
  if (!(speed_rpm > 0.0) || !std::isfinite(speed_rpm))
    throw InputError(where, "speed " + format_value(speed_rpm) + " r/min", "give the run's speed in r/min (> 0)");
  if (revolutions_per_window < 1)
    throw InputError(where, std::to_string(revolutions_per_window) + " revolutions per window",
                     "average over at least one revolution");
  const io::CsvTable table = io::read_csv(samples_csv);
  const std::vector<double> t = table.numeric_column("time_s");
  const std::vector<double> flow = table.numeric_column("mass_flow_kg_s");
  const std::vector<double> holdup = table.numeric_column("holdup_kg");
  if (t.size() < 2) throw InputError(where, "fewer than two samples", "use the samples.csv of a finished DEM run");
  const double interval = t[0];
  const double window = revolutions_per_window * 60.0 / speed_rpm;
  const double per_window = window / interval;
  const auto samples_per_window = static_cast<std::size_t>(std::lround(per_window));
  if (samples_per_window < 1 || std::abs(per_window - static_cast<double>(samples_per_window)) > 0.01 * per_window)
    throw InputError(table.cell_location(0, table.column_index("time_s")),
                     "the first sample ends at " + format_value(interval) + " s, which does not divide the window of " +
                         format_value(window) + " s (" + std::to_string(revolutions_per_window) + " revolution(s) at " +
                         format_value(speed_rpm) + " r/min)",
                     "use the samples of a run that starts at t = 0 at this speed (full conveyor: its sample window "
                     "is a whole fraction of a revolution)");
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (std::abs(t[i] - t[i - 1] - interval) > 0.01 * interval)
      throw InputError(table.cell_location(i, table.column_index("time_s")),
                       "sample ends at " + format_value(t[i]) + " s, not one interval (" + format_value(interval) +
                           " s) after the previous one",
                       "use an unedited samples.csv of one run");
  }
  TransientObservation o;
  o.name = samples_csv.parent_path().filename().string();
  o.schedule = reduced::SpeedSchedule::constant(speed_rpm);
  o.window_s = window;
  for (std::size_t start = 0; start + samples_per_window <= t.size(); start += samples_per_window) {
    const std::size_t end = start + samples_per_window;
    double mass = 0.0;
    for (std::size_t i = start; i < end; ++i) mass += flow[i] * (t[i] - (i > 0 ? t[i - 1] : 0.0));
    const double begin_s = start > 0 ? t[start - 1] : 0.0;
    o.mass_flow_kg_s.push_back(mass / (t[end - 1] - begin_s));
    o.conveying_holdup_kg.push_back(holdup[end - 1]);
    o.window_end_s.push_back(t[end - 1]);
  }
  check_observation(o);
  return o;
}

DemTransientRun read_dem_transient_run(const std::filesystem::path& run_dir,
                                       const std::vector<std::string>& contact_names, int revolutions_per_window) {
  const std::filesystem::path record_path = run_dir / "run.json";
  std::ifstream in(record_path);
  if (!in) throw IoError("cannot read " + record_path.string() + " (fix: give the output directory of a finished DEM run)");
  std::stringstream text;
  text << in.rdbuf();
  io::Json record;
  try {
    record = io::Json::parse(text.str());
  } catch (const std::exception& e) {
    throw InputError(record_path.string(), std::string("not valid JSON: ") + e.what(), "rerun the DEM case");
  }
  const auto column = [&](const std::string& key) {
    if (!record.contains("columns") || !record["columns"].contains(key) || !record["columns"][key].is_number())
      throw InputError(record_path.string() + ": columns." + key, "missing or not a number",
                       "use the run.json of a conveyor run (auger dem run)");
    return record["columns"][key].get<double>();
  };
  if (!record.contains("mode") || record["mode"] != "full")
    throw InputError(record_path.string() + ": mode", "the run is not of the full conveyor",
                     "a transient of the whole conveyor needs a case with mode = \"full\" (e.g. study_full)");
  DemTransientRun run;
  run.observation = read_dem_transient(run_dir / "samples.csv", column("rpm"), revolutions_per_window);
  run.observation.name = run_dir.filename().string();
  for (const auto& name : contact_names) run.contact_settings.emplace_back(name, column(name));
  if (record.contains("holdup_per_pitch_kg"))
    for (const auto& v : record["holdup_per_pitch_kg"])
      run.end_holdup_per_pitch_kg.push_back(v.is_number() ? v.get<double>() : not_a_number);
  return run;
}

PitchFillComparison compare_pitch_fill(const reduced::ReducedModelParameters& parameters, const DemTransientRun& run,
                                       const TransientPrediction& prediction) {
  const reduced::CompartmentModel model(parameters, run.observation.schedule);
  if (prediction.final_state.size() != model.size())
    throw ModelError("compare_pitch_fill: the prediction was not made with these parameters");
  const Eigen::VectorXd& y = prediction.final_state;
  const double pitch_mass = parameters.bulk_density_kg_m3 * parameters.geometry.flight_area_m2() * parameters.geometry.pitch_m;
  const int k = parameters.cells_per_pitch;
  const auto pitches = static_cast<std::size_t>(model.cell_count() / k);
  const auto feed_pitches = static_cast<std::size_t>(model.feed_cell_count() / k);
  PitchFillComparison c;
  for (std::size_t j = 0; j < pitches && j < run.end_holdup_per_pitch_kg.size(); ++j) {
    double m = 0.0;
    for (int i = 0; i < k; ++i) m += y[reduced::CompartmentModel::cell_index(static_cast<Eigen::Index>(j) * k + i)];
    c.model_fill.push_back(m / pitch_mass);
    c.dem_fill.push_back(run.end_holdup_per_pitch_kg[j] / pitch_mass);
    if (j >= feed_pitches) c.max_abs_difference = std::max(c.max_abs_difference, std::abs(c.model_fill.back() - c.dem_fill.back()));
  }
  return c;
}

TransientPrediction predict_transient(const reduced::ReducedModelParameters& parameters,
                                      const TransientObservation& o) {
  check_observation(o);
  const auto windows = o.mass_flow_kg_s.size();
  const auto window_end = [&o](std::size_t j) {
    return o.window_end_s.empty() ? static_cast<double>(j + 1) * o.window_s : o.window_end_s[j];
  };
  reduced::SimulationOptions options;
  options.end_time_s = window_end(windows - 1);
  options.output_interval_s = o.window_s / 16.0;
  // Tight tolerances: the fit differentiates this prediction by finite differences (relative step ~1e-8), which a
  // solution accurate to CVODE's default 1e-6 would drown in noise.
  options.integrator.relative_tolerance = 1e-10;
  options.integrator.absolute_tolerance = 1e-12;
  const reduced::Trajectory tr = reduced::simulate(parameters, o.schedule, options);
  const reduced::CompartmentModel model(parameters, o.schedule);
  std::vector<double> conveying(tr.time_s.size(), 0.0);
  for (std::size_t k = 0; k < tr.time_s.size(); ++k)
    for (Eigen::Index c = model.feed_cell_count(); c < model.cell_count(); ++c)
      conveying[k] += tr.states[k][reduced::CompartmentModel::cell_index(c)];
  TransientPrediction p;
  double previous = 0.0, previous_end = 0.0;
  for (std::size_t j = 0; j < windows; ++j) {
    const double end = window_end(j);
    const double discharged = interpolate(tr.time_s, tr.discharged_kg, end);
    p.window_end_s.push_back(end);
    p.mass_flow_kg_s.push_back((discharged - previous) / (end - previous_end));
    p.conveying_holdup_kg.push_back(interpolate(tr.time_s, conveying, end));
    previous = discharged;
    previous_end = end;
  }
  p.final_state = tr.states.back();
  return p;
}

TransientComparison compare_transient(const reduced::ReducedModelParameters& parameters,
                                      const TransientObservation& o, int start_up_windows) {
  TransientComparison c;
  c.name = o.name;
  c.prediction = predict_transient(parameters, o);
  const std::size_t n = o.mass_flow_kg_s.size(), half = n / 2;
  c.final_flow_kg_s = mean_of(o.mass_flow_kg_s, half, n);
  c.model_final_flow_kg_s = mean_of(c.prediction.mass_flow_kg_s, half, n);
  c.steady_flow_relative_error = c.model_final_flow_kg_s / c.final_flow_kg_s - 1.0;
  c.start_up_windows = static_cast<int>(std::min<std::size_t>(n, static_cast<std::size_t>(std::max(start_up_windows, 1))));
  double ss = 0.0;
  for (int j = 0; j < c.start_up_windows; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const double e = (c.prediction.mass_flow_kg_s[i] - o.mass_flow_kg_s[i]) / c.final_flow_kg_s;
    ss += e * e;
  }
  c.start_up_flow_rms_relative = std::sqrt(ss / c.start_up_windows);
  const double final_holdup = mean_of(o.conveying_holdup_kg, half, n);
  double hs = 0.0;
  std::size_t hn = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(o.conveying_holdup_kg[i])) continue;
    const double e = (c.prediction.conveying_holdup_kg[i] - o.conveying_holdup_kg[i]) / final_holdup;
    hs += e * e;
    ++hn;
  }
  c.holdup_rms_relative = hn ? std::sqrt(hs / static_cast<double>(hn)) : not_a_number;
  return c;
}

TransientFit fit_transient(const reduced::ReducedModelParameters& start, const std::vector<std::string>& names,
                           const std::vector<TransientObservation>& observations) {
  if (names.empty()) throw ModelError("fit_transient: no parameters to fit");
  if (observations.empty()) throw ModelError("fit_transient: no observations");
  reduced::ReducedModelParameters trial = start;
  Eigen::VectorXd x0(static_cast<Eigen::Index>(names.size()));
  std::vector<bool> log_scale(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double v = settable_parameter(trial, names[i]);  // InputError with a suggestion when unknown
    log_scale[i] = !is_signed_parameter(names[i]);
    if (log_scale[i] && !(v > 0.0))
      throw InputError("fit_transient: " + names[i], "start value " + format_value(v) + " is not positive",
                       "the fit works on the logarithm of a positive parameter: start from a positive value");
    x0[static_cast<Eigen::Index>(i)] = log_scale[i] ? std::log(v) : v;
  }
  const auto value_of = [&log_scale](std::size_t i, double x) { return log_scale[i] ? std::exp(x) : x; };
  Eigen::Index n_residuals = 0;
  std::vector<double> sd_flow, sd_holdup;
  for (const auto& o : observations) {
    check_observation(o);
    sd_flow.push_back(second_half_scatter(o.mass_flow_kg_s));
    sd_holdup.push_back(second_half_scatter(o.conveying_holdup_kg));
    for (std::size_t i = 0; i < o.mass_flow_kg_s.size(); ++i)
      n_residuals += 1 + (std::isnan(o.conveying_holdup_kg[i]) ? 0 : 1);
  }
  const auto apply = [&](const Eigen::VectorXd& x) {
    reduced::ReducedModelParameters p = start;
    for (std::size_t i = 0; i < names.size(); ++i)
      settable_parameter(p, names[i]) = value_of(i, x[static_cast<Eigen::Index>(i)]);
    return p;
  };
  stats::NonlinearLeastSquaresProblem problem;
  problem.n_residuals = n_residuals;
  problem.parameter_names = names;
  problem.residuals = [&](const Eigen::VectorXd& x) {
    const reduced::ReducedModelParameters p = apply(x);
    Eigen::VectorXd r(n_residuals);
    Eigen::Index k = 0;
    for (std::size_t oi = 0; oi < observations.size(); ++oi) {
      const auto& o = observations[oi];
      TransientPrediction pr;
      try {
        pr = predict_transient(p, o);
      } catch (const Error&) {  // a trial step far outside the model's range (integration failed, invalid value)
        r.setConstant(1e6);   // is rejected by the trust region like any step that raises the sum of squares
        return r;
      }
      for (std::size_t i = 0; i < o.mass_flow_kg_s.size(); ++i) {
        r[k++] = (pr.mass_flow_kg_s[i] - o.mass_flow_kg_s[i]) / sd_flow[oi];
        if (!std::isnan(o.conveying_holdup_kg[i]))
          r[k++] = (pr.conveying_holdup_kg[i] - o.conveying_holdup_kg[i]) / sd_holdup[oi];
      }
    }
    return r;
  };
  // Central differences in log-parameters with a step of 1e-4 (0.01 %): the truncation error is ~1e-8 of the
  // sensitivity, the integration noise (relative 1e-10) ~1e-6 of it. GSL's own forward step (~1e-8) would let that
  // noise dominate the Jacobian of a parameter the data barely see, and report it as identified.
  problem.jacobian = [&](const Eigen::VectorXd& x) {
    constexpr double step = 1e-4;
    Eigen::MatrixXd jac(n_residuals, x.size());
    for (Eigen::Index c = 0; c < x.size(); ++c) {
      Eigen::VectorXd up = x, down = x;
      up[c] += step;
      down[c] -= step;
      jac.col(c) = (problem.residuals(up) - problem.residuals(down)) / (2.0 * step);
    }
    return jac;
  };
  // The start-up constrains eta0 phi_max (steady flow), phi_max (holdup) and tau_in (ramp) jointly, and the sum of
  // squares has more than one valley in (eta0, tau_in): fit from the given start and from starts scaled by 1/2 and 2,
  // keep the lowest RSS among the converged fits.
  stats::NonlinearLeastSquaresResult nls;
  bool have = false;
  for (const double scale : {1.0, 0.5, 2.0}) {
    Eigen::VectorXd start_x = x0;
    for (std::size_t i = 0; i < names.size(); ++i)
      start_x[static_cast<Eigen::Index>(i)] += log_scale[i] ? std::log(scale) : 0.0;  // signed ones start as given
    const stats::NonlinearLeastSquaresResult trial_fit = stats::nonlinear_least_squares(problem, start_x);
    const bool better = !have || (trial_fit.converged && !nls.converged) ||
                        (trial_fit.converged == nls.converged && trial_fit.rss < nls.rss);
    if (better) nls = trial_fit;
    have = true;
  }
  TransientFit fit;
  fit.parameters = apply(nls.x);
  fit.rss = nls.rss;
  fit.degrees_of_freedom = static_cast<long>(n_residuals) - static_cast<long>(names.size());
  fit.converged = nls.converged;
  fit.status = nls.status;
  const double t = fit.degrees_of_freedom > 0 ? stats::t_quantile(0.975, static_cast<double>(fit.degrees_of_freedom))
                                              : not_a_number;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto j = static_cast<Eigen::Index>(i);
    FittedDynamicParameter f;
    f.name = names[i];
    const double se = nls.std_error[j];
    f.value = value_of(i, nls.x[j]);
    f.std_error = log_scale[i] ? f.value * se : se;  // delta method for the log-parameters
    f.ci_low = value_of(i, nls.x[j] - t * se);
    f.ci_high = value_of(i, nls.x[j] + t * se);
    f.identified = std::isfinite(t) && std::abs(f.value) - t * f.std_error > 0.0;
    if (at_range_edge(fit.parameters, names[i])) {
      f.identified = false;  // the interval of a fit pressed against a bound means nothing
      fit.notes.push_back(f.name + " = " + format_value(f.value) +
                          " sits at the edge of its valid range: the runs push it out of the model; not identified");
    } else if (!f.identified) {
      fit.notes.push_back(f.name + " is not identified by these runs (value " + format_value(f.value) +
                          ", 95 % interval of the linearised estimate includes zero): fix it or add runs that move it");
    }
    fit.fitted.push_back(f);
  }
  for (Eigen::Index a = 0; a < nls.correlation.rows(); ++a)
    for (Eigen::Index b = a + 1; b < nls.correlation.cols(); ++b)
      if (std::abs(nls.correlation(a, b)) > 0.95)
        fit.notes.push_back(names[static_cast<std::size_t>(a)] + " and " + names[static_cast<std::size_t>(b)] +
                            " are correlated (r = " + format_value(nls.correlation(a, b)) +
                            "): the runs constrain a combination of them");
  if (fit.degrees_of_freedom > 0 && fit.rss / static_cast<double>(fit.degrees_of_freedom) > 4.0)
    fit.notes.push_back("weighted RSS / dof = " + format_value(fit.rss / static_cast<double>(fit.degrees_of_freedom)) +
                        " > 4: the model misses structure of the transient (its shape, not only its scale)");
  if (!fit.converged) fit.notes.push_back("the fit did not converge: " + fit.status);
  return fit;
}

CardTransientFit refit_card_dynamics(const ReducedModelCard& card, const std::vector<std::string>& names,
                                     const std::vector<DemTransientRun>& runs) {
  if (runs.empty()) throw ModelError("refit_card_dynamics: no runs");
  for (const auto& r : runs)
    if (r.contact_settings != runs.front().contact_settings)
      throw InputError("runs " + runs.front().observation.name + " and " + r.observation.name,
                       "are at different contact points",
                       "refit on runs of one contact point (the contact terms are fitted on the periodic slice)");
  const reduced::ReducedModelParameters start = resolve_card_parameters(card, runs.front().contact_settings);
  std::vector<TransientObservation> observations;
  observations.reserve(runs.size());
  for (const auto& r : runs) observations.push_back(r.observation);
  CardTransientFit out;
  out.fit = fit_transient(start, names, observations);
  out.card = card;
  reduced::ReducedModelParameters resolved = start;
  for (const auto& name : names) {
    const double shift = settable_parameter(out.fit.parameters, name) - settable_parameter(resolved, name);
    settable_parameter(out.card.parameters, name) += shift;
  }
  reduced::validate(out.card.parameters);
  return out;
}

}  // namespace auger::calib

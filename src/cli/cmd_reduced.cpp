// `auger reduced predict|transient|fit`: the reduced screw-throughput model from the command line.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include "auger/calib/model_card.hpp"
#include "auger/calib/reduced_calibration.hpp"
#include "auger/calib/reduced_fit_table.hpp"
#include "auger/core/error.hpp"
#include "auger/core/math.hpp"
#include "auger/core/sha256.hpp"
#include "auger/core/speed_list.hpp"
#include "auger/core/text.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/chart.hpp"
#include "auger/io/csv.hpp"
#include "auger/pipeline/stats_report.hpp"
#include "auger/reduced/simulation.hpp"
#include "auger/reduced/steady_state.hpp"
#include "auger/reduced/transient_metrics.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

using pipeline::fmt;

/// --set NAME=VALUE: a model parameter or one of the card's contact inputs (see calib::resolve_card_parameters).
std::vector<std::pair<std::string, double>> parse_settings(const std::vector<std::string>& sets) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set " + s, "a setting is written NAME=VALUE", "e.g. --set max_fill=0.9");
    double v = 0;
    if (!parse_finite_double(s.substr(eq + 1), v))
      throw InputError("--set " + s, "'" + s.substr(eq + 1) + "' is not a finite number", "e.g. --set " + s.substr(0, eq) + "=0.9");
    out.emplace_back(s.substr(0, eq), v);
  }
  return out;
}

struct ReducedCliOptions {
  std::string card, rpm = "60:140:20", chart, parity_chart, truth, contacts, inputs, out_card, out_dir;
  std::vector<std::string> sets, steps, closures, provenance;
  std::string observe = "flow,fill,velocity,backflow", hold_out;
  double flow_sd_kg_s = 0.005, fill_sd = 0.01;
  double duration_s = 30, interval_s = 0.1;
  bool speed_term = false;
  OutputOptions output;
};

reduced::ReducedModelParameters load_parameters(const ReducedCliOptions& o) {
  const auto card = calib::read_reduced_model_card(o.card);
  try {
    return calib::resolve_card_parameters(card, parse_settings(o.sets));
  } catch (const InputError& e) {
    throw InputError("--set: " + e.where(), e.what_wrong(), e.fix());
  }
}

/// Charts need gnuplot; refuse before computing when they were asked for and cannot be drawn.
void require_charts(const ReducedCliOptions& o) {
  if ((!o.chart.empty() || !o.out_dir.empty()) && !io::chart_renderer_available())
    throw IoError("charts need gnuplot, which is not installed (fix: apt-get install gnuplot-nox)");
}

std::filesystem::path prepare_out_dir(const std::string& dir) {
  std::filesystem::path d(dir);
  std::error_code ec;
  std::filesystem::create_directories(d, ec);
  if (ec) throw IoError("cannot create output directory '" + dir + "': " + ec.message() + " (fix: choose a writable path)");
  return d;
}

/// Cell-centre positions along the screw (m, from the closed hopper end) of a model with these parameters.
std::vector<double> cell_positions_m(const reduced::ReducedModelParameters& p, Eigen::Index cells) {
  const double dx = p.geometry.pitch_m / p.cells_per_pitch;
  std::vector<double> x;
  for (Eigen::Index i = 0; i < cells; ++i) x.push_back((static_cast<double>(i) + 0.5) * dx);
  return x;
}

void run_predict(const ReducedCliOptions& o) {
  require_charts(o);
  const auto p = load_parameters(o);
  const auto speeds = parse_speed_list_rpm(o.rpm);
  io::CsvWriter w({"rpm", "mass_flow_kg_s", "full_fill_capacity_kg_s", "conveying_fill", "axial_velocity_m_s",
                   "mean_residence_time_s", "backflow_kg_s", "froude"});
  io::Json rows = io::Json::array(), profiles = io::Json::array();
  io::XYChart chart{"Reduced model: steady mass flow vs speed", "screw speed (r/min)", "mass flow (kg/s)", {}, {}, false};
  io::XYChart fill_chart{"Reduced model: steady fill along the screw", "position along the screw from the hopper end (m)",
                         "fill (holdup / full-fill cell mass)", {}, {}, false};
  io::Series model{"reduced model", {}, {}, {}, io::SeriesStyle::LinesPoints}, cap{"full-fill capacity rho_b A p n", {}, {}, {}, io::SeriesStyle::Lines};
  std::vector<std::vector<double>> fills;
  std::vector<double> positions;
  for (double rpm : speeds) {
    const auto s = reduced::solve_steady_state(p, rpm);
    const double capacity = reduced::full_fill_capacity_kg_s(p, rpm);
    const double fr = reduced::froude_number(p.geometry, rpm);
    w.row(std::vector<double>{rpm, s.mass_flow_kg_s, capacity, s.conveying_fill, s.axial_velocity_m_s, s.mean_residence_time_s,
                              s.backflow_kg_s, fr});
    rows.push_back({{"rpm", rpm}, {"mass_flow_kg_s", s.mass_flow_kg_s}, {"full_fill_capacity_kg_s", capacity},
                    {"conveying_fill", s.conveying_fill}, {"axial_velocity_m_s", s.axial_velocity_m_s},
                    {"mean_residence_time_s", s.mean_residence_time_s}, {"backflow_kg_s", s.backflow_kg_s}, {"froude", fr}});
    positions = cell_positions_m(p, s.cell_fill.size());
    std::vector<double> fill(s.cell_fill.data(), s.cell_fill.data() + s.cell_fill.size());
    profiles.push_back({{"rpm", rpm}, {"position_m", positions}, {"fill", fill}});
    fill_chart.series.push_back({fmt(rpm) + " r/min", positions, fill, {}, io::SeriesStyle::LinesPoints});
    fills.push_back(fill);
    model.x.push_back(rpm);
    model.y.push_back(s.mass_flow_kg_s);
    cap.x.push_back(rpm);
    cap.y.push_back(capacity);
  }
  chart.series = {model, cap};
  fill_chart.lines.push_back({p.geometry.feed_length_m, "end of the feed section", false});
  if (!o.chart.empty()) io::render_png(chart, o.chart);
  const io::Json json{{"card", o.card}, {"predictions", rows}, {"fill_profile", profiles}};
  if (!o.out_dir.empty()) {
    const auto d = prepare_out_dir(o.out_dir);
    w.write(d / "predictions.csv");
    std::vector<std::string> header{"cell", "position_m"};
    for (double rpm : speeds) header.push_back("fill_at_" + fmt(rpm) + "_rpm");
    io::CsvWriter fw(header);
    for (std::size_t i = 0; i < positions.size(); ++i) {
      std::vector<double> row{static_cast<double>(i + 1), positions[i]};
      for (const auto& f : fills) row.push_back(f[i]);
      fw.row(row);
    }
    fw.write(d / "fill_profile.csv");
    io::write_file_atomic(d / "predictions.json", io::to_json_text(json));
    io::render_png(chart, d / "mass_flow_vs_speed.png");
    io::render_png(fill_chart, d / "fill_profile.png");
  }
  emit(o.output, w.str(), json);
}

void run_transient(const ReducedCliOptions& o) {
  require_charts(o);
  const auto p = load_parameters(o);
  reduced::SpeedSchedule schedule;
  const auto first = parse_speed_list_rpm(o.rpm);
  if (first.size() != 1) throw InputError("--rpm " + o.rpm, "a transient starts at one speed", "e.g. --rpm 100 --step 20:140");
  schedule.start_times_s = {0.0};
  schedule.speeds_rpm = {first.front()};
  for (const auto& s : o.steps) {
    const auto c = s.find(':');
    double t = 0, rpm = 0;
    if (c == std::string::npos || !parse_finite_double(s.substr(0, c), t) || !parse_finite_double(s.substr(c + 1), rpm))
      throw InputError("--step " + s, "a speed step is written TIME_S:RPM with two numbers", "e.g. --step 20:140");
    schedule.start_times_s.push_back(t);
    schedule.speeds_rpm.push_back(rpm);
  }
  schedule.validate();
  reduced::SimulationOptions opt;
  opt.end_time_s = o.duration_s;
  opt.output_interval_s = o.interval_s;
  const auto tr = reduced::simulate(p, schedule, opt);
  io::CsvWriter w({"time_s", "rpm", "outflow_kg_s", "intake_kg_s", "holdup_kg", "inserted_kg", "discharged_kg"});
  for (std::size_t i = 0; i < tr.time_s.size(); ++i)
    w.row(std::vector<double>{tr.time_s[i], tr.speed_rpm[i], tr.outflow_kg_s[i], tr.intake_kg_s[i], tr.holdup_kg[i],
                              tr.inserted_kg[i], tr.discharged_kg[i]});
  io::Json j{{"card", o.card}, {"time_s", tr.time_s}, {"rpm", tr.speed_rpm}, {"outflow_kg_s", tr.outflow_kg_s},
             {"intake_kg_s", tr.intake_kg_s}, {"holdup_kg", tr.holdup_kg}};
  io::Json steady = io::Json::array();
  for (double t : tr.steady_state_time_s) steady.push_back(io::json_number(t));
  j["steady_state_time_s"] = steady;
  // Time scales per segment (start-up, then each step) beside the plug transit time of the conveyor modelled.
  io::Json scales = io::Json::array();
  io::CsvWriter sw({"start_time_s", "rpm", "initial_outflow_kg_s", "final_outflow_kg_s", "half_change_time_s",
                    "settling_time_s", "plug_transit_time_s"});
  for (const auto& s : reduced::transient_time_scales(p.geometry, schedule, tr)) {
    scales.push_back({{"start_time_s", s.start_time_s},
                      {"rpm", s.speed_rpm},
                      {"initial_outflow_kg_s", s.initial_outflow_kg_s},
                      {"final_outflow_kg_s", s.final_outflow_kg_s},
                      {"half_change_time_s", io::json_number(s.half_change_time_s)},
                      {"settling_time_s", io::json_number(s.settling_time_s)},
                      {"plug_transit_time_s", io::json_number(s.plug_transit_time_s)}});
    sw.row(std::vector<double>{s.start_time_s, s.speed_rpm, s.initial_outflow_kg_s, s.final_outflow_kg_s,
                               s.half_change_time_s, s.settling_time_s, s.plug_transit_time_s});
  }
  j["time_scales"] = scales;
  // Fill along the screw at a few times (quarters of the run and the end): the front advancing from the hopper.
  const reduced::CompartmentModel model(p, schedule);
  const auto positions = cell_positions_m(p, model.cell_count());
  io::XYChart fill_chart{"Reduced model: fill along the screw during the transient",
                         "position along the screw from the hopper end (m)", "fill (holdup / full-fill cell mass)", {}, {}, false};
  fill_chart.lines.push_back({p.geometry.feed_length_m, "end of the feed section", false});
  std::vector<std::string> header{"cell", "position_m"};
  std::vector<std::vector<double>> snapshots;
  io::Json profiles = io::Json::array();
  if (!tr.time_s.empty()) {
    std::vector<std::size_t> picks;
    for (int q = 1; q <= 4; ++q) {
      const double target = o.duration_s * q / 4.0;
      std::size_t best = 0;
      for (std::size_t i = 0; i < tr.time_s.size(); ++i)
        if (std::abs(tr.time_s[i] - target) < std::abs(tr.time_s[best] - target)) best = i;
      if (picks.empty() || picks.back() != best) picks.push_back(best);
    }
    for (std::size_t i : picks) {
      const double t = tr.time_s[i];
      const double capacity = model.cell_capacity_kg(schedule.speed_rpm_at(t));
      std::vector<double> fill;
      for (Eigen::Index c = 0; c < model.cell_count(); ++c) fill.push_back(tr.states[i][model.cell_index(c)] / capacity);
      header.push_back("fill_at_" + fmt(t) + "_s");
      profiles.push_back({{"time_s", t}, {"position_m", positions}, {"fill", fill}});
      fill_chart.series.push_back({"t = " + fmt(t) + " s", positions, fill, {}, io::SeriesStyle::LinesPoints});
      snapshots.push_back(fill);
    }
  }
  j["fill_profile"] = profiles;
  io::XYChart c{"Reduced model: discharge mass flow (start-up and speed steps)", "time (s)", "mass flow (kg/s)", {}, {}, false};
  c.series.push_back({"discharge", tr.time_s, tr.outflow_kg_s, {}, io::SeriesStyle::Lines});
  c.series.push_back({"intake from the hopper", tr.time_s, tr.intake_kg_s, {}, io::SeriesStyle::Lines});
  if (!o.chart.empty()) io::render_png(c, o.chart);
  if (!o.out_dir.empty()) {
    const auto d = prepare_out_dir(o.out_dir);
    w.write(d / "transient.csv");
    io::CsvWriter fw(header);
    for (std::size_t i = 0; i < positions.size(); ++i) {
      std::vector<double> row{static_cast<double>(i + 1), positions[i]};
      for (const auto& f : snapshots) row.push_back(f[i]);
      fw.row(row);
    }
    fw.write(d / "fill_profile.csv");
    sw.write(d / "time_scales.csv");
    io::write_file_atomic(d / "transient.json", io::to_json_text(j));
    io::render_png(c, d / "start_up.png");
    io::render_png(fill_chart, d / "fill_profile.png");
  }
  emit(o.output, w.str(), j);
}

/// Value of a column in a CSV cell that may be empty (DEM records write null as an empty cell): NaN then.
std::vector<double> optional_numeric_column(const io::CsvTable& table, const char* name, std::size_t rows) {
  std::vector<double> out(rows, std::nan(""));
  if (!table.has_column(name)) return out;
  const std::size_t c = table.column_index(name);
  for (std::size_t r = 0; r < rows; ++r) {
    const std::string& cell = table.rows[r][c];
    if (cell.empty()) continue;
    if (!parse_finite_double(cell, out[r]))
      throw InputError(table.cell_location(r, c), "'" + cell + "' is not a number", "write a number or leave the cell empty");
  }
  return out;
}

void run_fit(const ReducedCliOptions& o) {
  const auto table = io::read_csv(o.truth);
  const std::size_t n_rows = table.n_rows();
  calib::ReducedFitSpec spec;
  if (!o.card.empty()) spec.base = calib::read_reduced_model_card(o.card).parameters;
  spec.closures = o.closures;
  spec.contacts = split_list(o.contacts);
  spec.inputs = split_list(o.inputs);
  spec.speed_term = o.speed_term;
  spec.observe = split_list(o.observe);
  spec.flow_sd_kg_s = o.flow_sd_kg_s;
  spec.fill_sd = o.fill_sd;
  for (const auto& r : split_list(o.hold_out)) {
    double v = 0;
    if (!parse_finite_double(r, v) || v < 1 || v > static_cast<double>(n_rows) || v != std::floor(v))
      throw InputError("--hold-out " + o.hold_out, "'" + r + "' is not a data-row number 1.." + std::to_string(n_rows),
                       "list 1-based row numbers of the truth table, e.g. --hold-out 2,7");
    spec.hold_out_rows.push_back(static_cast<std::size_t>(v));
  }
  calib::TruthTableColumns columns;
  columns.rows = n_rows;
  columns.has = [&](const std::string& name) { return table.has_column(name); };
  columns.required = [&](const std::string& name) { return table.numeric_column(name); };
  columns.optional = [&](const std::string& name) { return optional_numeric_column(table, name.c_str(), n_rows); };
  const auto problem = calib::make_reduced_fit_problem(columns, spec);
  const auto& contact_names = problem.contact_names;
  const auto& dem = problem.fitted;
  const auto& holdout = problem.held_out;
  const auto& fitted_rows = problem.fitted_rows;
  const auto& held_rows = problem.held_out_rows;
  std::vector<bool> held_out(n_rows, false);
  for (std::size_t r : held_rows) held_out[r - 1] = true;
  const auto rpm = table.numeric_column("rpm");
  const auto q = table.numeric_column("mass_flow_kg_s");
  std::vector<std::vector<double>> contacts;
  contacts.reserve(contact_names.size());
  for (const auto& c : contact_names) contacts.push_back(table.numeric_column(c));
  const auto result = calib::calibrate_reduced_model(dem, problem.setup);
  calib::ReducedModelCard card = calib::card_from_calibration(result, contact_names);
  card.name = o.out_card.empty() ? "fitted" : std::filesystem::path(o.out_card).stem().string();
  calib::attach_fit_uncertainty(card, result);

  // Held-out prediction error (the 3 % check), with the card's own resolver (what users run).
  io::Json held = io::Json::array();
  double max_abs_error = 0;
  std::string held_text;
  for (std::size_t k = 0; k < holdout.rows.size(); ++k) {
    const auto& ob = holdout.rows[k];
    std::vector<std::pair<std::string, double>> settings;
    for (std::size_t j = 0; j < contact_names.size(); ++j) settings.emplace_back(contact_names[j], ob.contact_parameters[j]);
    const double predicted = reduced::predict_steady_mass_flow(calib::resolve_card_parameters(card, settings), ob.speed_rpm);
    const double error = (predicted - ob.mass_flow_kg_s) / ob.mass_flow_kg_s;
    max_abs_error = std::max(max_abs_error, std::abs(error));
    held.push_back({{"row", held_rows[k]}, {"rpm", ob.speed_rpm}, {"dem_mass_flow_kg_s", ob.mass_flow_kg_s},
                    {"predicted_mass_flow_kg_s", predicted}, {"relative_error", error}});
    held_text += (held_text.empty() ? "" : "; ") + std::string("row ") + std::to_string(held_rows[k]) + " (" + fmt(ob.speed_rpm) +
                 " r/min): " + fmt(100 * error) + " %";
  }

  // The same prediction for the fitted rows (their residuals; the parity chart's points).
  io::Json fitted_json = io::Json::array();
  std::vector<double> fitted_dem, fitted_predicted;
  for (std::size_t k = 0; k < dem.rows.size(); ++k) {
    const auto& ob = dem.rows[k];
    std::vector<std::pair<std::string, double>> settings;
    for (std::size_t j = 0; j < contact_names.size(); ++j) settings.emplace_back(contact_names[j], ob.contact_parameters[j]);
    const double predicted = reduced::predict_steady_mass_flow(calib::resolve_card_parameters(card, settings), ob.speed_rpm);
    fitted_dem.push_back(ob.mass_flow_kg_s);
    fitted_predicted.push_back(predicted);
    fitted_json.push_back({{"row", fitted_rows[k]}, {"rpm", ob.speed_rpm}, {"dem_mass_flow_kg_s", ob.mass_flow_kg_s},
                           {"predicted_mass_flow_kg_s", predicted},
                           {"relative_error", (predicted - ob.mass_flow_kg_s) / ob.mass_flow_kg_s}});
  }

  card.provenance.source = o.truth;
  card.provenance.method = "auger reduced fit: calibrate_reduced_model (weighted nonlinear least squares on the steady "
                           "state), closures";
  for (const auto& c : result.setup.closures) {
    card.provenance.method += " " + calib::to_string(c.parameter) + (c.speed_term ? "(speed" : "(");
    for (std::size_t j : c.contact_terms) card.provenance.method += (c.speed_term || j != c.contact_terms.front() ? "," : "") + contact_names[j];
    for (std::size_t j : c.square_terms) card.provenance.method += "," + contact_names[j] + "^2";
    for (const auto& [j, l] : c.product_terms) card.provenance.method += "," + contact_names[j] + "*" + contact_names[l];
    for (std::size_t j : c.cube_terms) card.provenance.method += "," + contact_names[j] + "^3";
    for (std::size_t j : c.speed_contact_terms) card.provenance.method += ",speed*" + contact_names[j];
    card.provenance.method += ")";
  }
  card.provenance.notes = format_calibration_report(result);
  card.provenance.truth_table = o.truth;
  card.provenance.truth_sha256 = sha256_hex(io::read_file(o.truth));
  std::string fitted_text;
  for (std::size_t r : fitted_rows) fitted_text += (fitted_text.empty() ? "rows " : ",") + std::to_string(r);
  card.provenance.fitted_runs = fitted_text;
  card.provenance.held_out_runs = held_text.empty() ? "" : held_text + "; max |error| " + fmt(100 * max_abs_error) + " %";
  for (const auto& kv : o.provenance) {
    const auto eq = kv.find('=');
    const std::string key = eq == std::string::npos ? kv : kv.substr(0, eq);
    std::string* field = key == "code_version" ? &card.provenance.code_version
                         : key == "code_commit" ? &card.provenance.code_commit
                         : key == "dem_cases"   ? &card.provenance.dem_cases
                         : key == "date"        ? &card.provenance.date
                         : key == "source"      ? &card.provenance.source
                                                : nullptr;
    if (eq == std::string::npos || field == nullptr)
      throw InputError("--provenance " + kv, "written KEY=VALUE with KEY one of code_version, code_commit, dem_cases, date, source",
                       "e.g. --provenance code_commit=abc123");
    *field = kv.substr(eq + 1);
  }
  if (!o.out_card.empty()) calib::write_reduced_model_card(card, o.out_card);
  if (!o.chart.empty()) {
    // DEM points (95 % CI bars where the table has mass_flow_ci_kg_s), fitted and held out apart, and the model
    // curve for every distinct contact point of the table over the table's speed range.
    if (!io::chart_renderer_available())
      throw IoError("charts need gnuplot, which is not installed (fix: apt-get install gnuplot-nox, or drop --chart)");
    const auto ci = optional_numeric_column(table, "mass_flow_ci_kg_s", n_rows);
    io::XYChart chart{"Steady mass flow: DEM truth and the calibrated reduced model", "screw speed (r/min)",
                      "mass flow (kg/s)", {}, {}, false};
    io::Series fit_points{"DEM runs in the fit (95 % CI)", {}, {}, {}, io::SeriesStyle::ErrorBars};
    io::Series held_points{"DEM runs held out (95 % CI)", {}, {}, {}, io::SeriesStyle::ErrorBars};
    std::vector<std::vector<double>> points;
    for (std::size_t i = 0; i < n_rows; ++i) {
      io::Series& target = held_out[i] ? held_points : fit_points;
      target.x.push_back(rpm[i]);
      target.y.push_back(q[i]);
      target.y_error.push_back(std::isfinite(ci[i]) ? ci[i] : 0.0);
      std::vector<double> point;
      point.reserve(contacts.size());
      for (const auto& c : contacts) point.push_back(c[i]);
      if (std::find(points.begin(), points.end(), point) == points.end()) points.push_back(point);
    }
    const double lo = *std::min_element(rpm.begin(), rpm.end()), hi = *std::max_element(rpm.begin(), rpm.end());
    for (const auto& point : points) {
      std::vector<std::pair<std::string, double>> settings;
      std::string label = "reduced model";
      for (std::size_t j = 0; j < contact_names.size(); ++j) {
        settings.emplace_back(contact_names[j], point[j]);
        label += (j == 0 ? ": " : ", ") + contact_names[j] + " " + fmt(point[j]);
      }
      const auto p = calib::resolve_card_parameters(card, settings);
      io::Series curve{label, {}, {}, {}, io::SeriesStyle::Lines};
      for (int k = 0; k <= 40; ++k) {
        const double n = lo + (hi - lo) * k / 40.0;
        if (!(n > 0)) continue;
        curve.x.push_back(n);
        curve.y.push_back(reduced::predict_steady_mass_flow(p, n));
      }
      chart.series.push_back(curve);
    }
    chart.series.push_back(fit_points);
    if (!held_points.x.empty()) chart.series.push_back(held_points);
    io::render_png(chart, o.chart);
  }
  if (!o.parity_chart.empty()) {
    // Predicted against DEM for every row, fitted and held out apart (equal axes draw the line y = x).
    if (!io::chart_renderer_available())
      throw IoError("charts need gnuplot, which is not installed (fix: apt-get install gnuplot-nox, or drop --parity-chart)");
    io::XYChart parity{"Reduced model against the DEM truth (steady mass flow)", "DEM mass flow (kg/s)",
                       "reduced-model mass flow (kg/s)", {}, {}, true};
    io::Series fit_points{"DEM runs in the fit", fitted_dem, fitted_predicted, {}, io::SeriesStyle::Points};
    io::Series held_points{"DEM runs held out", {}, {}, {}, io::SeriesStyle::Points};
    for (const auto& h : held) {
      held_points.x.push_back(h["dem_mass_flow_kg_s"].get<double>());
      held_points.y.push_back(h["predicted_mass_flow_kg_s"].get<double>());
    }
    parity.series.push_back(fit_points);
    if (!held_points.x.empty()) parity.series.push_back(held_points);
    io::render_png(parity, o.parity_chart);
  }
  io::Json coefs = io::Json::array();
  for (const auto& c : result.coefficients)
    coefs.push_back({{"name", c.name}, {"estimate", c.estimate}, {"std_error", c.std_error}, {"ci", {c.ci_low, c.ci_high}},
                     {"identified", c.identified}});
  std::string text = calib::format_calibration_report(result);
  if (!held_text.empty()) text += "\nHeld-out runs: " + card.provenance.held_out_runs + "\n";
  emit(o.output, text,
       io::Json{{"coefficients", coefs}, {"condition_number", result.condition_number}, {"rss", result.rss},
                {"degrees_of_freedom", result.degrees_of_freedom}, {"converged", result.converged},
                {"findings", result.findings}, {"card", o.out_card}, {"fitted", fitted_json}, {"held_out", held},
                {"held_out_max_abs_relative_error", held.empty() ? io::Json(nullptr) : io::Json(max_abs_error)}});
}

const CommandRegistrar reg(40, [](CLI::App& app) {
  CLI::App* red = subcommand_group(app, "reduced", "Reduced screw-throughput model: steady predictions, transients, calibration from DEM tables");
  {
    auto o = std::make_shared<ReducedCliOptions>();
    CLI::App* cmd = red->add_subcommand("predict", "Steady mass flow (and fill, residence time, back-flow) at each speed");
    cmd->add_option("card", o->card, "reduced-model card (e.g. models/reduced/wheat_flour_default.toml)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--rpm", o->rpm,
                    "speeds [r/min]: a list 60,80,100, a range START:STOP:STEP such as 60:140:20, or both")
        ->capture_default_str();
    cmd->add_option("--set", o->sets, "override a model parameter or set a contact input of a calibrated card, NAME=VALUE (repeat)");
    cmd->add_option("--chart", o->chart, "also draw mass flow vs speed to this PNG");
    cmd->add_option("--out", o->out_dir, "also write predictions.csv/.json, fill_profile.csv (fill per cell and speed) and the "
                                         "charts mass_flow_vs_speed.png, fill_profile.png into this directory");
    cmd->add_option("--format", o->output.format, "text (CSV) or json on standard output")
        ->check(CLI::IsMember({"text", "json"}))->capture_default_str();
    cmd->callback([o] { run_predict(*o); });
  }
  {
    auto o = std::make_shared<ReducedCliOptions>();
    o->rpm = "100";
    CLI::App* cmd = red->add_subcommand("transient", "Start-up of an empty screw and speed steps (CVODE BDF)");
    cmd->add_option("card", o->card, "reduced-model card")->required()->check(CLI::ExistingFile);
    cmd->add_option("--rpm", o->rpm, "starting speed, r/min")->capture_default_str();
    cmd->add_option("--step", o->steps, "speed step TIME_S:RPM (repeat)");
    cmd->add_option("--duration", o->duration_s, "simulated time, s")->check(CLI::Range(1e-3, 1e6))->capture_default_str();
    cmd->add_option("--interval", o->interval_s, "output interval, s")->check(CLI::Range(1e-4, 1e4))->capture_default_str();
    cmd->add_option("--set", o->sets, "override a model parameter or set a contact input of a calibrated card, NAME=VALUE (repeat)");
    cmd->add_option("--chart", o->chart, "also draw the outflow and intake to this PNG");
    cmd->add_option("--out", o->out_dir, "also write transient.csv/.json, fill_profile.csv (fill per cell at quarter times) "
                                         "and the charts start_up.png, fill_profile.png into this directory");
    cmd->add_option("--format", o->output.format, "text (CSV) or json on standard output")
        ->check(CLI::IsMember({"text", "json"}))->capture_default_str();
    cmd->callback([o] { run_transient(*o); });
  }
  {
    auto o = std::make_shared<ReducedCliOptions>();
    CLI::App* cmd = red->add_subcommand("fit", "Calibrate the model on a table of averaged DEM runs and write a model card");
    cmd->add_option("truth", o->truth, "CSV: rpm, mass_flow_kg_s [, fill_ratio, axial_velocity_m_s, backflow_kg_s, contact columns]")
        ->required()->check(CLI::ExistingFile);
    cmd->add_option("--out", o->out_card, "model card to write")->required();
    cmd->add_option("--base", o->card, "card with the fixed parameters (geometry, density, options); default: built-in defaults");
    cmd->add_option("--contacts", o->contacts, "contact-parameter columns the efficiency depends on, comma-separated");
    cmd->add_option("--inputs", o->inputs,
                    "contact-parameter columns that become card inputs without a term (the card is flat in them), "
                    "comma-separated; e.g. the terms a fit did not identify, so a campaign can still vary them");
    cmd->add_flag("--speed-term", o->speed_term, "let the efficiency depend linearly on speed");
    cmd->add_option("--closure", o->closures,
                    "PARAM[:speed][:CONTACT,...]: fit PARAM as base + speed term + contact terms (repeat; replaces "
                    "--contacts/--speed-term), e.g. volumetric_efficiency:speed:friction_pp,friction_pw; CONTACT^2 adds a square term, CONTACT^3 a cube term, A*B an interaction, speed*CONTACT a speed x contact "
                    "interaction (with :speed:)");
    cmd->add_option("--observe", o->observe, "observables fitted, from flow,fill,velocity,backflow")->capture_default_str();
    cmd->add_option("--flow-sd", o->flow_sd_kg_s, "standard deviation of a run's mass flow (weight), kg/s")
        ->check(CLI::PositiveNumber)->capture_default_str();
    cmd->add_option("--fill-sd", o->fill_sd, "standard deviation of a run's fill (weight)")->check(CLI::PositiveNumber)->capture_default_str();
    cmd->add_option("--hold-out", o->hold_out, "1-based data rows kept out of the fit; their prediction error is reported");
    cmd->add_option("--provenance", o->provenance, "KEY=VALUE recorded in the card (code_version, code_commit, dem_cases, date, source)");
    cmd->add_option("--chart", o->chart, "draw mass flow vs speed to this PNG: DEM points with CIs, model curve per contact point");
    cmd->add_option("--parity-chart", o->parity_chart,
                    "draw reduced-model against DEM mass flow (every row, fitted and held out, line y = x) to this PNG; "
                    "the points are the JSON's fitted and held_out arrays");
    cmd->add_option("--format", o->output.format, "report format")->check(CLI::IsMember({"text", "json"}))->capture_default_str();
    cmd->callback([o] { run_fit(*o); });
  }
});

}  // namespace

}  // namespace auger::cli

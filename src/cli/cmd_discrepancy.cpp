// `auger discrepancy DATA.csv --baseline-column NAME | --model CARD`: where the simulation cannot be trusted, and why.
// Fits the baseline with the allowed freedom, checks its residuals, fits the mechanism library, gives one of four
// verdicts (none, explained, ambiguous, unexplained: docs/discrepancy.md) and writes a report directory (summary.md,
// CSV/JSON tables, PNG charts).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "auger/calib/discrepancy.hpp"
#include "auger/calib/discrepancy_model.hpp"
#include "auger/calib/discrepancy_synth.hpp"
#include "auger/calib/model_card.hpp"
#include "auger/core/error.hpp"
#include "auger/core/speed_list.hpp"
#include "auger/core/text.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/chart.hpp"
#include "auger/io/csv.hpp"
#include "auger/pipeline/discrepancy_report.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

namespace fs = std::filesystem;
using io::Json;
using io::json_number;

struct DiscrepancyCliOptions {
  std::string data;
  std::string baseline_column;
  std::string model_card;
  std::string freedom = "none";
  std::string mechanisms;
  std::string out;
  std::string format = "text";
  double alpha = 0.01;
  double min_delta_aicc = 4.0;
  double flight_radius_m = 0.06;
  double reference_speed_rpm = 100.0;
  double speed_tolerance_rpm = 1e-6;
  bool no_charts = false;
};

std::string fmt(double v, int significant = 4) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream s;
  s.precision(significant);
  s << v;
  return s.str();
}

/// Every column of the CSV parsed as numbers; required columns must parse (located InputError), others that do not
/// parse are dropped with a note (they cannot be covariates).
std::vector<calib::NamedColumn> read_columns(const io::CsvTable& table, const std::vector<std::string>& required,
                                             std::vector<std::string>& notes) {
  for (const auto& r : required) (void)table.column_index(r);  // "did you mean" for a missing column
  std::vector<calib::NamedColumn> cols;
  for (const auto& name : table.header) {
    const bool needed = std::find(required.begin(), required.end(), name) != required.end() ||
                        name == calib::std_column || name == calib::time_column || name == calib::hopper_level_column ||
                        name == calib::moisture_column;
    if (needed) {
      cols.push_back({name, table.numeric_column(name)});
      continue;
    }
    try {
      cols.push_back({name, table.numeric_column(name)});
    } catch (const InputError& e) {
      notes.push_back("column '" + name + "' is not numeric and is not used as a covariate (" + e.what_wrong() + ")");
    }
  }
  return cols;
}

std::string markdown(const calib::DiscrepancyReport& r, const calib::MeasuredData& d, const std::vector<std::string>& notes,
                     const calib::EmbeddedMechanismFit* embedded, const std::vector<std::string>& charts) {
  std::ostringstream m;
  const auto& ch = r.chosen_candidate();
  m << "# Discrepancy analysis: " << r.source << "\n\n";
  m << "Baseline: `" << r.baseline_name << "`, calibration freedom `" << calib::to_string(r.freedom) << "`; " << r.n << " rows at "
    << r.speed_levels << " speeds (" << fmt(d.speed_rpm.minCoeff()) << "–" << fmt(d.speed_rpm.maxCoeff()) << " r/min)"
    << (r.replicates ? ", with replicates" : ", no replicates") << ". Leave-one-out scheme: " << r.loo_scheme << ".\n\n";
  m << "## Findings\n\n";
  for (const auto& s : r.summary) m << "- " << s << "\n";
  m << "\n## Where the baseline cannot be trusted\n\n";
  for (const auto& p : r.before.patterns) m << "- " << p << "\n";
  m << "\n## Candidate mechanisms\n\nSelection rule: " << r.threshold << ".\n\n";
  m << "| mechanism | k | RSS (kg/s)² | AICc | ΔAICc | LOO RMSE (kg/s) | F | p | chosen |\n|---|---:|---:|---:|---:|---:|---:|---:|:---:|\n";
  for (const auto& c : r.candidates) {
    if (!c.applicable) {
      m << "| " << c.name << " | " << c.k << " | – | – | – | – | – | – | not applicable: " << c.not_applicable_reason << " |\n";
      continue;
    }
    m << "| " << c.name << " | " << c.k << " | " << fmt(c.rss) << " | " << fmt(c.aicc) << " | " << fmt(c.delta_aicc, 3) << " | "
      << fmt(c.loo_rmse) << " | " << (c.f_test.available ? fmt(c.f_test.statistic) : "–") << " | "
      << (c.f_test.available ? fmt(c.f_test.p_value, 2) : "–") << " | " << (c.chosen ? "**yes**" : (c.passes_threshold ? "passes" : "")) << " |\n";
  }
  m << "\n";
  for (const auto& c : r.candidates)
    if (c.applicable && c.name != "none") m << "- **" << c.name << "** — " << c.explanation << ". Fit: " << c.reading << ".\n";
  m << "\n## Verdict: " << calib::to_string(r.verdict);
  if (r.verdict == calib::Verdict::explained) m << " by " << ch.name;
  if (r.verdict == calib::Verdict::ambiguous) {
    m << " between";
    for (std::size_t i = 0; i < r.ambiguous_with.size(); ++i) m << (i ? ", " : " ") << r.ambiguous_with[i];
  }
  m << "\n\n";
  if (r.verdict == calib::Verdict::ambiguous) m << "To separate them: " << r.separating_measurement << ".\n\n";
  if (r.verdict == calib::Verdict::unexplained) {
    m << "What is wrong: " << r.what_is_wrong << ".\n\n";
    if (r.gp.available) {
      m << "Non-parametric discrepancy (" << r.gp.note << "): " << r.loo_scheme << " RMSE " << fmt(r.gp.baseline_loo_rmse) << " -> "
        << fmt(r.gp.loo_rmse) << " kg/s.\n\n| rpm | baseline (kg/s) | corrected (kg/s) | 95 % CI | 95 % for a new run |\n|---:|---:|---:|---|---|\n";
      for (const auto& l : r.gp.levels)
        m << "| " << fmt(l.speed_rpm) << " | " << fmt(l.baseline_kg_s) << " | " << fmt(l.corrected_kg_s) << " | " << fmt(l.ci95_low)
          << " to " << fmt(l.ci95_high) << " | " << fmt(l.prediction95_low) << " to " << fmt(l.prediction95_high) << " |\n";
      m << "\n";
    }
  }
  if (!ch.parameters.empty()) {
    m << "| parameter | estimate | std. error | 95 % CI |\n|---|---:|---:|---|\n";
    for (const auto& p : ch.parameters)
      m << "| " << p.name << " (" << p.unit << ") | " << fmt(p.estimate) << " | " << fmt(p.std_error, 2) << " | " << fmt(p.ci_low)
        << " to " << fmt(p.ci_high) << " |\n";
    m << "\n";
  }
  m << "Leave-one-out RMSE: " << fmt(r.baseline.loo_rmse) << " kg/s before, " << fmt(ch.loo_rmse) << " kg/s after.\n\n";
  m << "Residual patterns after: \n\n";
  for (const auto& p : r.after.patterns) m << "- " << p << "\n";
  if (embedded) {
    m << "\n## Built into the reduced model\n\n" << embedded->note << "\n\n";
    if (embedded->available) {
      m << "RMSE " << fmt(embedded->rmse) << " kg/s, " << r.loo_scheme << " RMSE " << fmt(embedded->loo_rmse) << " kg/s (baseline "
        << fmt(r.baseline.loo_rmse) << " kg/s), AICc " << fmt(embedded->aicc) << ".\n\n| parameter | estimate | 95 % CI |\n|---|---:|---|\n";
      for (const auto& p : embedded->estimates)
        m << "| " << p.name << " (" << p.unit << ") | " << fmt(p.estimate) << " | " << fmt(p.ci_low) << " to " << fmt(p.ci_high) << " |\n";
    }
  }
  m << "\n## Diagnostics (before → after)\n\n| test | before | after |\n|---|---|---|\n";
  const auto row = [&](const std::string& name, const std::string& b, const std::string& a) { m << "| " << name << " | " << b << " | " << a << " |\n"; };
  const auto ft = [](const calib::FTestResult& f) { return f.available ? "stat " + fmt(f.statistic) + ", p " + fmt(f.p_value, 2) : "n/a (" + f.note + ")"; };
  row("bias (kg/s)", fmt(r.before.bias) + ", p " + fmt(r.before.bias_p, 2), fmt(r.after.bias) + ", p " + fmt(r.after.bias_p, 2));
  row("trend with speed", "r " + fmt(r.before.speed_trend.r, 2) + ", p " + fmt(r.before.speed_trend.p_value, 2),
      "r " + fmt(r.after.speed_trend.r, 2) + ", p " + fmt(r.after.speed_trend.p_value, 2));
  row("curvature with speed (p)", fmt(r.before.curvature_p, 2), fmt(r.after.curvature_p, 2));
  row("runs test (signs by speed)", std::to_string(r.before.runs.runs) + " runs, p " + fmt(r.before.runs.p_value, 2),
      std::to_string(r.after.runs.runs) + " runs, p " + fmt(r.after.runs.p_value, 2));
  row("Durbin–Watson (" + r.before.durbin_watson_order + ")", "d " + fmt(r.before.durbin_watson.statistic, 3) + ", p " + fmt(r.before.durbin_watson.p_value, 2),
      "d " + fmt(r.after.durbin_watson.statistic, 3) + ", p " + fmt(r.after.durbin_watson.p_value, 2));
  row("lack of fit vs pure error", ft(r.before.lack_of_fit), ft(r.after.lack_of_fit));
  row("Breusch–Pagan (speed)", ft(r.before.breusch_pagan), ft(r.after.breusch_pagan));
  row("Levene (speed levels)", ft(r.before.levene), ft(r.after.levene));
  for (std::size_t i = 0; i < r.before.covariates.size(); ++i)
    row("residual vs " + r.before.covariates[i].name, "r " + fmt(r.before.covariates[i].trend.r, 2) + ", p " + fmt(r.before.covariates[i].trend.p_value, 2),
        "r " + fmt(r.after.covariates[i].trend.r, 2) + ", p " + fmt(r.after.covariates[i].trend.p_value, 2));
  if (!notes.empty()) {
    m << "\n## Notes\n\n";
    for (const auto& n : notes) m << "- " << n << "\n";
  }
  m << "\n## Files\n\n- `residuals.csv`: per row, predictions and residuals before/after (and leave-one-out)\n"
       "- `candidates.csv`, `parameters.csv`, `diagnostics.csv`, `report.json`\n";
  for (const auto& c : charts) m << "- `" << c << "`\n";
  m << "\nMethod and mechanisms: docs/discrepancy.md.\n";
  return m.str();
}

void write_report_dir(const fs::path& dir, const calib::DiscrepancyReport& r, const calib::MeasuredData& d, const Json& j,
                      const std::vector<std::string>& notes, const calib::EmbeddedMechanismFit* embedded, bool charts) {
  io::ensure_writable_directory(dir);
  const auto& ch = r.chosen_candidate();
  {
    std::vector<std::string> h{"row", "rpm", "measured_kg_s", "baseline_kg_s", "predicted_before_kg_s", "predicted_after_kg_s",
                               "residual_before_kg_s", "residual_after_kg_s", "loo_residual_before_kg_s", "loo_residual_after_kg_s"};
    for (const auto& c : d.covariates) h.push_back(c.name);
    io::CsvWriter w(h);
    for (std::size_t i = 0; i < d.size(); ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      std::vector<double> v{static_cast<double>(i + 1), d.speed_rpm(ii), d.mass_flow_kg_s(ii), d.baseline_kg_s(ii), r.baseline.predicted(ii),
                            ch.predicted(ii), r.before.residuals(ii), r.after.residuals(ii),
                            d.mass_flow_kg_s(ii) - r.baseline.loo_predicted(ii), d.mass_flow_kg_s(ii) - ch.loo_predicted(ii)};
      for (const auto& c : d.covariates) v.push_back(c.values[i]);
      w.row(v);
    }
    w.write(dir / "residuals.csv");
  }
  {
    io::CsvWriter w({"mechanism", "applicable", "k", "rss", "aicc", "delta_aicc", "loo_rmse_kg_s", "f", "p", "passes_threshold", "chosen", "note"});
    for (const auto& c : r.candidates) {
      const auto num = [&](double v, bool ok) { return ok ? io::format_double(v) : std::string(); };
      w.row({c.name, c.applicable ? "true" : "false", std::to_string(c.k), num(c.rss, c.applicable), num(c.aicc, c.applicable),
             num(c.delta_aicc, c.applicable), num(c.loo_rmse, c.applicable), num(c.f_test.statistic, c.f_test.available),
             num(c.f_test.p_value, c.f_test.available), c.passes_threshold ? "true" : "false", c.chosen ? "true" : "false",
             c.applicable ? c.reading : c.not_applicable_reason});
    }
    w.write(dir / "candidates.csv");
  }
  {
    io::CsvWriter w({"mechanism", "parameter", "unit", "estimate", "std_error", "ci95_low", "ci95_high"});
    for (const auto& c : r.candidates)
      for (const auto& p : c.parameters)
        w.row({c.name, p.name, p.unit, io::format_double(p.estimate), io::format_double(p.std_error), io::format_double(p.ci_low),
               io::format_double(p.ci_high)});
    if (embedded)
      for (const auto& p : embedded->estimates)
        w.row({"model:" + embedded->mechanism, p.name, p.unit, io::format_double(p.estimate), io::format_double(p.std_error),
               io::format_double(p.ci_low), io::format_double(p.ci_high)});
    w.write(dir / "parameters.csv");
  }
  {
    io::CsvWriter w({"stage", "test", "statistic", "p", "note"});
    for (const auto* stage : {&r.before, &r.after}) {
      const std::string s = stage == &r.before ? "before" : "after";
      const auto ft = [&](const std::string& name, const calib::FTestResult& f) {
        w.row({s, name, f.available ? io::format_double(f.statistic) : "", f.available ? io::format_double(f.p_value) : "", f.note});
      };
      w.row({s, "bias_kg_s", io::format_double(stage->bias), io::format_double(stage->bias_p), "t test of the mean residual"});
      w.row({s, "speed_trend_r", io::format_double(stage->speed_trend.r), io::format_double(stage->speed_trend.p_value), ""});
      w.row({s, "speed_curvature", "", io::format_double(stage->curvature_p), "quadratic term of residual ~ rpm"});
      w.row({s, "runs_test_z", io::format_double(stage->runs.z), io::format_double(stage->runs.p_value), "signs ordered by rpm"});
      w.row({s, "durbin_watson_d", io::format_double(stage->durbin_watson.statistic), io::format_double(stage->durbin_watson.p_value),
             stage->durbin_watson_order});
      ft("lack_of_fit_F", stage->lack_of_fit);
      ft("breusch_pagan_LM", stage->breusch_pagan);
      ft("levene_F", stage->levene);
      for (const auto& c : stage->covariates)
        w.row({s, "covariate_r:" + c.name, io::format_double(c.trend.r), io::format_double(c.trend.p_value), ""});
    }
    w.write(dir / "diagnostics.csv");
  }
  io::write_json(dir / "report.json", j);

  std::vector<std::string> chart_files;
  if (charts) {
    // Measured vs baseline vs extended over rpm, error bars from std_kg_s or from the replicate spread.
    std::map<double, std::vector<Eigen::Index>> levels;
    for (Eigen::Index i = 0; i < d.speed_rpm.size(); ++i) levels[d.speed_rpm(i)].push_back(i);
    io::XYChart flow{"Mass flow vs speed: measured, baseline, " + ch.name, "screw speed (r/min)", "mass flow (kg/s)", {}, {}, false};
    io::Series meas{"measured (rows)", {}, {}, {}, io::SeriesStyle::Points};
    for (Eigen::Index i = 0; i < d.speed_rpm.size(); ++i) {
      meas.x.push_back(d.speed_rpm(i));
      meas.y.push_back(d.mass_flow_kg_s(i));
      if (d.std_kg_s.size()) meas.y_error.push_back(d.std_kg_s(i));
    }
    if (d.std_kg_s.size()) meas.style = io::SeriesStyle::ErrorBars, meas.label = "measured ± std_kg_s";
    flow.series.push_back(meas);
    io::Series means{"measured mean ± replicate sd", {}, {}, {}, io::SeriesStyle::ErrorBars};
    io::Series base{"baseline (" + r.baseline_name + ")", {}, {}, {}, io::SeriesStyle::LinesPoints};
    io::Series ext{"with " + ch.name, {}, {}, {}, io::SeriesStyle::LinesPoints};
    for (const auto& [rpm, rows] : levels) {
      double mean = 0, sb = 0, se = 0;
      for (auto i : rows) mean += d.mass_flow_kg_s(i), sb += r.baseline.predicted(i), se += ch.predicted(i);
      const double k = static_cast<double>(rows.size());
      mean /= k;
      double var = 0;
      for (auto i : rows) var += (d.mass_flow_kg_s(i) - mean) * (d.mass_flow_kg_s(i) - mean);
      means.x.push_back(rpm);
      means.y.push_back(mean);
      means.y_error.push_back(rows.size() > 1 ? std::sqrt(var / (k - 1)) : 0.0);
      base.x.push_back(rpm);
      base.y.push_back(sb / k);
      ext.x.push_back(rpm);
      ext.y.push_back(se / k);
    }
    if (r.replicates) flow.series.push_back(means);
    flow.series.push_back(base);
    if (ch.name != "none") flow.series.push_back(ext);
    io::render_png(flow, dir / "flow_vs_speed.png");
    chart_files.push_back("flow_vs_speed.png");

    const auto residual_chart = [&](const std::string& title, const std::string& xlabel, const std::vector<double>& x, const std::string& file) {
      io::XYChart c{title, xlabel, "residual, measured − predicted (kg/s)", {}, {{0.0, "", true}}, false};
      io::Series b{"before (baseline)", x, {}, {}, io::SeriesStyle::Points};
      io::Series a{"after (" + ch.name + ")", x, {}, {}, io::SeriesStyle::Points};
      for (std::size_t i = 0; i < x.size(); ++i) {
        b.y.push_back(r.before.residuals(static_cast<Eigen::Index>(i)));
        a.y.push_back(r.after.residuals(static_cast<Eigen::Index>(i)));
      }
      c.series.push_back(b);
      if (ch.name != "none") c.series.push_back(a);
      io::render_png(c, dir / file);
      chart_files.push_back(file);
    };
    residual_chart("Residuals vs speed, before and after", "screw speed (r/min)",
                   std::vector<double>(d.speed_rpm.data(), d.speed_rpm.data() + d.speed_rpm.size()), "residuals_vs_speed.png");
    for (const auto& c : d.covariates) {
      std::string safe;
      for (char ch2 : c.name) safe += std::isalnum(static_cast<unsigned char>(ch2)) || ch2 == '_' ? ch2 : '_';
      residual_chart("Residuals vs " + c.name, c.name, c.values, "residuals_vs_" + safe + ".png");
    }
  }
  io::write_file_atomic(dir / "summary.md", markdown(r, d, notes, embedded, chart_files));
}

void run(const DiscrepancyCliOptions& o) {
  if (o.baseline_column.empty() == o.model_card.empty())
    throw InputError("auger discrepancy", o.baseline_column.empty() ? "no simulation to judge" : "both --baseline-column and --model given",
                     "pass exactly one of --baseline-column NAME (the prediction is a CSV column) or --model CARD");
  if (o.format != "text" && o.format != "json")
    throw InputError("--format " + o.format, "unknown format", "use --format text or --format json");
  calib::DiscrepancyOptions opt;
  opt.freedom = calib::parse_baseline_freedom(o.freedom);
  opt.mechanisms = split_list(o.mechanisms);
  opt.alpha = o.alpha;
  opt.min_delta_aicc = o.min_delta_aicc;
  opt.settings.flight_radius_m = o.flight_radius_m;
  opt.settings.reference_speed_rpm = o.reference_speed_rpm;
  opt.speed_resolution_rpm = o.speed_tolerance_rpm;
  const bool charts = !o.out.empty() && !o.no_charts;
  if (charts && !io::chart_renderer_available())
    throw IoError("charts need gnuplot, which is not installed (fix: apt-get install gnuplot-nox, or pass --no-charts)");

  const auto table = io::read_csv(o.data);
  std::vector<std::string> notes;
  std::vector<std::string> required{std::string(calib::speed_column), std::string(calib::mass_flow_column)};
  if (!o.baseline_column.empty()) required.push_back(o.baseline_column);
  const auto cols = read_columns(table, required, notes);
  const auto run_result = pipeline::run_discrepancy(cols, table.source, o.baseline_column, o.model_card, opt, notes, progress);
  const auto& rep = run_result.report;
  const auto& data = run_result.data;
  const auto& embedded = run_result.embedded;
  notes = run_result.notes;
  const Json j = pipeline::discrepancy_report_json(rep, notes, embedded ? &*embedded : nullptr);
  if (!o.out.empty()) {
    progress("discrepancy: writing report to " + o.out);
    write_report_dir(o.out, rep, data, j, notes, embedded ? &*embedded : nullptr, charts);
  }
  if (o.format == "json") {
    std::cout << io::to_json_text(j);
  } else {
    for (const auto& s : rep.summary) std::cout << "- " << s << "\n";
    if (embedded) std::cout << "- In the reduced model: " << embedded->note << "\n";
    if (!o.out.empty()) std::cout << "Report: " << (fs::path(o.out) / "summary.md").string() << "\n";
  }
}


// ---- auger discrepancy synth ------------------------------------------------------------------------------------

struct SynthCliOptions {
  std::string baseline_card;
  double baseline_flow_at_100_rpm = NAN;
  std::string effect = "none";
  double magnitude_sigma = NAN, magnitude = NAN, critical_froude = NAN, noise_sd = NAN;
  std::string rpm, covariates;
  int replicates = 0;
  std::uint64_t seed = 1;
  double flight_radius_m = 0.06;
  std::string out;
  std::string format = "text";
};

/// FILE.csv -> FILE.truth.json (any other name: NAME.truth.json).
fs::path truth_path(const fs::path& csv) {
  fs::path t = csv;
  if (t.extension() == ".csv") t.replace_extension();
  t += ".truth.json";
  return t;
}

Json truth_json(const calib::SyntheticTruth& t, const std::string& baseline, const fs::path& csv) {
  Json params = Json::object();
  for (const auto& [name, value] : t.parameters) params[name] = json_number(value);
  return {{"data", csv.filename().string()},
          {"baseline", baseline},
          {"baseline_column", "baseline_kg_s"},
          {"effect", t.effect},
          {"parameters", params},
          {"covariate", t.covariate},
          {"largest_effect_kg_s", json_number(t.largest_effect_kg_s)},
          {"largest_effect_noise_sd", json_number(t.largest_effect_sigma)},
          {"noise_sd_kg_s", json_number(t.noise_sd_kg_s)},
          {"speed_levels_rpm", t.speed_levels_rpm},
          {"replicates", t.replicates},
          {"rows", t.rows},
          {"seed", t.seed}};
}

void run_synth(const SynthCliOptions& o) {
  if (o.format != "text" && o.format != "json")
    throw InputError("--format " + o.format, "unknown format", "use --format text or --format json");
  if (!o.baseline_card.empty() && !std::isnan(o.baseline_flow_at_100_rpm))
    throw InputError("auger discrepancy synth", "both --baseline and --baseline-flow given", "pass one of them (or neither: the study conveyor)");
  if (!std::isnan(o.magnitude) && !std::isnan(o.magnitude_sigma))
    throw InputError("auger discrepancy synth", "both --magnitude and --magnitude-sigma given", "pass one of them (or neither: random 1-8 noise SD)");
  calib::SyntheticMeasurementSpec spec;
  spec.effect = o.effect;
  spec.magnitude_sigma = o.magnitude_sigma;
  spec.magnitude = o.magnitude;
  spec.critical_froude = o.critical_froude;
  spec.noise_sd_kg_s = o.noise_sd;
  if (!o.rpm.empty()) spec.speeds_rpm = parse_speed_list_rpm(o.rpm);
  spec.replicates = o.replicates;
  spec.covariates = split_list(o.covariates);
  spec.seed = o.seed;
  spec.settings.flight_radius_m = o.flight_radius_m;
  calib::BaselineFlow baseline = calib::study_conveyor_baseline_kg_s;
  std::string baseline_name = "study conveyor 0.93 rho_b A p n (0.80 kg/s at 100 r/min)";
  std::optional<calib::ReducedModelCard> card;
  if (!o.baseline_card.empty()) {
    card = calib::read_reduced_model_card(o.baseline_card);
    baseline = [&card](double rpm) { return calib::reduced_model_baseline(card->parameters, Eigen::VectorXd::Constant(1, rpm))(0); };
    baseline_name = "model:" + fs::path(o.baseline_card).filename().string();
  } else if (!std::isnan(o.baseline_flow_at_100_rpm)) {
    const double q100 = o.baseline_flow_at_100_rpm;
    if (!(q100 > 0))
      throw InputError("--baseline-flow " + fmt(q100), "the baseline flow must be positive", "give the simulated kg/s at 100 r/min, e.g. 0.805");
    baseline = [q100](double rpm) { return q100 * rpm / 100.0; };
    baseline_name = "linear " + fmt(q100) + " kg/s at 100 r/min";
  }
  const auto synth = calib::synthesise_measurements(baseline, spec);
  std::vector<std::string> header;
  for (const auto& c : synth.columns) header.push_back(c.name);
  io::CsvWriter w(header);
  for (std::size_t i = 0; i < synth.truth.rows; ++i) {
    std::vector<double> row;
    for (const auto& c : synth.columns) row.push_back(c.values[i]);
    w.row(row);
  }
  const fs::path csv = o.out;
  if (csv.has_parent_path()) io::ensure_writable_directory(csv.parent_path());
  w.write(csv);
  const Json truth = truth_json(synth.truth, baseline_name, csv);
  io::write_json(truth_path(csv), truth);
  if (o.format == "json") {
    std::cout << io::to_json_text(truth);
    return;
  }
  const auto& t = synth.truth;
  std::cout << "Wrote " << csv.string() << " (" << t.rows << " rows: " << t.speed_levels_rpm.size() << " speeds "
            << fmt(t.speed_levels_rpm.front()) << "-" << fmt(t.speed_levels_rpm.back()) << " r/min x " << t.replicates
            << " replicates, run order randomised) and " << truth_path(csv).string() << ".\n";
  std::cout << "Planted: " << t.effect;
  for (const auto& [name, value] : t.parameters) std::cout << ", " << name << " = " << fmt(value);
  std::cout << "; largest effect " << fmt(t.largest_effect_kg_s) << " kg/s = " << fmt(t.largest_effect_sigma, 3)
            << " noise SD (noise " << fmt(t.noise_sd_kg_s) << " kg/s).\n";
  std::cout << "Analyse: auger discrepancy " << csv.string()
            << (card ? " --model " + o.baseline_card : std::string(" --baseline-column baseline_kg_s")) << "\n";
}

const CommandRegistrar reg(50, [](CLI::App& app) {
  auto o = std::make_shared<DiscrepancyCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "discrepancy",
      "Where can the simulation not be trusted, and why: baseline error, residual diagnostics, physical mechanisms "
      "(clearance back-flow, intake saturation, centrifugal roll-off, bulk-density drift, moisture); verdict none, "
      "explained, ambiguous (with the measurement that separates the tied) or unexplained (with a Gaussian-process "
      "correction)");
  cmd->add_option("data", o->data,
                  "measured CSV: rpm, mass_flow_kg_s (replicate rows allowed); optional time_s, hopper_level_m, fill, "
                  "torque_Nm, moisture_percent, std_kg_s; other numeric columns are covariates")
      ->check(CLI::ExistingFile);
  cmd->add_option("--baseline-column", o->baseline_column, "column holding the simulation's prediction for each row (kg/s)");
  cmd->add_option("--model", o->model_card, "reduced-model card (TOML): its steady-state prediction is the baseline")->check(CLI::ExistingFile);
  cmd->add_option("--freedom", o->freedom, "calibration freedom of the baseline: none, scale, offset, scale+offset")->capture_default_str();
  cmd->add_option("--mechanisms", o->mechanisms, "comma-separated subset of the mechanism library (default: all)");
  cmd->add_option("--alpha", o->alpha, "F-test threshold for choosing a mechanism")->capture_default_str()->check(CLI::Range(1e-12, 0.5));
  cmd->add_option("--min-delta-aicc", o->min_delta_aicc, "AICc improvement a mechanism must exceed")->capture_default_str();
  cmd->add_option("--flight-radius", o->flight_radius_m, "flight radius R in Fr = w^2 R / g, m")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--reference-speed", o->reference_speed_rpm, "speed at which readings quote percentages, r/min")->capture_default_str();
  cmd->add_option("--speed-tolerance", o->speed_tolerance_rpm,
                  "rows whose speeds differ by less than this are replicates of one speed level, r/min")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", o->out, "report directory (summary.md, CSV/JSON tables, PNG charts); created if missing");
  cmd->add_option("--format", o->format, "standard output: text (findings) or json (the whole report)")->capture_default_str();
  cmd->add_flag("--no-charts", o->no_charts, "with --out: tables only, no PNG charts");

  auto so = std::make_shared<SynthCliOptions>();
  CLI::App* synth = cmd->add_subcommand(
      "synth",
      "Synthetic measured data from a known baseline plus one planted mechanism (or none), with noise and a "
      "randomised, seeded design: check the method's power on your design before you measure. Writes FILE.csv and "
      "FILE.truth.json (what was planted)");
  synth->add_option("--baseline", so->baseline_card, "reduced-model card (TOML) whose steady state is the baseline")->check(CLI::ExistingFile);
  synth->add_option("--baseline-flow", so->baseline_flow_at_100_rpm,
                    "linear baseline instead: simulated flow at 100 r/min, kg/s (default: the study conveyor, 0.80 kg/s)");
  synth->add_option("--effect", so->effect,
                    "planted mechanism: none, clearance_backflow, intake_saturation, centrifugal_rolloff, bulk_density_drift, "
                    "moisture_cohesion")
      ->capture_default_str();
  synth->add_option("--magnitude-sigma", so->magnitude_sigma,
                    "largest effect over the measured rows in noise SDs (default: random, uniform 1-8)");
  synth->add_option("--magnitude", so->magnitude,
                    "or the strength in the effect's unit: leak kg/s, Q_max kg/s, roll-off slope per unit Fr, drift 1/m "
                    "(or 1/s), moisture 1/percent");
  synth->add_option("--critical-froude", so->critical_froude, "roll-off: critical Froude number (default: random inside the measured range)");
  synth->add_option("--noise-sd", so->noise_sd, "measurement noise SD, kg/s (default: random, 0.4-1.5 % of the mean flow)");
  synth->add_option("--rpm", so->rpm, "speed levels, 60,80,100 or 60:140:20 (default: random, 5-9 levels within 40-160 r/min)");
  synth->add_option("--replicates", so->replicates, "rows per speed level (default: random, 2-5)")->check(CLI::NonNegativeNumber);
  synth->add_option("--seed", so->seed, "random seed (the same seed gives the same data on every platform)")->capture_default_str();
  synth->add_option("--covariates", so->covariates,
                    "extra columns: time_s, hopper_level_m, moisture_percent (the planted effect's own column is always written)");
  synth->add_option("--flight-radius", so->flight_radius_m, "flight radius R in Fr = w^2 R / g, m")->capture_default_str()->check(CLI::PositiveNumber);
  synth->add_option("--out", so->out, "CSV to write; the truth goes to the same name with .truth.json")->required();
  synth->add_option("--format", so->format, "standard output: text or json (the truth record)")->capture_default_str();
  synth->callback([so] { run_synth(*so); });

  cmd->callback([o, synth] {
    if (synth->parsed()) return;
    if (o->data.empty())
      throw InputError("auger discrepancy", "no measured data file given",
                       "pass DATA.csv (or run `auger discrepancy synth --help` to make synthetic data)");
    run(*o);
  });
});

}  // namespace

}  // namespace auger::cli

// `auger reduced dem-transient`: the reduced model against start-up runs of the full conveyor (DEM), and the refit
// of its dynamic parameters on them.
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

#include "auger/calib/transient_calibration.hpp"
#include "auger/core/error.hpp"
#include "auger/io/chart.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

struct DemTransientOptions {
  std::string card;
  std::vector<std::string> runs;
  std::string fit, out_card, chart;
  int revolutions_per_window = 1;
  int start_up_windows = 10;
  OutputOptions output;
};

io::Json comparison_json(const calib::TransientComparison& c) {
  return {{"run", c.name},
          {"final_flow_kg_s", io::json_number(c.final_flow_kg_s)},
          {"model_final_flow_kg_s", io::json_number(c.model_final_flow_kg_s)},
          {"steady_flow_relative_error", io::json_number(c.steady_flow_relative_error)},
          {"start_up_windows", c.start_up_windows},
          {"start_up_flow_rms_relative", io::json_number(c.start_up_flow_rms_relative)},
          {"holdup_rms_relative", io::json_number(c.holdup_rms_relative)},
          {"window_end_s", c.prediction.window_end_s},
          {"model_mass_flow_kg_s", c.prediction.mass_flow_kg_s},
          {"model_conveying_holdup_kg", c.prediction.conveying_holdup_kg}};
}

void add_pitch_fill(io::Json& j, const calib::PitchFillComparison& c) {
  j["pitch_fill_dem"] = c.dem_fill;
  j["pitch_fill_model"] = c.model_fill;
  j["pitch_fill_max_abs_difference"] = io::json_number(c.max_abs_difference);
}

std::string comparison_line(const std::string& label, const calib::TransientComparison& c) {
  std::ostringstream o;
  o << label << " " << c.name << ": steady flow " << format_value(c.model_final_flow_kg_s) << " kg/s against "
    << format_value(c.final_flow_kg_s) << " (" << format_value(100.0 * c.steady_flow_relative_error)
    << " %); start-up RMS over " << c.start_up_windows << " windows " << format_value(100.0 * c.start_up_flow_rms_relative)
    << " % of the final flow; holdup RMS " << format_value(100.0 * c.holdup_rms_relative) << " %\n";
  return o.str();
}

void run_dem_transient(const DemTransientOptions& o) {
  if (!o.chart.empty() && !io::chart_renderer_available())
    throw IoError("charts need gnuplot, which is not installed (fix: apt-get install gnuplot-nox)");
  if (!o.fit.empty() && o.out_card.empty())
    throw InputError("--fit " + o.fit, "a refit needs a card to write", "add --out-card NEW_CARD.toml");
  const auto card = calib::read_reduced_model_card(o.card);
  std::vector<std::string> contact_names;
  for (const auto& c : card.contacts) contact_names.push_back(c.name);
  std::vector<calib::DemTransientRun> runs;
  for (const auto& dir : o.runs) runs.push_back(calib::read_dem_transient_run(dir, contact_names, o.revolutions_per_window));

  std::string text;
  io::Json j{{"card", o.card}};
  io::Json before = io::Json::array();
  std::vector<calib::TransientComparison> comparisons;
  for (const auto& r : runs) {
    const auto parameters = calib::resolve_card_parameters(card, r.contact_settings);
    comparisons.push_back(calib::compare_transient(parameters, r.observation, o.start_up_windows));
    before.push_back(comparison_json(comparisons.back()));
    add_pitch_fill(before.back(), calib::compare_pitch_fill(parameters, r, comparisons.back().prediction));
    text += comparison_line("card", comparisons.back());
  }
  j["comparison"] = before;
  calib::ReducedModelCard refitted = card;
  std::vector<calib::TransientComparison> refitted_comparisons;
  if (!o.fit.empty()) {
    const auto result = calib::refit_card_dynamics(card, split_list(o.fit), runs);
    refitted = result.card;
    io::Json fitted = io::Json::array();
    for (const auto& f : result.fit.fitted) {
      fitted.push_back({{"name", f.name}, {"value", f.value}, {"std_error", f.std_error},
                        {"ci", {f.ci_low, f.ci_high}}, {"identified", f.identified}});
      text += "fitted " + f.name + " = " + format_value(f.value) + " [" + format_value(f.ci_low) + ", " +
              format_value(f.ci_high) + "] (95 %)" + (f.identified ? "" : ", not identified") + "\n";
    }
    io::Json after = io::Json::array();
    for (const auto& r : runs) {
      const auto parameters = calib::resolve_card_parameters(refitted, r.contact_settings);
      const auto& c = refitted_comparisons.emplace_back(calib::compare_transient(parameters, r.observation, o.start_up_windows));
      after.push_back(comparison_json(c));
      add_pitch_fill(after.back(), calib::compare_pitch_fill(parameters, r, c.prediction));
      text += comparison_line("refitted", c);
    }
    for (const auto& n : result.fit.notes) text += "note: " + n + "\n";
    j["fit"] = {{"parameters", fitted}, {"rss", result.fit.rss}, {"degrees_of_freedom", result.fit.degrees_of_freedom},
                {"converged", result.fit.converged}, {"notes", result.fit.notes}, {"comparison", after},
                {"card", o.out_card}};
    if (!result.fit.converged)
      throw ModelError("the refit did not converge (" + result.fit.status + "); nothing was written");
    calib::write_reduced_model_card(refitted, o.out_card);
  }
  if (!o.chart.empty()) {
    io::XYChart chart{"Full-conveyor start-up: DEM against the reduced model", "time (s)",
                      "discharge mass flow, window mean (kg/s)", {}, {}, false};
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const auto& c = comparisons[i];
      chart.series.push_back({"DEM " + c.name, c.prediction.window_end_s, runs[i].observation.mass_flow_kg_s, {},
                              io::SeriesStyle::Points});
      chart.series.push_back({"card", c.prediction.window_end_s, c.prediction.mass_flow_kg_s, {}, io::SeriesStyle::Lines});
      if (!refitted_comparisons.empty()) {
        const auto& c2 = refitted_comparisons[i];
        chart.series.push_back({"refitted card", c2.prediction.window_end_s, c2.prediction.mass_flow_kg_s, {},
                                io::SeriesStyle::Lines});
      }
    }
    io::render_png(chart, o.chart);
  }
  emit(o.output, text, j);
}

const CommandRegistrar reg(41, [](CLI::App& app) {
  CLI::App* red = subcommand_group(app, "reduced", "Reduced screw-throughput model: steady predictions, transients, calibration from DEM tables");
  auto o = std::make_shared<DemTransientOptions>();
  CLI::App* cmd = red->add_subcommand(
      "dem-transient", "Compare a card with start-up runs of the full conveyor (DEM) and refit its dynamic parameters");
  cmd->add_option("card", o->card, "reduced-model card")->required()->check(CLI::ExistingFile);
  cmd->add_option("runs", o->runs, "output directories of DEM runs of a full-conveyor case from an empty start "
                                   "(run.json, samples.csv)")
      ->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--fit", o->fit, "parameters to refit, comma-separated (e.g. "
                                   "intake_time_constant_s,max_fill,volumetric_efficiency); runs of one contact point");
  cmd->add_option("--out-card", o->out_card, "with --fit: the refitted card to write");
  cmd->add_option("--revolutions-per-window", o->revolutions_per_window, "averaging window, whole revolutions")
      ->check(CLI::Range(1, 100))->capture_default_str();
  cmd->add_option("--start-up-windows", o->start_up_windows, "windows of the start-up error (RMS)")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--chart", o->chart, "also draw DEM and model window flows to this PNG");
  add_output_options(cmd, o->output);
  cmd->callback([o] { run_dem_transient(*o); });
});

}  // namespace

}  // namespace auger::cli

// `auger study`: the main job. The reference study's calibration with live models (bulk density and verification
// on the DEM, the designs on the reduced model or the DEM) plus the re-analysis of its printed tables.
#include <iostream>
#include <memory>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/core/speed_list.hpp"
#include "auger/core/text.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/json.hpp"
#include "auger/pipeline/stats_report.hpp"
#include "auger/pipeline/study.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

struct StudyCliOptions {
  std::string card;
  std::string out = "study-report";
  std::string campaign, dem_case, backend = "reduced";
  std::string dem_rpm;
  int jobs = 1, vtk_every = 5;
  bool no_charts = false, quick = false, reanalysis_only = false;
  OutputOptions output;
};

const CommandRegistrar reg(10, [](CLI::App& app) {
  auto o = std::make_shared<StudyCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "study", "Main job: the reference study's calibration on the built-in wheat-flour case — DEM bulk density, screening, "
               "steepest ascent, Box–Behnken and optimum on the reduced model (or the DEM), DEM verification and speed sweep — "
               "plus the re-analysis of the study's printed tables, into a report directory");
  cmd->add_option("card", o->card, "study card of the re-analysis section (default: the built-in wheat-flour reference study)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "report directory (created if missing; files in it are replaced)")->capture_default_str();
  cmd->add_option("--backend", o->backend, "model of the design points: reduced (milliseconds) or dem (every point a DEM run; hours, resumable)")
      ->check(CLI::IsMember({"reduced", "dem"}))->capture_default_str();
  cmd->add_option("--campaign", o->campaign, "campaign card (default: models/campaigns/wheat_flour_study.toml)")->check(CLI::ExistingFile);
  cmd->add_option("--case", o->dem_case, "DEM case of the density, verification and sweep runs (default: the campaign card's [dem] case, models/cases/study_flood_slice.toml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--dem-rpm", o->dem_rpm,
                  "DEM sweep speeds [r/min], a list or START:STOP:STEP as --rpm (default 60,100,140; quick 100,140)");
  cmd->add_option("--jobs", o->jobs, "design points evaluated at the same time")->check(CLI::Range(1, 1024))->capture_default_str();
  cmd->add_option("--vtk-every", o->vtk_every, "VTK frames of the verification run: 0 none; > 0 the last two revolutions at 12 frames per revolution (--quick: every n-th output step)")
      ->check(CLI::Range(0, 1000000))->capture_default_str();
  cmd->add_flag("--quick", o->quick, "tiny DEM test cases and two DEM sweep speeds (about a minute; not a calibration)");
  cmd->add_flag("--reanalysis-only", o->reanalysis_only, "only re-analyse the study's printed tables (seconds)");
  cmd->add_flag("--no-charts", o->no_charts, "write tables only, no PNG charts");
  cmd->add_option("--format", o->output.format, "what is printed on standard output at the end")
      ->check(CLI::IsMember({"text", "json"}))->capture_default_str();
  cmd->callback([o] {
    if (o->reanalysis_only) {
      pipeline::StudyOptions opt;
      opt.card = o->card.empty() ? pipeline::builtin_study_card() : std::filesystem::path(o->card);
      opt.out_dir = o->out;
      opt.charts = !o->no_charts;
      opt.progress = [](const std::string& s) { progress(s); };
      const auto outcome = pipeline::run_study(opt);
      std::cout << "Report: " << (std::filesystem::path(o->out) / "summary.md").string() << " (" << outcome.files.size()
                << " files). " << outcome.findings.size() << " discrepancies between the printed study and the recomputation:\n";
      for (const auto& f : outcome.findings) std::cout << "  - " << f << "\n";
      return;
    }
    pipeline::CalibrationStudyOptions opt;
    opt.out_dir = o->out;
    opt.reference_card = o->card;
    opt.campaign_card = o->campaign;
    opt.dem_case = o->dem_case;
    opt.backend = o->backend;
    opt.quick = o->quick;
    if (!o->dem_rpm.empty()) opt.dem_sweep_rpm = parse_speed_list_rpm(o->dem_rpm, "--dem-rpm");
    opt.jobs = o->jobs;
    opt.vtk_every = o->vtk_every;
    opt.charts = !o->no_charts;
    opt.progress = [](const std::string& s) { progress(s); };
    opt.progress_sink = &progress_sink();
    const auto r = pipeline::run_calibration_study(opt);
    io::Json j = io::Json::parse(io::read_file(std::filesystem::path(o->out) / "summary.json"));
    j["report"] = (std::filesystem::path(o->out) / "summary.md").string();
    std::ostringstream t;
    t << "Report: " << j["report"].get<std::string>() << " (" << r.files.size() << " files)\nOptimum:";
    for (const auto& [k, v] : r.optimum) t << " " << k << " = " << pipeline::fmt(v, 5);
    t << "\nVerification (DEM, " << pipeline::fmt(r.measured_rpm, 4) << " r/min): " << pipeline::fmt(r.dem_kg_s, 5) << " +- "
      << pipeline::fmt(r.ci95_kg_s, 3) << " kg/s against the measured " << pipeline::fmt(r.measured_kg_s, 4) << " kg/s, error "
      << pipeline::fmt(100 * r.relative_error, 3) << " %\nSweep (r/min: DEM / reduced kg/s):";
    for (std::size_t i = 0; i < r.sweep_rpm.size(); ++i)
      t << " " << pipeline::fmt(r.sweep_rpm[i], 4) << ": " << pipeline::fmt(r.sweep_dem_kg_s[i], 4) << " / " << pipeline::fmt(r.sweep_reduced_kg_s[i], 4) << ";";
    t << "\nWall time " << pipeline::fmt(r.wall_s, 3) << " s\n";
    for (const auto& n : r.notes) t << "Note: " << n << "\n";
    emit(o->output, t.str(), j);
  });
});

}  // namespace

}  // namespace auger::cli

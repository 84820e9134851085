#pragma once
// `auger study`: the reference study's statistical method re-run from its tables and written as a report
// directory — screening (Plackett–Burman), steepest ascent, Box–Behnken response surface with ANOVA and
// backward elimination, optimisation to the measured target — with every printed number of the study set
// beside the recomputed one. Later stages (DEM and reduced-model campaigns) extend the same entry point.
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "auger/core/progress.hpp"
#include "auger/io/schema.hpp"

namespace auger::pipeline {

/// Schema of a study card (models/studies/*.toml); the reference page is generated from it.
const io::TableSpec& study_card_spec();

struct StudyOptions {
  std::filesystem::path card;        ///< study card
  std::filesystem::path out_dir;     ///< report directory (created; files replaced atomically)
  bool charts = true;                ///< draw PNG charts (needs gnuplot)
  std::function<void(const std::string&)> progress;  ///< progress lines (may be empty)
};

struct StudyOutcome {
  std::vector<std::string> files;    ///< files written, relative to out_dir
  std::vector<std::string> findings; ///< one line per discrepancy between printed and recomputed values
};

/// Runs the study. Throws InputError for a bad card or data, IoError when the report cannot be written.
StudyOutcome run_study(const StudyOptions& options);

/// The built-in case: models/studies/wheat_flour_reference.toml in the source tree.
std::filesystem::path builtin_study_card();

// ---- the main job: the study's calibration with live models ---------------------------------------------------

/// `auger study`: the reference study's calibration on the built-in wheat-flour case —
///   (1) bulk density: the DEM fill-and-scrape test and a Brent search of the particle density (case [density]);
///   (2) PB screening → steepest ascent → Box–Behnken → optimum: a campaign (campaign.hpp) on the reduced model
///       (backend "reduced", milliseconds a run) or on the DEM (backend "dem", every design point a DEM run;
///       cached, so resumable);
///   (3) verification: a DEM run of the case at the optimum (particle density from (1)), its batch-means CI, the
///       error against the measured mass flow; VTK frames of the run;
///   (4) speed sweep: DEM at a few speeds and the reduced model at every speed, side by side;
///   (5) the re-analysis of the study's printed tables (run_study) as one section;
/// with charts, a Markdown report (summary.md) and summary.json.
struct CalibrationStudyOptions {
  std::filesystem::path out_dir;          ///< report directory
  std::filesystem::path reference_card;   ///< study card of the re-analysis section (default: builtin_study_card())
  std::filesystem::path campaign_card;    ///< default: models/campaigns/wheat_flour_study.toml
  std::filesystem::path dem_case;         ///< verification / sweep / density case (default: the campaign card's [dem] case, study_flood_slice; quick: tiny_periodic)
  std::string backend = "reduced";        ///< backend of the design points: "reduced" or "dem"
  bool quick = false;                     ///< tiny DEM cases, fewer DEM sweep points (tests: under a minute)
  std::vector<double> dem_sweep_rpm;      ///< DEM sweep speeds (default 60, 100, 140; quick 100, 140)
  std::vector<double> reduced_sweep_rpm{60, 70, 80, 90, 100, 110, 120, 130, 140};
  int vtk_every = 5;                      ///< VTK frame every n-th output step of the verification run (0: none)
  int jobs = 1;
  bool charts = true;
  std::function<void(const std::string&)> progress;
  /// Stages of the long steps: the bulk-density fill tests, the campaign's points, the verification run, the
  /// sweep's points (may be null).
  ProgressSink* progress_sink = nullptr;
};

struct CalibrationStudyOutcome {
  std::vector<std::string> files;                 ///< relative to out_dir
  double measured_kg_s = 0, measured_rpm = 100;
  std::map<std::string, double> optimum;          ///< calibrated factor values (campaign units)
  double particle_density_kg_m3 = 0;              ///< from the density search
  double dem_kg_s = 0, ci95_kg_s = 0, relative_error = 0;  ///< verification
  std::vector<double> sweep_rpm, sweep_dem_kg_s, sweep_reduced_kg_s;
  double wall_s = 0;
  std::vector<std::string> notes;
};

CalibrationStudyOutcome run_calibration_study(const CalibrationStudyOptions& options);

}  // namespace auger::pipeline

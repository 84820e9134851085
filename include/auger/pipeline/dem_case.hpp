#pragma once
// DEM case cards (models/cases/*.toml) with their geometry (models/geometries/*.toml) and material
// (models/materials/*.toml) cards: schemas, loading into auger::dem cases, running a conveyor case with VTK
// frames and the run record (JSON + CSV), and the bulk-density search.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "auger/core/progress.hpp"
#include "auger/dem/bulk_density.hpp"
#include "auger/dem/conveyor.hpp"
#include "auger/dem/run_record.hpp"
#include "auger/io/json.hpp"
#include "auger/io/schema.hpp"

namespace auger::pipeline {

/// Schema of a geometry card (keys of models/geometries/study_conveyor.toml).
const io::TableSpec& geometry_card_spec();
/// Schema of a material card: particles, wall, pair coefficients, contact model, bulk density.
const io::TableSpec& material_card_spec();
/// Schema of a DEM case card: mode, geometry and material card paths, overrides, run, periodic, hopper, density.
const io::TableSpec& dem_case_card_spec();

/// Card-key overrides, each (key, value) as on the command line: `particle_particle.friction` = `0.3`.
using CardOverrides = std::vector<std::pair<std::string, std::string>>;

struct DemCase {
  std::string name;
  std::string source;            ///< the case card's path
  std::string geometry_source;
  std::string material_source;
  dem::ConveyorCase conveyor;
  dem::BulkDensityCase density;
  double target_bulk_density_kg_m3 = 500.13;  ///< the material card's bulk density (the calibration target)
  double density_tolerance = 0.005;
  int density_seeds = 3;
  CardOverrides overrides;       ///< applied on top of the cards, in order (recorded in the run record)
};

/// Loads a case card and the cards it names (paths relative to the case card's directory), then applies the
/// overrides (see apply_overrides). Throws InputError (file, key, value, did-you-mean) for bad cards.
DemCase load_dem_case(const std::filesystem::path& case_card, const CardOverrides& overrides = {});

/// Sets card keys on top of the loaded case: each key is a dotted key of the case card (`run.duration_s`,
/// `periodic.fill_level`, `operation.speed_rpm`), the material card (`particle_particle.friction`,
/// `particles.density_kg_m3`, `bulk_density_kg_m3`) or the geometry card (`screw.pitch_m`), optionally prefixed
/// `case.`, `material.` or `geometry.` (without a prefix the case card is searched first, then the material
/// card, then the geometry card). Each value is validated by the key's schema entry exactly as in a card (type,
/// range, choices; strings may be written without quotes) and the case is rebuilt from its cards with all
/// overrides so far, so derived values and cross-checks are redone. Unknown keys: InputError with did-you-mean;
/// out-of-range values: InputError with the limit. Appends to c.overrides.
void apply_overrides(DemCase& c, const CardOverrides& overrides);

/// Splits "KEY=VALUE" (the CLI's --set); throws InputError without '=' or with an empty key or value.
std::pair<std::string, std::string> parse_override(const std::string& text);
/// "key=value;key=value" (the run record's `overrides` column; empty without overrides).
std::string overrides_text(const CardOverrides& overrides);

struct DemRunOptions {
  std::optional<double> rpm;            ///< overrides the card's speed
  std::filesystem::path out_dir;        ///< empty: no files
  int vtk_every = 0;                    ///< write VTK frames every n-th output step (0: none)
  double vtk_start_s = 0.0;             ///< no VTK frame before this simulated time (a dense series of the last revolutions)
  /// Restart checkpoints every n-th output step into out_dir/checkpoint (0: none; needs out_dir).
  int checkpoint_every = 0;
  std::filesystem::path resume_dir;     ///< continue from the checkpoint in this directory (empty: fresh run)
  int threads = 0;                      ///< OpenMP threads of the run (0: default)
  std::size_t stop_after_checkpoints = 0;  ///< tests: stop after this many checkpoints (no files but them)
  std::function<void(const std::string&)> progress;  ///< messages (may be empty)
  ProgressSink* progress_sink = nullptr;  ///< the run's stages "fill" and "run" (dem::ConveyorRunControl::progress)
};

struct DemRunOutcome {
  dem::ConveyorResult result;
  dem::RunRecord record;
  std::vector<std::filesystem::path> files;  ///< written (final locations)
};

/// Runs the conveyor case. With an output directory: run.json, run.csv, samples.csv and, with vtk_every > 0,
/// vtk/particles_NNNNN.vtp, vtk/screw_NNNNN.vtp, vtk/static.vtp and conveyor.pvd. Everything is written to a
/// staging directory inside out_dir first and moved into place only when the run succeeded; on failure the
/// staging directory is removed, so nothing half-written stays.
DemRunOutcome run_dem_case(const DemCase& c, const DemRunOptions& options);

struct DemSweepOptions {
  std::filesystem::path out_dir;        ///< sweep.csv, sweep.json, mass_flow_vs_speed.png, rpm_<speed>/ per run
  int jobs = 1;                         ///< runs at the same time (threads)
  /// OpenMP threads of each run: > 0 that many; 0 OMP_NUM_THREADS (its first value) when set, else cores/jobs.
  int threads_per_run = 0;
  /// > 0: every run lasts this many screw revolutions (run.duration_s = revolutions · 60/rpm, set per speed
  /// through the card's schema), so that every speed gets the same number of one-revolution batches; 0: the
  /// card's run.duration_s for every speed.
  double revolutions = 0.0;
  std::function<void(const std::string&)> progress;
  /// Stage "speeds" (runs finished) and each run's stages as "rpm N: run" (may be null).
  ProgressSink* progress_sink = nullptr;
};

struct DemSweepRow {
  double rpm = 0.0;
  double duration_s = 0.0;              ///< simulated time of the run (after the pre-fill)
  std::size_t batches = 0;              ///< batch means behind the CI (full conveyor: whole revolutions)
  bool enough_data = false;             ///< the card's batch count reached after the warm-up cut
  double mass_flow_kg_s = 0.0, mass_flow_ci_kg_s = 0.0;
  double fill_ratio = 0.0, axial_velocity_m_s = 0.0, torque_nm = 0.0, power_w = 0.0;
  double plug_flow_bound_kg_s = 0.0, volumetric_efficiency = 0.0;
  double steady_start_s = 0.0, wall_time_s = 0.0;
};

struct DemSweepResult {
  std::vector<DemSweepRow> rows;             ///< in the order of the speeds given
  std::vector<dem::RunRecord> records;       ///< full record of each run
  int jobs = 1;
  double wall_time_s = 0.0;
  std::vector<std::filesystem::path> files;  ///< sweep files written (the runs' folders too)
};

/// Runs the case at each speed (validated against the geometry card's operating range), `jobs` at a time, each
/// deterministic (its own seed from the card, the result independent of the thread count). Writes with
/// out_dir: sweep.csv, sweep.json, rpm_<speed>/ (run.json, run.csv, samples.csv) and mass_flow_vs_speed.png (mass
/// flow with its CI against speed, and the plug-flow bound ρ_b·A·p·n), when gnuplot is available.
DemSweepResult run_dem_sweep(const DemCase& c, const std::vector<double>& rpms, const DemSweepOptions& options);
io::Json sweep_json(const DemCase& c, const DemSweepResult& sweep);

/// The record as JSON: {"case": ..., "columns": {name: value...}, "holdup_per_pitch_kg": [...], ...}.
/// Screw revolutions of steady flow after the truncation: the whole revolutions kept (full conveyor, cycle mode) or
/// the steady span in revolutions (periodic slice). The run record's steady_state.steady_revolutions.
double steady_revolutions(const dem::ConveyorResult& result);
io::Json run_record_json(const dem::RunRecord& record, const dem::ConveyorResult& result);
/// One-row CSV text (header + row) of the record; NaN cells are empty.
std::string run_record_csv(const dem::RunRecord& record);

/// JSON of a density search.
io::Json density_search_json(const DemCase& c, const dem::DensitySearchResult& r, double target);

}  // namespace auger::pipeline

#pragma once
// The two model backends of a campaign behind the Evaluator interface:
//  * DemEvaluator: one in-process DEM conveyor run (auger::dem::run_conveyor) of a case card per design point;
//    response = the MSER-5/batch-means steady mass flow, its standard error from the batch means; the run record
//    (run_record_json) goes into the cache entry. Failures: a solver error (NumericalError from the engine), a
//    non-finite mass flow, or no steady state (too few samples after the MSER-5 truncation, or a truncation point
//    past half the run: White, Simulation 69 (1997) 323–334) are failed points.
//  * ReducedEvaluator: the reduced screw-throughput model's steady state (reduced::solve_steady_state) for a
//    model card with the design point applied; deterministic, milliseconds.
// Parameter names (the campaign card's factor and fixed names) are checked when the evaluator is made: a name the
// backend has no input for is an InputError listing the accepted names, so a misspelt factor never becomes a
// silent zero effect.
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "auger/calib/model_card.hpp"
#include "auger/pipeline/dem_case.hpp"
#include "auger/pipeline/evaluator.hpp"

namespace auger::pipeline {

/// How the campaign's surface energy (the study's value, for its real particles) is carried to the case's
/// coarse-grained spheres (dem/coarse_graining.hpp, Thakur et al. 2016): none (used as given), bulk_stress
/// (γ' = sγ) or bond_number (γ' = s²γ), s = case mean radius / original_radius_m.
struct CohesionScalingRule {
  std::string rule = "none";      ///< "none", "bulk_stress" or "bond_number"
  double original_radius_m = 0;   ///< radius of the real particles (study: 0.1 mm diameter flour: 5e-5 m)
};

/// Names the DEM evaluator accepts, with what they set (for messages and docs):
///   pp_restitution, pp_static_friction, pp_rolling_friction (particle–particle), pw_restitution,
///   pw_static_friction, pw_rolling_friction (particle–wall), jkr_surface_energy (particle–particle, J/m², scaled by the
///   cohesion rule; the study calibrates no wall adhesion), particle_density_kg_m3, pp_rolling_damping_ratio, pw_rolling_damping_ratio.
std::vector<std::string> dem_parameter_names();

class DemEvaluator : public Evaluator {
 public:
  /// Loads the case card (throws InputError when it or a card it names is missing or bad). `parameter_names`:
  /// the names the campaign will pass (checked now).
  DemEvaluator(const std::filesystem::path& case_card, const std::vector<std::string>& parameter_names, CohesionScalingRule scaling = {});
  std::string backend() const override { return "dem"; }
  /// "dem-conveyor-1;case=<sha256 of the case, geometry and material card texts>;scaling=...;threads=..."
  std::string version() const override { return version_; }
  EvaluationResult evaluate(const EvaluationInput& input) override;
  /// The case as run for an input (parameters applied, seed and speed set): for tests and the verification run.
  DemCase case_for(const EvaluationInput& input) const;
  const DemCase& base_case() const { return base_; }
  /// Optional: write the run's files (run.json, VTK frames ...) of every evaluation into out_dir/<key prefix>.
  void set_output(std::filesystem::path out_dir, int vtk_every) {
    output_dir_ = std::move(out_dir);
    vtk_every_ = vtk_every;
  }
  void set_progress(std::function<void(const std::string&)> progress) { progress_ = std::move(progress); }
  /// Run length in revolutions (part of version(): runs of another length are never reused from the cache).
  void set_run_length(DemRunLength length);
  const DemRunLength& run_length() const { return run_length_; }
  /// OpenMP threads of each run (0: the default); the result does not depend on it, so it is not in version().
  void set_threads(int threads) { threads_ = threads; }

 private:
  DemCase base_;
  CohesionScalingRule scaling_;
  DemRunLength run_length_;
  int threads_ = 0;
  std::string version_, base_version_;
  std::filesystem::path output_dir_;
  int vtk_every_ = 0;
  std::function<void(const std::string&)> progress_;
};

/// Names the reduced evaluator accepts directly (model parameters, as `auger reduced predict --set`).
std::vector<std::string> reduced_parameter_names();

class ReducedEvaluator : public Evaluator {
 public:
  /// A closure maps the design point onto the model's parameters (e.g. contact parameters → efficiency, fill):
  /// it is called after the direct names are applied; `closure_id` identifies it in the cache key.
  using Closure = std::function<void(reduced::ReducedModelParameters&, const EvaluationInput&)>;
  /// `parameter_names`: the names the campaign passes; each must be a direct name or listed in `closure_inputs`.
  ReducedEvaluator(calib::ReducedModelCard card, const std::string& card_text, const std::vector<std::string>& parameter_names,
                   Closure closure = {}, const std::string& closure_id = {}, std::vector<std::string> closure_inputs = {});
  static ReducedEvaluator from_card_file(const std::filesystem::path& card, const std::vector<std::string>& parameter_names);
  std::string backend() const override { return "reduced"; }
  std::string version() const override { return version_; }
  EvaluationResult evaluate(const EvaluationInput& input) override;
  /// The model parameters used for an input.
  reduced::ReducedModelParameters parameters_for(const EvaluationInput& input) const;

  /// The steady flow's uncertainty at an input from the card's [uncertainty] (delta method: the gradient of the
  /// steady flow in the fitted coefficients, by central differences, through their covariance).
  struct FlowUncertainty {
    double flow_kg_s = 0.0;
    double calibration_sd_kg_s = 0.0;  ///< √(gᵀ Σ g): the closures' fitted uncertainty
    double residual_sd_kg_s = 0.0;     ///< a DEM run's scatter about the model (the fit's residual sd)
    int degrees_of_freedom = 0;        ///< of the fit
  };
  /// Empty when the card has no [uncertainty] (a hand-set card) or the flow is not finite.
  std::optional<FlowUncertainty> flow_uncertainty(const EvaluationInput& input) const;
  const calib::ReducedModelCard& card() const { return card_; }

 private:
  calib::ReducedModelCard card_;
  Closure closure_;
  std::vector<std::string> closure_inputs_;
  std::string version_;
};

}  // namespace auger::pipeline

// DEM and reduced-model evaluators of campaign design points (see model_evaluators.hpp).
#include "auger/pipeline/model_evaluators.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/core/sha256.hpp"
#include "auger/dem/coarse_graining.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/json.hpp"
#include "auger/pipeline/runner.hpp"
#include "auger/reduced/steady_state.hpp"

namespace auger::pipeline {

namespace fs = std::filesystem;

namespace {

std::string join_names(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void check_names(const std::string& where, const std::vector<std::string>& given, const std::vector<std::string>& accepted,
                 const std::string& fix) {
  for (const auto& n : given)
    if (std::find(accepted.begin(), accepted.end(), n) == accepted.end())
      throw InputError(where, "parameter '" + n + "' is not an input of this backend (accepted: " + join_names(accepted) + ")", fix);
}

/// Pointer to the field a DEM parameter name sets (null for the surface energy, which sets two fields).
double* dem_field(dem::ConveyorCase& c, const std::string& name) {
  auto& pp = c.contacts.particle_particle;
  auto& pw = c.contacts.particle_wall;
  if (name == "pp_restitution") return &pp.restitution;
  if (name == "pp_static_friction") return &pp.friction;
  if (name == "pp_rolling_friction") return &pp.rolling_friction;
  if (name == "pp_rolling_damping_ratio") return &pp.rolling_damping_ratio;
  if (name == "pw_restitution") return &pw.restitution;
  if (name == "pw_static_friction") return &pw.friction;
  if (name == "pw_rolling_friction") return &pw.rolling_friction;
  if (name == "pw_rolling_damping_ratio") return &pw.rolling_damping_ratio;
  if (name == "particle_density_kg_m3") return &c.particles.material.density_kg_m3;
  return nullptr;
}

double* reduced_field(reduced::ReducedModelParameters& p, const std::string& name) {
  if (name == "bulk_density_kg_m3") return &p.bulk_density_kg_m3;
  if (name == "volumetric_efficiency") return &p.volumetric_efficiency;
  if (name == "fill_efficiency_slope") return &p.fill_efficiency_slope;
  if (name == "max_fill") return &p.max_fill;
  if (name == "intake_time_constant_s") return &p.intake_time_constant_s;
  if (name == "backflow_coefficient") return &p.backflow_coefficient;
  if (name == "efficiency_speed_slope") return &p.efficiency_speed_slope;
  if (name == "clearance_leak_mass_flow_kg_s") return &p.clearance_leak.leak_mass_flow_kg_s;
  if (name == "intake_saturation_max_kg_s") return &p.intake_saturation.max_intake_mass_flow_kg_s;
  if (name == "roll_off_critical_froude") return &p.centrifugal_roll_off.critical_froude;
  if (name == "roll_off_strength") return &p.centrifugal_roll_off.strength;
  if (name == "aeration_coefficient") return &p.bulk_density_drift.aeration_coefficient;
  return nullptr;
}

std::string hex(double v) {
  std::ostringstream s;
  s << std::hexfloat << v;
  return s.str();
}

}  // namespace

std::vector<std::string> dem_parameter_names() {
  return {"pp_restitution",         "pp_static_friction", "pp_rolling_friction",    "pw_restitution",
          "pw_static_friction",     "pw_rolling_friction", "jkr_surface_energy",    "particle_density_kg_m3",
          "pp_rolling_damping_ratio", "pw_rolling_damping_ratio"};
}

DemEvaluator::DemEvaluator(const fs::path& case_card, const std::vector<std::string>& parameter_names, CohesionScalingRule scaling)
    : scaling_(std::move(scaling)) {
  if (!fs::exists(case_card))
    throw InputError("DEM evaluator", "case card '" + case_card.string() + "' does not exist",
                     "name an existing case card (models/cases/*.toml) in the campaign card's [dem] case");
  base_ = load_dem_case(case_card);
  check_names("DEM evaluator (case " + case_card.string() + ")", parameter_names, dem_parameter_names(),
              "rename the campaign card's [[factor]]/[[fixed]] entry; intrinsic properties (moduli, Poisson's ratio) come from "
              "the case's material card");
  if (scaling_.rule != "none" && scaling_.rule != "bulk_stress" && scaling_.rule != "bond_number")
    throw InputError("DEM evaluator", "cohesion scaling rule '" + scaling_.rule + "' is unknown",
                     "use none, bulk_stress or bond_number");
  if (scaling_.rule != "none" && !(scaling_.original_radius_m > 0))
    throw InputError("DEM evaluator", "cohesion scaling '" + scaling_.rule + "' needs original_radius_m > 0 (got " +
                                          format_value(scaling_.original_radius_m) + ")",
                     "give the real particles' radius, e.g. 5e-5 m for the study's 0.1 mm flour");
  // The key covers every input file of the case: a changed material or geometry card never reuses old runs.
  const std::string text = io::read_file(case_card) + "\n--geometry--\n" + io::read_file(base_.geometry_source) +
                           "\n--material--\n" + io::read_file(base_.material_source);
  std::ostringstream v;
  v << "dem-conveyor-1;case=" << sha256_hex(text) << ";scaling=" << scaling_.rule << ":" << hex(scaling_.original_radius_m);
  base_version_ = version_ = v.str();
}

double DemRunLength::duration_s(double speed_rpm) const {
  if (!(std::abs(speed_rpm) > 0))
    throw InputError("DEM evaluator", "a run length in revolutions needs a non-zero speed (got " + format_value(speed_rpm) + " r/min)",
                     "give the run a speed, or a duration in seconds (steady_revolutions = 0)");
  return (warmup_revolutions + steady_revolutions) * 60.0 / std::abs(speed_rpm);
}

void DemEvaluator::set_run_length(DemRunLength length) {
  if (!(length.warmup_revolutions >= 0) || !(length.steady_revolutions >= 0))
    throw InputError("DEM evaluator", "run length " + format_value(length.warmup_revolutions) + " + " +
                                          format_value(length.steady_revolutions) + " revolutions",
                     "give non-negative warm-up and steady revolutions");
  run_length_ = length;
  version_ = base_version_;
  if (run_length_.active()) version_ += ";revolutions=" + hex(run_length_.warmup_revolutions) + "+" + hex(run_length_.steady_revolutions);
  if (run_length_.active() && run_length_.max_revolutions > 0.0) version_ += ";max=" + hex(run_length_.max_revolutions);
}

DemCase DemEvaluator::case_for(const EvaluationInput& input) const {
  DemCase c = base_;
  auto& cc = c.conveyor;
  cc.seed = input.seed;
  cc.speed_rpm = input.speed_rpm;
  if (run_length_.active()) {
    cc.duration_s = run_length_.duration_s(input.speed_rpm);
    // one-revolution batches: as many as the steady revolutions wanted (at least 2, at most the card's)
    cc.batches = std::clamp<std::size_t>(static_cast<std::size_t>(run_length_.steady_revolutions), 2, std::max<std::size_t>(2, cc.batches));
    if (run_length_.max_revolutions > 0.0 && cc.mode == dem::ConveyorMode::full) {
      cc.min_steady_revolutions = run_length_.steady_revolutions;
      cc.max_duration_s = std::max(cc.duration_s, run_length_.max_revolutions * 60.0 / std::abs(input.speed_rpm));
    }
  }
  for (const auto& [name, value] : input.parameters) {
    if (name == "jkr_surface_energy") {
      double gamma = value;
      if (scaling_.rule != "none") {
        const double r = 0.5 * (cc.particles.radius_min_m + cc.particles.radius_max_m);
        const double s = r / scaling_.original_radius_m;
        // Thakur, Ooi & Ahmadian, Powder Technol. 2016: γ' = sγ (bulk stress) or s²γ (Bond number)
        gamma = scaling_.rule == "bulk_stress" ? s * value : s * s * value;
      }
      cc.contacts.particle_particle.surface_energy_j_m2 = gamma;  // the study calibrates no wall adhesion
      continue;
    }
    double* f = dem_field(cc, name);
    if (!f)
      throw InputError("DEM evaluator", "parameter '" + name + "' is not an input of the DEM backend (accepted: " +
                                            join_names(dem_parameter_names()) + ")",
                       "rename the campaign card's parameter");
    *f = value;
  }
  c.density.particles = cc.particles;
  c.density.contacts = cc.contacts;
  return c;
}

EvaluationResult DemEvaluator::evaluate(const EvaluationInput& input) {
  const DemCase c = case_for(input);
  DemRunOptions ro;
  if (!output_dir_.empty()) {
    std::ostringstream dir;
    dir << "run_" << std::hex << mix_seed(input.seed ^ std::hash<std::string>{}(canonical_input(input, backend(), version())));
    ro.out_dir = output_dir_ / dir.str();
    ro.vtk_every = vtk_every_;
  }
  ro.progress = progress_;
  ro.threads = threads_;
  const DemRunOutcome o = run_dem_case(c, ro);  // NumericalError (unstable step) → the runner's solver error
  const auto& r = o.result;
  EvaluationResult res;
  const std::size_t n = r.samples.size();
  if (!std::isfinite(r.mass_flow_kg_s)) {
    res = EvaluationResult::failure_of(FailureKind::not_finite, "steady mass flow " + format_value(r.mass_flow_kg_s));
  } else if (!r.mass_flow.enough_data || 2 * r.mass_flow.warmup_samples > n || !std::isfinite(r.mass_flow_ci_kg_s)) {
    res = EvaluationResult::failure_of(
        FailureKind::no_steady_state,
        "no steady state in " + format_value(r.simulated_time_s) + " s: MSER-5 truncates " + std::to_string(r.mass_flow.warmup_samples) +
            " of " + std::to_string(n) + " samples (more than half, or too few left for " + std::to_string(c.conveyor.batches) +
            " batches); run longer ([run] duration_s of " + c.source + ")");
  } else {
    res = EvaluationResult::success(r.mass_flow_kg_s, r.mass_flow.estimate.standard_error);
  }
  io::Json j = run_record_json(o.record, r);
  if (!ro.out_dir.empty()) j["run_dir"] = ro.out_dir.string();
  res.record_json = j.dump();
  return res;
}

std::vector<std::string> reduced_parameter_names() {
  return {"bulk_density_kg_m3",          "volumetric_efficiency",      "fill_efficiency_slope",   "max_fill",
          "intake_time_constant_s",      "backflow_coefficient",       "efficiency_speed_slope",  "clearance_leak_mass_flow_kg_s",
          "intake_saturation_max_kg_s",  "roll_off_critical_froude",   "roll_off_strength",       "aeration_coefficient"};
}

namespace {
/// The campaign's factor names for the DEM contact parameters → the run-record column names a calibrated reduced
/// card's [[contact]] inputs use.
const std::pair<const char*, const char*> contact_aliases[] = {
    {"pp_restitution", "restitution_pp"},       {"pp_static_friction", "friction_pp"},  {"pp_rolling_friction", "rolling_friction_pp"},
    {"pw_restitution", "restitution_pw"},       {"pw_static_friction", "friction_pw"},  {"pw_rolling_friction", "rolling_friction_pw"},
    {"jkr_surface_energy", "surface_energy_pp_j_m2"}, {"particle_density_kg_m3", "particle_density_kg_m3"}};

/// The card's contact input a parameter name addresses ("" when none).
std::string contact_of(const calib::ReducedModelCard& card, const std::string& name) {
  std::string target = name;
  for (const auto& [alias, column] : contact_aliases)
    if (name == alias) target = column;
  for (const auto& c : card.contacts)
    if (c.name == target) return target;
  return {};
}
}  // namespace

ReducedEvaluator::ReducedEvaluator(calib::ReducedModelCard card, const std::string& card_text,
                                   const std::vector<std::string>& parameter_names, Closure closure,
                                   const std::string& closure_id, std::vector<std::string> closure_inputs)
    : card_(std::move(card)), closure_(std::move(closure)), closure_inputs_(std::move(closure_inputs)) {
  auto accepted = reduced_parameter_names();
  accepted.insert(accepted.end(), closure_inputs_.begin(), closure_inputs_.end());
  for (const auto& c : card_.contacts) accepted.push_back(c.name);  // the card's contact inputs (run-record names)
  for (const auto& [alias, column] : contact_aliases)
    if (!contact_of(card_, alias).empty()) accepted.push_back(alias);
  check_names("reduced evaluator (card '" + card_.name + "')", parameter_names, accepted,
              "vary the reduced model's own parameters, or use a reduced card whose closures take the contact parameters as inputs");
  reduced::validate(card_.parameters);
  version_ = "reduced-steady-1;card=" + sha256_hex(card_text) + (closure_id.empty() ? "" : ";closure=" + closure_id);
}

ReducedEvaluator ReducedEvaluator::from_card_file(const fs::path& card, const std::vector<std::string>& parameter_names) {
  if (!fs::exists(card))
    throw InputError("reduced evaluator", "model card '" + card.string() + "' does not exist",
                     "name an existing reduced-model card (models/reduced/*.toml) in the campaign card's [reduced] card");
  const std::string text = io::read_file(card, 1u << 20);
  auto parsed = calib::read_reduced_model_card(card);
  return ReducedEvaluator(std::move(parsed), text, parameter_names);
}

reduced::ReducedModelParameters ReducedEvaluator::parameters_for(const EvaluationInput& input) const {
  // contact inputs through the card's closures (theta = theta_ref + c (x - x_ref) / x_scale), then direct names
  std::vector<std::pair<std::string, double>> contacts;
  for (const auto& [name, value] : input.parameters)
    if (const auto c = contact_of(card_, name); !c.empty()) contacts.emplace_back(c, value);
  reduced::ReducedModelParameters p = contacts.empty() ? card_.parameters : calib::resolve_card_parameters(card_, contacts);
  for (const auto& [name, value] : input.parameters) {
    if (!contact_of(card_, name).empty()) continue;
    if (double* f = reduced_field(p, name)) {
      *f = value;
      // a value for an option's parameter switches the option on
      if (name == "clearance_leak_mass_flow_kg_s") p.clearance_leak.enabled = true;
      if (name == "intake_saturation_max_kg_s") p.intake_saturation.enabled = true;
      if (name == "roll_off_critical_froude" || name == "roll_off_strength") p.centrifugal_roll_off.enabled = true;
      if (name == "aeration_coefficient") p.bulk_density_drift.enabled = true;
    }
  }
  if (closure_) closure_(p, input);
  reduced::validate(p);  // InputError naming the parameter when a design point leaves the model's domain
  return p;
}

EvaluationResult ReducedEvaluator::evaluate(const EvaluationInput& input) {
  reduced::ReducedModelParameters p;
  try {
    p = parameters_for(input);
  } catch (const InputError& e) {
    return EvaluationResult::failure_of(FailureKind::other, std::string("design point outside the reduced model's domain: ") + e.what());
  }
  const auto s = reduced::solve_steady_state(p, input.speed_rpm);
  if (!std::isfinite(s.mass_flow_kg_s))
    return EvaluationResult::failure_of(FailureKind::not_finite, "steady mass flow " + format_value(s.mass_flow_kg_s));
  auto res = EvaluationResult::success(s.mass_flow_kg_s);
  io::Json j;
  j["speed_rpm"] = s.speed_rpm;
  j["mass_flow_kg_s"] = io::json_number(s.mass_flow_kg_s);
  j["total_holdup_kg"] = io::json_number(s.total_holdup_kg);
  j["mean_residence_time_s"] = io::json_number(s.mean_residence_time_s);
  j["conveying_fill"] = io::json_number(s.conveying_fill);
  j["axial_velocity_m_s"] = io::json_number(s.axial_velocity_m_s);
  j["backflow_kg_s"] = io::json_number(s.backflow_kg_s);
  io::Json used;
  for (const auto& n : reduced_parameter_names()) used[n] = io::json_number(*reduced_field(p, n));
  j["parameters"] = used;
  res.record_json = j.dump();
  return res;
}

std::optional<ReducedEvaluator::FlowUncertainty> ReducedEvaluator::flow_uncertainty(const EvaluationInput& input) const {
  if (card_.uncertainty.empty()) return std::nullopt;
  auto flow_of = [&](const calib::ReducedModelCard& card) {
    ReducedEvaluator ev(*this);
    ev.card_ = card;
    return reduced::solve_steady_state(ev.parameters_for(input), input.speed_rpm).mass_flow_kg_s;
  };
  FlowUncertainty out;
  out.flow_kg_s = flow_of(card_);
  if (!std::isfinite(out.flow_kg_s)) return std::nullopt;
  const auto& u = card_.uncertainty;
  const std::size_t n = u.coefficients.size();
  std::vector<double> gradient(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    // central difference over ±0.1 standard error (the flow is smooth in each coefficient)
    const double h = 0.1 * std::sqrt(std::max(u.covariance[i * n + i], 0.0));
    if (!(h > 0)) continue;
    calib::ReducedModelCard up = card_, down = card_;
    *calib::uncertainty_coefficients(up)[i] += h;
    *calib::uncertainty_coefficients(down)[i] -= h;
    gradient[i] = (flow_of(up) - flow_of(down)) / (2 * h);
  }
  double variance = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) variance += gradient[i] * u.covariance[i * n + j] * gradient[j];
  out.calibration_sd_kg_s = std::sqrt(std::max(variance, 0.0));
  out.residual_sd_kg_s = u.residual_sd_kg_s;
  out.degrees_of_freedom = u.degrees_of_freedom;
  return out;
}

}  // namespace auger::pipeline

// Campaign card schema and loading; the evaluator a card names.
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/pipeline/campaign.hpp"
#include "auger/pipeline/model_evaluators.hpp"
#include "auger/pipeline/models_dir.hpp"

namespace auger::pipeline {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

io::TableSpec make_spec() {
  io::TableSpec root("", "A campaign card: the case, factors, fixed parameters, response, measured target, backend, "
                         "replicates and seeds of a live calibration campaign run by `auger campaign run`.");
  io::TableSpec c("campaign", "What is calibrated, against what, with which model", false, true);
  c.string("title", std::nullopt, {}, "title of the campaign")
      .string("material", "wheat_flour", {}, "material id (free-form for now)")
      .string("geometry", "study_conveyor", {}, "geometry id (free-form for now)")
      .string("run_mode", "full_conveyor", {}, "run mode id, e.g. full_conveyor or periodic_slice (free-form for now)")
      .string("backend", std::nullopt, {"dem", "reduced", "analytic"}, "model behind every run")
      .string("response", "mass_flow_kg_s", {"mass_flow_kg_s"}, "response of every run: steady mass flow")
      .integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max(), "base seed; each run's seed is derived from it, the stage and the run")
      .integer("replicates", 1, 1, 100, "runs per design point with different seeds; the response is their mean")
      .real("confidence", "", 0.95, 0.5, 0.9999, "level of confidence and prediction intervals");
  root.table(c);

  io::TableSpec t("target", "The measurement the campaign calibrates to", false, true);
  t.real("mass_flow_kg_s", "kg/s", 0.805, 0.0, 1e4, "measured steady mass flow (study: 0.805 kg/s)")
      .real("speed_rpm", "r/min", 100.0, 1e-3, 1e4, "screw speed of the measurement (study: 100 r/min)")
      .real("bulk_density_kg_m3", "kg/m^3", 500.13, 1.0, 1e5, "measured loose bulk density (study: 500.13 kg/m^3)");
  root.table(t);

  io::TableSpec f("factor", "One calibrated parameter (screening levels: the study's Table 2; allowed range: Table 1)", true);
  f.string("name", std::nullopt, {}, "parameter name passed to the backend (letters, digits, '_')")
      .string("symbol", std::string{}, {}, "short symbol for reports, e.g. A")
      .string("description", std::string{}, {}, "what the parameter is, in words")
      .string("unit", std::string{}, {}, "unit of the values")
      .real("low", "", std::nullopt, -inf, inf, "screening level coded −1, actual units")
      .real("high", "", std::nullopt, -inf, inf, "screening level coded +1, actual units")
      .real("allowed_min", "", -inf, -inf, inf, "smallest physically allowed value; the path stops before leaving it")
      .real("allowed_max", "", inf, -inf, inf, "largest physically allowed value; the path stops before leaving it")
      .reals("hold", "", std::vector<double>{}, -inf, inf,
             "value used after screening when the factor is not selected: [] = its screening centre, or [value]");
  root.table(f);

  io::TableSpec fx("fixed", "A parameter held fixed throughout (intrinsic properties, geometry, time step ...)", true);
  fx.string("name", std::nullopt, {}, "parameter name passed to the backend")
      .real("value", "", std::nullopt, -inf, inf, "its value")
      .string("unit", std::string{}, {}, "unit of the value")
      .string("description", std::string{}, {}, "what it is");
  root.table(fx);

  io::TableSpec s("screening", "Stage 2: Plackett–Burman screening");
  s.integer("runs", 12, 12, 24, "Plackett–Burman runs (12, 20 or 24); the unused columns are dummies")
      .integer("centre_runs", 1, 0, 10, "centre runs added (the first one gives the centre response of the path)")
      .string("dummy_prefix", "V", {}, "names of the dummy columns: prefix + 1, 2, ...")
      .real("significance_alpha", "", 0.01, 1e-6, 0.5, "a factor is significant when p < alpha against the dummy-column error")
      .integer("max_factors", 3, 2, 7, "at most this many significant factors, by rank, go on to the path and the response surface");
  root.table(s);

  io::TableSpec p("path", "Stage 3: steepest ascent/descent toward the target");
  p.real("base_step_coded", "", 1.0, 1e-3, 10.0, "step of the base factor (the one with the largest |coefficient|) in its screening coded units")
      .integer("steps", 5, 2, 50, "steps after the centre")
      .integer("max_steps", 10, 2, 100, "the path is extended step by step up to this when the best step is its last");
  root.table(p);

  io::TableSpec r("response_surface", "Stage 4: Box–Behnken design, fit, elimination, optimisation");
  r.integer("centre_runs", 3, 1, 10, "centre runs of the Box–Behnken design (pure error)")
      .string("model", "quadratic", {}, "model of the full fit: linear, 2fi, quadratic or a term list")
      .real("alpha_out", "", 0.05, 1e-6, 0.5, "alpha-out of the hierarchical backward elimination")
      .string("solution_rule", "nearest-centre", {"nearest-centre", "least-variance"},
              "which point of the surface ŷ = target is the optimum");
  root.table(r);

  io::TableSpec v("verification", "Stage 5: runs at the optimum");
  v.integer("replicates", 3, 1, 100, "verification runs (different seeds); their mean is compared with the target")
      .string(
          "case", std::string{}, {},
          "DEM case of the verification and of the DEM sweep points (auger study), relative to this card's directory, "
          "e.g. \"../cases/study_full.toml\" (\"\" = the [dem] case)")
      .real("steady_revolutions", "", 0.0, 0.0, 1000.0,
            "screw revolutions of steady flow wanted after the warm-up; run.duration_s = (warmup + steady) · 60 / rpm "
            "(0 = the case's run.duration_s)")
      .real("warmup_revolutions", "", 2.0, 0.0, 1000.0, "revolutions allowed for the start, before the steady ones")
      .real("max_revolutions", "", 0.0, 0.0, 1000.0,
            "full conveyor: when the MSER cut leaves fewer than steady_revolutions, the run goes on by the missing "
            "revolutions, at most to this many in all (0 = no extension; the case's run.min_steady_revolutions)");
  root.table(v);

  io::TableSpec w("speed_sweep", "Stage 6: the calibrated parameters at several speeds");
  w.reals("speeds_rpm", "r/min", std::vector<double>{60, 80, 100, 120, 140}, 1e-3, 1e4, "screw speeds (study: 60–140 r/min)")
      .string("measured_csv", std::string{}, {}, "CSV beside the card with columns speed_rpm, mass_flow_kg_s (\"\" = none)")
      .real("steady_revolutions", "", 0.0, 0.0, 1000.0,
            "revolutions of steady flow of each DEM sweep run after its warm-up (0 = the case's run.duration_s)")
      .real("warmup_revolutions", "", 2.0, 0.0, 1000.0, "revolutions allowed for the start of each DEM sweep run");
  root.table(w);

  io::TableSpec d("dem", "DEM backend only: the case every design point runs (its material card supplies the intrinsic properties)");
  d.string("case", std::string{}, {}, "case card, relative to this card's directory, e.g. \"../cases/study_periodic.toml\"")
      .string("cohesion_scaling", "none", {"none", "bulk_stress", "bond_number"},
              "how jkr_surface_energy (for the real particles) is carried to the case's coarse spheres: as given, "
              "γ' = sγ (bulk cohesive stress) or γ' = s²γ (Bond number), s = case radius / original_radius_m")
      .real("original_radius_m", "m", 5e-5, 1e-9, 1.0, "radius of the real particles (study: 0.1 mm flour)");
  root.table(d);

  io::TableSpec rd("reduced", "Reduced backend only: the model card");
  rd.string("card", std::string{}, {}, "reduced-model card, relative to this card's directory, e.g. \"../reduced/wheat_flour_default.toml\"");
  root.table(rd);

  io::TableSpec a("analytic", "Analytic backend only: y = intercept + Σ linear_j x_j + Σ quadratic_j x_j², x coded on the "
                              "screening ranges, times (speed/target speed)^speed_exponent, plus noise");
  a.real("intercept", "kg/s", 0.0, -inf, inf, "value at the screening centre")
      .reals("linear", "kg/s", std::vector<double>{}, -inf, inf, "one coefficient per factor, card order ([] = all 0)")
      .reals("quadratic", "kg/s", std::vector<double>{}, -inf, inf, "one coefficient per factor, card order ([] = all 0)")
      .real("speed_exponent", "", 1.0, -10, 10, "exponent of the speed ratio")
      .real("noise_sd", "kg/s", 0.0, 0.0, 1e3, "standard deviation of the seeded Gaussian noise");
  root.table(a);
  return root;
}

std::filesystem::path beside_card(const std::string& source, const std::string& name, const std::string& key) {
  const std::filesystem::path rel(name);
  if (rel.is_absolute())
    throw InputError(source, "'" + key + "' = \"" + name + "\" must be relative to the card's directory",
                     "put the file beside the card");
  for (const auto& part : rel)
    if (part == "..")
      throw InputError(source, "'" + key + "' = \"" + name + "\" leaves the card's directory", "put the file beside the card");
  return std::filesystem::path(source).parent_path() / rel;
}
/// A model file (case card, reduced card) named relative to the campaign card; may live in a sibling directory.
std::filesystem::path model_file(const std::string& source, const std::string& name) {
  std::filesystem::path rel(name);
  if (rel.is_absolute()) return rel;
  return std::filesystem::path(source).parent_path() / rel;
}
}  // namespace

const io::TableSpec& campaign_card_spec() {
  static const io::TableSpec spec = make_spec();
  return spec;
}

CampaignCard parse_campaign_card(const std::string& text, const std::string& source) {
  const auto root = io::parse_card(text, source, campaign_card_spec());
  CampaignCard c;
  c.source = source;
  const auto& cp = root.table("campaign");
  c.title = cp.string("title");
  c.material = cp.string("material");
  c.geometry = cp.string("geometry");
  c.run_mode = cp.string("run_mode");
  c.backend = cp.string("backend");
  c.seed = static_cast<std::uint64_t>(cp.integer("seed"));
  c.replicates = static_cast<int>(cp.integer("replicates"));
  c.confidence = cp.real("confidence");
  const auto& t = root.table("target");
  c.target_mass_flow_kg_s = t.real("mass_flow_kg_s");
  c.target_speed_rpm = t.real("speed_rpm");
  c.bulk_density_kg_m3 = t.real("bulk_density_kg_m3");

  std::set<std::string> names;
  for (const auto& f : root.array("factor")) {
    CampaignFactor cf;
    cf.name = f.string("name");
    cf.description = f.string("description");
    cf.unit = f.string("unit");
    cf.low = f.real("low");
    cf.high = f.real("high");
    cf.allowed_min = f.real("allowed_min");
    cf.allowed_max = f.real("allowed_max");
    const auto& h = f.reals("hold");
    const std::string where = source + ": [[factor]] '" + cf.name + "'";
    if (h.size() > 1) throw InputError(where, "hold has " + std::to_string(h.size()) + " values", "give [] or [value]");
    if (h.size() == 1) cf.hold = h[0];
    if (!(cf.low < cf.high))
      throw InputError(where, "low = " + format_value(cf.low) + " is not below high = " + format_value(cf.high), "swap or fix the levels");
    if (cf.low < cf.allowed_min || cf.high > cf.allowed_max)
      throw InputError(where, "screening levels [" + format_value(cf.low) + ", " + format_value(cf.high) +
                                  "] leave the allowed range [" + format_value(cf.allowed_min) + ", " + format_value(cf.allowed_max) + "]",
                       "narrow the levels or widen allowed_min/allowed_max");
    if (!names.insert(cf.name).second) throw InputError(where, "factor named twice", "give every factor its own name");
    c.factors.push_back(cf);
  }
  if (c.factors.size() < 2)
    throw InputError(source, "the card lists " + std::to_string(c.factors.size()) + " factors",
                     "list at least two [[factor]] tables (the study screens seven)");
  for (const auto& f : root.array("fixed")) {
    if (!names.insert(f.string("name")).second)
      throw InputError(source + ": [[fixed]] '" + f.string("name") + "'", "name used twice (as a factor or fixed parameter)",
                       "give every parameter its own name");
    c.fixed.emplace_back(f.string("name"), f.real("value"));
  }
  const auto& s = root.table("screening");
  c.screening_runs = static_cast<int>(s.integer("runs"));
  if (c.screening_runs != 12 && c.screening_runs != 20 && c.screening_runs != 24)
    throw InputError(source + ": [screening] runs", "runs = " + std::to_string(c.screening_runs) + " is not 12, 20 or 24",
                     "use a tabulated Plackett–Burman size");
  if (static_cast<int>(c.factors.size()) > c.screening_runs - 2)
    throw InputError(source + ": [screening] runs", std::to_string(c.factors.size()) + " factors leave fewer than one dummy column in " +
                                                        std::to_string(c.screening_runs) + " runs",
                     "use more runs (20 or 24) so that dummy columns estimate the error");
  c.screening_centre_runs = static_cast<int>(s.integer("centre_runs"));
  c.dummy_prefix = s.string("dummy_prefix");
  c.significance_alpha = s.real("significance_alpha");
  c.max_factors = static_cast<int>(s.integer("max_factors"));
  const auto& p = root.table("path");
  c.base_step_coded = p.real("base_step_coded");
  c.path_steps = static_cast<int>(p.integer("steps"));
  c.path_max_steps = static_cast<int>(p.integer("max_steps"));
  if (c.path_max_steps < c.path_steps) c.path_max_steps = c.path_steps;
  const auto& r = root.table("response_surface");
  c.bbd_centre_runs = static_cast<int>(r.integer("centre_runs"));
  c.model = r.string("model");
  c.alpha_out = r.real("alpha_out");
  c.solution_rule = r.string("solution_rule");
  const auto& v = root.table("verification");
  c.verification_replicates = static_cast<int>(v.integer("replicates"));
  if (!v.string("case").empty()) c.verification_case = model_file(source, v.string("case"));
  c.verification_run_length = {v.real("warmup_revolutions"), v.real("steady_revolutions"), v.real("max_revolutions")};
  const double planned = c.verification_run_length.warmup_revolutions + c.verification_run_length.steady_revolutions;
  if (c.verification_run_length.max_revolutions > 0.0 && c.verification_run_length.max_revolutions < planned) {
    throw InputError(source + ": [verification] max_revolutions",
                     format_value(c.verification_run_length.max_revolutions) +
                         " is fewer than warmup_revolutions + steady_revolutions (" + format_value(planned) + ")",
                     "give 0 (no extension) or at least warmup_revolutions + steady_revolutions");
  }
  const auto& w = root.table("speed_sweep");
  c.sweep_run_length = {w.real("warmup_revolutions"), w.real("steady_revolutions")};
  c.sweep_speeds_rpm = w.reals("speeds_rpm");
  if (!w.string("measured_csv").empty()) c.measured_sweep_csv = beside_card(source, w.string("measured_csv"), "speed_sweep.measured_csv");
  const auto& d = root.table("dem");
  if (!d.string("case").empty()) c.dem_case = model_file(source, d.string("case"));
  c.dem_cohesion_scaling = d.string("cohesion_scaling");
  c.dem_original_radius_m = d.real("original_radius_m");
  if (!root.table("reduced").string("card").empty()) c.reduced_card = model_file(source, root.table("reduced").string("card"));
  if (c.backend == "dem" && c.dem_case.empty())
    throw InputError(source + ": [dem] case", "backend = \"dem\" but no case card is named", "add [dem] case = \"../cases/study_periodic.toml\"");
  if (c.backend == "reduced" && c.reduced_card.empty())
    throw InputError(source + ": [reduced] card", "backend = \"reduced\" but no model card is named",
                     "add [reduced] card = \"../reduced/wheat_flour_default.toml\"");
  const auto& a = root.table("analytic");
  c.analytic_intercept = a.real("intercept");
  c.analytic_linear = a.reals("linear");
  c.analytic_quadratic = a.reals("quadratic");
  c.analytic_speed_exponent = a.real("speed_exponent");
  c.analytic_noise_sd = a.real("noise_sd");
  for (const auto* list : {&c.analytic_linear, &c.analytic_quadratic})
    if (!list->empty() && list->size() != c.factors.size())
      throw InputError(source + ": [analytic]", "a coefficient list has " + std::to_string(list->size()) + " values for " +
                                                    std::to_string(c.factors.size()) + " factors",
                       "give one coefficient per [[factor]], in card order, or []");
  return c;
}

CampaignCard load_campaign_card(const std::filesystem::path& path) {
  return parse_campaign_card(io::read_file(path, 1u << 20), path.string());
}

std::unique_ptr<Evaluator> make_evaluator(const CampaignCard& card) {
  std::vector<std::string> names;
  for (const auto& f : card.factors) names.push_back(f.name);
  for (const auto& [n, v] : card.fixed) names.push_back(n);
  if (card.backend == "dem")
    return std::make_unique<DemEvaluator>(card.dem_case, names, CohesionScalingRule{card.dem_cohesion_scaling, card.dem_original_radius_m});
  if (card.backend == "reduced") return std::make_unique<ReducedEvaluator>(ReducedEvaluator::from_card_file(card.reduced_card, names));
  const CampaignCard c = card;  // the function keeps its own copy of the coefficients
  auto f = [c](const EvaluationInput& in) {
    double y = c.analytic_intercept;
    for (std::size_t j = 0; j < c.factors.size(); ++j) {
      const auto& fac = c.factors[j];
      const double x = (in.parameter(fac.name) - 0.5 * (fac.low + fac.high)) / (0.5 * (fac.high - fac.low));
      if (!c.analytic_linear.empty()) y += c.analytic_linear[j] * x;
      if (!c.analytic_quadratic.empty()) y += c.analytic_quadratic[j] * x * x;
    }
    return y * std::pow(in.speed_rpm / c.target_speed_rpm, c.analytic_speed_exponent);
  };
  std::ostringstream name;
  name << "card-polynomial" << std::hexfloat << ";b0=" << c.analytic_intercept << ";n=" << c.analytic_speed_exponent;
  for (std::size_t j = 0; j < c.factors.size(); ++j)
    name << ";" << c.factors[j].name << "[" << c.factors[j].low << "," << c.factors[j].high << "]:"
         << (c.analytic_linear.empty() ? 0.0 : c.analytic_linear[j]) << "," << (c.analytic_quadratic.empty() ? 0.0 : c.analytic_quadratic[j]);
  return std::make_unique<AnalyticEvaluator>(name.str(), f, c.analytic_noise_sd);
}

std::filesystem::path builtin_campaign_card() { return models_dir() / "campaigns" / "analytic_demo.toml"; }

}  // namespace auger::pipeline

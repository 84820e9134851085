// Synthetic measured data with a planted mechanism (see discrepancy_synth.hpp and docs/discrepancy.md).
// The planted equations are written out here, independently of mechanisms.cpp, from the same physics:
//   clearance_backflow  Q = q - L; intake_saturation Q = q / (1 + q / Q_max);
//   centrifugal_rolloff Q = q (1 - k smax(Fr - Fr_c)), Fr = w^2 R / g (Roberts, Powder Technol. 104 (1999) 56-67);
//   bulk_density_drift  Q = q (1 + beta (x - mean x)), x = hopper_level_m or time_s; moisture Q = q (1 + gamma (w - mean w)).
#include "auger/calib/discrepancy_synth.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "auger/core/error.hpp"
#include "auger/core/math.hpp"

namespace auger::calib {

namespace {

/// Portable draws from mt19937_64 (the standard distributions are implementation-defined).
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : rng_(seed) {}
  double uniform() { return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53; }  ///< (0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) {  ///< uniform on lo..hi inclusive
    return lo + std::min(hi - lo, static_cast<int>(uniform() * (hi - lo + 1)));
  }
  double normal() {  ///< Box–Muller
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 rng_;
};

constexpr double kHingeWidth = 0.02;  ///< smoothing width of the roll-off hinge in Froude units (as in mechanisms.cpp)

std::string fmtv(double v) { return format_value(v); }

const std::vector<std::string>& known_covariates() {
  static const std::vector<std::string> k{std::string(time_column), std::string(hopper_level_column),
                                          std::string(moisture_column)};
  return k;
}

}  // namespace

double study_conveyor_baseline_kg_s(double speed_rpm) {
  const double area_m2 = std::numbers::pi / 4 * (0.12 * 0.12 - 0.035 * 0.035);
  return 0.93 * 500.13 * area_m2 * 0.1 * speed_rpm / 60.0;
}

SyntheticMeasurements synthesise_measurements(const BaselineFlow& baseline, const SyntheticMeasurementSpec& spec) {
  const auto names = standard_mechanism_names();
  if (std::find(names.begin(), names.end(), spec.effect) == names.end()) {
    const auto near = closest_match(spec.effect, names);
    throw InputError("--effect " + spec.effect, "unknown effect '" + spec.effect + "'",
                     near.empty() ? "use one of none, clearance_backflow, intake_saturation, centrifugal_rolloff, "
                                    "bulk_density_drift, moisture_cohesion"
                                  : "did you mean '" + near + "'?");
  }
  for (const auto& c : spec.covariates)
    if (std::find(known_covariates().begin(), known_covariates().end(), c) == known_covariates().end())
      throw InputError("--covariates " + c, "the generator cannot make a covariate '" + c + "'",
                       "use time_s, hopper_level_m or moisture_percent");
  Draws draw(spec.seed);
  SyntheticMeasurements out;
  SyntheticTruth& truth = out.truth;
  truth.effect = spec.effect;
  truth.seed = spec.seed;

  // Design: speed levels, replicates, randomised run order.
  std::vector<double> levels = spec.speeds_rpm;
  if (levels.empty()) {
    const int count = draw.integer(5, 9);
    const double lo = std::round(draw.uniform(40, 70)), hi = std::round(draw.uniform(120, 160));
    for (int i = 0; i < count; ++i) levels.push_back(std::round(lo + (hi - lo) * i / (count - 1)));
  }
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  for (double v : levels)
    if (!(v > 0) || !std::isfinite(v))
      throw InputError("--rpm", "speed " + fmtv(v) + " r/min is not positive", "give speeds above 0, e.g. --rpm 60,80,100,120");
  if (levels.size() < 2)
    throw InputError("--rpm", "only " + std::to_string(levels.size()) + " distinct speed", "give at least 2 speeds (4 for a roll-off)");
  if (spec.replicates < 0)
    throw InputError("--replicates", "replicate count " + std::to_string(spec.replicates) + " is negative", "give 1 or more");
  const int replicates = spec.replicates > 0 ? spec.replicates : draw.integer(2, 5);
  truth.speed_levels_rpm = levels;
  truth.replicates = replicates;
  std::vector<double> rpm;
  for (int r = 0; r < replicates; ++r)
    for (double v : levels) rpm.push_back(v);
  // Fisher–Yates shuffle with the portable integer draw: the run order.
  for (std::size_t i = rpm.size(); i > 1; --i)
    std::swap(rpm[i - 1], rpm[static_cast<std::size_t>(draw.integer(0, static_cast<int>(i) - 1))]);
  const std::size_t n = rpm.size();
  truth.rows = n;

  std::vector<double> q(n);
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = baseline(rpm[i]);
    if (!(q[i] > 0) || !std::isfinite(q[i]))
      throw ModelError("discrepancy synth: the baseline flow at " + fmtv(rpm[i]) + " r/min is " + fmtv(q[i]) +
                       " kg/s; it must be positive (check the card or --baseline-flow)");
  }
  double mean_q = 0;
  for (double v : q) mean_q += v / static_cast<double>(n);
  truth.noise_sd_kg_s = std::isnan(spec.noise_sd_kg_s)
                            ? mean_q * draw.uniform(spec.noise_fraction_min, spec.noise_fraction_max)
                            : spec.noise_sd_kg_s;
  if (!(truth.noise_sd_kg_s > 0) || !std::isfinite(truth.noise_sd_kg_s))
    throw InputError("--noise-sd", "noise SD " + fmtv(truth.noise_sd_kg_s) + " kg/s is not positive",
                     "give the measurement's standard deviation in kg/s, e.g. --noise-sd 0.006");

  // Covariates: always drawn (so a seed's other draws do not depend on which are written), written when asked or
  // when the effect needs them.
  std::vector<double> time(n), level(n), moisture(n);
  for (std::size_t i = 0; i < n; ++i) {
    time[i] = 60.0 * static_cast<double>(i);
    level[i] = draw.uniform(0.2, 0.8);
    moisture[i] = draw.uniform(10.0, 14.0);
  }
  std::vector<std::string> write = spec.covariates;
  const auto wants = [&](std::string_view c) { return std::find(write.begin(), write.end(), c) != write.end(); };
  if (spec.effect == "bulk_density_drift") {
    // The analysis takes hopper_level_m when present, else time_s: plant through the same column.
    truth.covariate = wants(hopper_level_column) || !wants(time_column) ? std::string(hopper_level_column) : std::string(time_column);
  } else if (spec.effect == "moisture_cohesion") {
    truth.covariate = std::string(moisture_column);
  }
  if (!truth.covariate.empty() && !wants(truth.covariate)) write.push_back(truth.covariate);

  // Unit shape of the effect (the change in kg/s at strength 1) and the strength from the magnitude.
  const double magnitude_sigma = std::isnan(spec.magnitude_sigma)
                                     ? draw.uniform(spec.magnitude_sigma_min, spec.magnitude_sigma_max)
                                     : spec.magnitude_sigma;
  const double target_kg_s = magnitude_sigma * truth.noise_sd_kg_s;
  const bool by_magnitude = !std::isnan(spec.magnitude);
  if (spec.effect != "none" && !(by_magnitude ? spec.magnitude > 0 : magnitude_sigma > 0))
    throw InputError(by_magnitude ? "--magnitude" : "--magnitude-sigma",
                     "the effect's size must be positive, got " + fmtv(by_magnitude ? spec.magnitude : magnitude_sigma),
                     "give a positive size (the sign of each mechanism is fixed by its physics)");
  const double q_max = *std::max_element(q.begin(), q.end());
  std::vector<double> planted = q;
  const auto froude = [&](double v) { return froude_number_at(v, spec.settings.flight_radius_m, spec.settings.gravity_m_s2); };
  if (spec.effect == "clearance_backflow") {
    const double leak = by_magnitude ? spec.magnitude : target_kg_s;
    for (std::size_t i = 0; i < n; ++i) planted[i] = q[i] - leak;
    truth.parameters = {{"leak_kg_s", leak}};
  } else if (spec.effect == "intake_saturation") {
    // Largest loss at the largest q: s q^2 / (1 + s q) = E gives s = E / (q (q - E)).
    if (!by_magnitude && !(target_kg_s < q_max))
      throw InputError("--magnitude-sigma", "a saturation loss of " + fmtv(target_kg_s) + " kg/s is not below the largest flow " +
                                                fmtv(q_max) + " kg/s", "give a smaller magnitude or noise");
    const double s = by_magnitude ? 1.0 / spec.magnitude : target_kg_s / (q_max * (q_max - target_kg_s));
    for (std::size_t i = 0; i < n; ++i) planted[i] = q[i] / (1 + s * q[i]);
    truth.parameters = {{"inverse_capacity_s_per_kg", s}, {"max_intake_kg_s", 1 / s}};
  } else if (spec.effect == "centrifugal_rolloff") {
    if (levels.size() < 4)
      throw InputError("--rpm", "a roll-off needs at least 4 speed levels, got " + std::to_string(levels.size()),
                       "give 4 or more speeds");
    double fr_c = spec.critical_froude;
    if (std::isnan(fr_c)) fr_c = froude(levels.front() + draw.uniform(0.30, 0.75) * (levels.back() - levels.front()));
    if (!(fr_c > 0)) throw InputError("--critical-froude", "critical Froude number " + fmtv(fr_c) + " is not positive", "give Fr_c > 0");
    double shape_max = 0;
    for (std::size_t i = 0; i < n; ++i) shape_max = std::max(shape_max, q[i] * smooth_positive_part(froude(rpm[i]) - fr_c, kHingeWidth));
    const double k = by_magnitude ? spec.magnitude : target_kg_s / shape_max;
    for (std::size_t i = 0; i < n; ++i) planted[i] = q[i] * (1 - k * smooth_positive_part(froude(rpm[i]) - fr_c, kHingeWidth));
    truth.parameters = {{"rolloff_slope", k}, {"critical_froude", fr_c}};
  } else if (spec.effect == "bulk_density_drift" || spec.effect == "moisture_cohesion") {
    const auto& x = truth.covariate == time_column ? time : truth.covariate == hopper_level_column ? level : moisture;
    double mean_x = 0;
    for (double v : x) mean_x += v / static_cast<double>(n);
    double shape_max = 0;
    for (std::size_t i = 0; i < n; ++i) shape_max = std::max(shape_max, std::abs(q[i] * (x[i] - mean_x)));
    // Bulk density falls with a lower head (less consolidation) and with moisture (liquid bridges, looser packing):
    // positive beta on the head, negative gamma on moisture; time drift positive (settling). Sign fixed by physics.
    const double sign = spec.effect == "moisture_cohesion" ? -1.0 : 1.0;
    const double c = sign * (by_magnitude ? spec.magnitude : target_kg_s / shape_max);
    for (std::size_t i = 0; i < n; ++i) planted[i] = q[i] * (1 + c * (x[i] - mean_x));
    truth.parameters = {{"coefficient_per_" + truth.covariate, c}};
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!(planted[i] > 0))
      throw InputError(by_magnitude ? "--magnitude" : "--magnitude-sigma",
                       "the planted " + spec.effect + " leaves " + fmtv(planted[i]) + " kg/s at " + fmtv(rpm[i]) + " r/min",
                       "give a smaller effect: it must leave a positive flow");
    truth.largest_effect_kg_s = std::max(truth.largest_effect_kg_s, std::abs(planted[i] - q[i]));
  }
  truth.largest_effect_sigma = truth.largest_effect_kg_s / truth.noise_sd_kg_s;

  std::vector<double> flow(n);
  for (std::size_t i = 0; i < n; ++i) flow[i] = planted[i] + truth.noise_sd_kg_s * draw.normal();
  out.columns = {{std::string(speed_column), rpm}, {std::string(mass_flow_column), flow}, {"baseline_kg_s", q}};
  for (const auto& c : known_covariates())
    if (wants(c) || c == truth.covariate)
      out.columns.push_back({c, c == time_column ? time : c == hopper_level_column ? level : moisture});
  return out;
}

MeasuredData synthetic_measured_data(const SyntheticMeasurements& synthetic) {
  return make_measured_data(synthetic.columns, "baseline_kg_s",
                            "synthetic " + synthetic.truth.effect + " seed " + std::to_string(synthetic.truth.seed));
}

}  // namespace auger::calib

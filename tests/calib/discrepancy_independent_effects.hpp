#pragma once
// Hidden effects for the discrepancy verdict tests, written independently of src/calib (no formula of mechanisms.cpp or
// discrepancy_synth.cpp is used): in-library physics in other functional forms, effects outside the library, and
// noise without an effect (iid or AR(1) in run order). Design per seed: 5-9 speed levels from a lowest speed in
// [40, 70] to a highest in [120, 160] r/min, 2-5 replicates, random run order (time_s = 60 s x position),
// hopper_level_m uniform 0.2-0.8 m and moisture_percent uniform 10-14 % per run, noise SD 0.4-1.5 % of the mean
// flow; the effect's largest |change| over the rows is uniform 4-8 noise SD (the +4 % excess: 4 % of the flow).
// Random numbers: mt19937_64, 53-bit uniforms, Box–Muller normals (the same data on every platform).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "auger/calib/discrepancy_data.hpp"

namespace auger::test::independent {

/// What a verdict must be for the case to count as right.
enum class Expect {
  found,          ///< explained by `mechanism`, or ambiguous with `mechanism` among the tied
  not_confident,  ///< unexplained or ambiguous (never none, never explained)
  none            ///< none
};

struct Case {
  std::string name;  ///< generator below
  Expect expect;
  std::string mechanism;  ///< for Expect::found
};

/// The cases of the scan (docs/discrepancy.md, "Verdict rates").
inline std::vector<Case> verdict_cases() {
  return {{"leak_saturating_in_speed", Expect::found, "clearance_backflow"},
          {"saturation_sharp_knee", Expect::found, "intake_saturation"},
          {"rolloff_power_onset", Expect::found, "centrifugal_rolloff"},
          {"density_janssen_head", Expect::found, "bulk_density_drift"},
          {"moisture_exponential", Expect::found, "moisture_cohesion"},
          {"mid_range_hump", Expect::not_confident, ""},
          {"load_cell_offset_half_way", Expect::not_confident, ""},
          {"loss_at_low_speed_only", Expect::not_confident, ""},
          {"excess_4_percent", Expect::not_confident, ""},
          {"noise_iid", Expect::none, ""},
          {"noise_ar1_rho_0_6", Expect::none, ""}};
}

class Draws {
 public:
  explicit Draws(std::uint64_t seed) : rng_(seed) {}
  double uniform() { return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) { return lo + static_cast<int>(std::floor(uniform() * (hi - lo + 1))); }
  double normal() {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 rng_;
};

/// Linear simulated flow, 0.805 kg/s at 100 r/min.
inline double simulated_kg_s(double rpm) { return 0.00805 * rpm; }

/// Shape of the effect per row (any scale; the generator scales it to the drawn magnitude), as a change of the flow.
/// `position` is the row's place in the run order over the number of rows (0..1).
inline double effect_shape(const std::string& name, double rpm, double q, double level_m, double moisture,
                           double position, double lo_rpm, double hi_rpm, double knee_fraction) {
  const double span = hi_rpm - lo_rpm;
  if (name == "leak_saturating_in_speed") return -(1 - std::exp(-rpm / 15.0));  // back-flow that builds up by ~45 r/min
  if (name == "saturation_sharp_knee") {
    // Q = q / (1 + (q / Q_c)^2)^(1/2): a sharper knee than q / (1 + q / Q_c); Q_c at the knee_fraction speed.
    const double qc = simulated_kg_s(lo_rpm + knee_fraction * span) * 1.5;
    return q / std::sqrt(1 + (q / qc) * (q / qc)) - q;
  }
  if (name == "rolloff_power_onset") {
    const double onset = lo_rpm + knee_fraction * span;
    const double above = std::max(0.0, rpm - onset) / (hi_rpm - onset);
    return -q * std::pow(above, 1.5);
  }
  // Covariate effects are relative to the flow at the campaign's mean state (centred by the caller).
  if (name == "density_janssen_head") return 1 - std::exp(-level_m / 0.4);  // Janssen-type saturation with head
  if (name == "moisture_exponential") return std::exp(-0.25 * (moisture - 12.0));
  if (name == "mid_range_hump") {
    const double centre = lo_rpm + 0.5 * span, width = 0.12 * span;
    return -std::exp(-0.5 * ((rpm - centre) / width) * ((rpm - centre) / width));
  }
  if (name == "load_cell_offset_half_way") return position >= 0.5 ? -1.0 : 0.0;
  if (name == "loss_at_low_speed_only") return -std::exp(-(rpm - lo_rpm) / (0.12 * span));
  if (name == "excess_4_percent") return 0.04 * q;
  return 0.0;
}

struct Generated {
  std::vector<calib::NamedColumn> columns;  ///< rpm, mass_flow_kg_s, sim_kg_s, time_s, hopper_level_m, moisture_percent
  double largest_effect_sigma = 0;
};

inline Generated generate(const std::string& name, std::uint64_t seed) {
  Draws d(seed);
  const int levels = d.integer(5, 9), replicates = d.integer(2, 5);
  const double lo = std::round(d.uniform(40, 70)), hi = std::round(d.uniform(120, 160));
  const double knee_fraction = d.uniform(0.3, 0.6);
  std::vector<double> speeds;
  for (int i = 0; i < levels; ++i) speeds.push_back(std::round(lo + (hi - lo) * i / (levels - 1)));
  std::vector<double> rpm;
  for (int r = 0; r < replicates; ++r) rpm.insert(rpm.end(), speeds.begin(), speeds.end());
  for (std::size_t i = rpm.size() - 1; i > 0; --i)
    std::swap(rpm[i], rpm[static_cast<std::size_t>(d.uniform() * static_cast<double>(i + 1))]);
  const std::size_t n = rpm.size();
  std::vector<double> sim(n), time(n), level(n), moisture(n), shape(n), flow(n);
  double mean_flow = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sim[i] = simulated_kg_s(rpm[i]);
    time[i] = 60.0 * static_cast<double>(i);
    level[i] = d.uniform(0.2, 0.8);
    moisture[i] = d.uniform(10, 14);
    mean_flow += sim[i] / static_cast<double>(n);
  }
  const double noise_sd = d.uniform(0.004, 0.015) * mean_flow;
  const double magnitude_sigma = d.uniform(4, 8);
  double shape_mean = 0;
  for (std::size_t i = 0; i < n; ++i) {
    shape[i] = effect_shape(name, rpm[i], sim[i], level[i], moisture[i],
                            static_cast<double>(i) / static_cast<double>(n), lo, hi, knee_fraction);
    shape_mean += shape[i] / static_cast<double>(n);
  }
  // Covariate effects: Q = q (1 + c (g - mean g)), the simulation right at the campaign's mean state.
  if (name == "density_janssen_head" || name == "moisture_exponential")
    for (std::size_t i = 0; i < n; ++i) shape[i] = sim[i] * (shape[i] - shape_mean);
  double largest = 0;
  for (double s : shape) largest = std::max(largest, std::abs(s));
  const double scale = name == "excess_4_percent" || largest == 0 ? 1.0 : magnitude_sigma * noise_sd / largest;
  const double rho = name == "noise_ar1_rho_0_6" ? 0.6 : 0.0;
  double e = d.normal() * noise_sd;  // stationary start
  Generated g;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) e = rho * e + std::sqrt(1 - rho * rho) * noise_sd * d.normal();
    if (rho == 0 && i > 0) e = noise_sd * d.normal();
    flow[i] = std::max(0.0, sim[i] + scale * shape[i] + e);
    g.largest_effect_sigma = std::max(g.largest_effect_sigma, std::abs(scale * shape[i]) / noise_sd);
  }
  g.columns = {{"rpm", rpm},     {"mass_flow_kg_s", flow},  {"sim_kg_s", sim},
               {"time_s", time}, {"hopper_level_m", level}, {"moisture_percent", moisture}};
  return g;
}

inline calib::MeasuredData generated_data(const std::string& name, std::uint64_t seed) {
  return calib::make_measured_data(generate(name, seed).columns, "sim_kg_s", name + " seed " + std::to_string(seed));
}

}  // namespace auger::test::independent

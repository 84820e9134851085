// The shipped full conveyor (models/cases/study_full.toml, pre-filled, 100 r/min) run long enough for a batch-means
// interval of at least 10 whole revolutions: 20.5 revolutions (12.3 s). The MSER cut of the revolution means may
// take up to half of them (a 12.5-revolution run, 2026-12-20, cut 5 of 12 and kept 7: the pre-fill's transient
// lasts about 3 s), so 20 whole revolutions leave at least 10; the extra half keeps the whole-cycle count clear of
// round-off in the window ends (docs/conveyor.md "Cost": the card's 3.0 s leaves 3 batches, 2 degrees of freedom).
// Checks, each able to fail:
//  * enough data: >= 10 batches of whole revolutions after the warm-up (Schmeiser 1982: 10-30 batches);
//  * the batch means are uncorrelated: |lag-1 correlation| < 2/sqrt(k), the approximate 95 % band of white noise
//    (Box & Jenkins, Time Series Analysis, §2.1.6, Bartlett's formula at lag 1);
//  * stationarity: the first and the second half of the steady revolutions agree (|difference| < 3 standard errors
//    of the difference, Welch);
//  * the interval is useful: 95 % half width below 5 % of the mean;
//  * physics: 0 < mass flow < plug-flow bound at the simulated bulk density, fill ratio · rho_b A p n (full fill,
//    no slip; the choke-fed pitches hold ~1.39 rho_b, so the bound at the card's loose rho_b alone is exceeded:
//    0.910 against 0.8625 kg/s in the 12.5-revolution run, docs/conveyor.md "Against the bounds");
//  * independent recomputation: the sensor's integrated net flow equals the ledger's discharged mass within 3 %
//    (the spheres between the sensor and the removal plane, 2 r_max + 5 mm past the tube end, are in transit:
//    at most an 11 mm slab of a full pitch, about 1.4 % of the discharged mass; 3 % is twice that bound);
//  * the run's mass balance is exact at every output step (run_conveyor throws ModelError otherwise).
// About 30 minutes on two idle cores: label slow.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <cstdio>
#include <filesystem>

#include "auger/dem/conveyor_statistics.hpp"
#include "auger/pipeline/dem_case.hpp"

using namespace auger;

TEST(ConveyorValidationSlow, FullConveyorTwentyRevolutionsGiveATenBatchInterval) {
  const auto card = std::filesystem::path(AUGER_SOURCE_DIR) / "models" / "cases" / "study_full.toml";
  const auto c = pipeline::load_dem_case(card, {{"run.duration_s", "12.3"}});
  pipeline::DemRunOptions options;
  options.threads = 2;
  options.progress = [](const std::string& line) { std::printf("%s\n", line.c_str()); std::fflush(stdout); };
  const auto outcome = pipeline::run_dem_case(c, options);
  const auto& r = outcome.result;
  const auto& ss = r.mass_flow;

  std::printf("mass flow %.4f +- %.4f kg/s (plug-flow bound %.4f at rho_b, %.4f at the simulated bulk density), "
              "steady from %.3f s\n", r.mass_flow_kg_s, r.mass_flow_ci_kg_s, r.plug_flow_bound_kg_s,
              r.fill_ratio.mean * r.plug_flow_bound_kg_s, r.steady_start_s);
  std::printf("cycles %zu, warm-up cycles %zu, batches %zu of %zu revolutions, lag-1 %.3f\n", ss.cycles,
              ss.warmup_cycles, ss.estimate.batches, ss.estimate.batch_size, ss.estimate.lag1_batch_correlation);
  std::printf("fill ratio %.3f +- %.3f, torque %.3f +- %.3f N m, mean overlap %.3f %% of r, %zu steps\n",
              r.fill_ratio.mean, r.fill_ratio.ci_half_width, r.torque_nm.mean, r.torque_nm.ci_half_width,
              100.0 * r.mean_overlap_ratio, r.steps);

  ASSERT_GE(ss.cycles, 20u);
  EXPECT_TRUE(ss.enough_data);
  EXPECT_GE(ss.estimate.batches, 10u);
  ASSERT_GE(ss.estimate.batches, 2u);
  const double k = static_cast<double>(ss.estimate.batches);
  EXPECT_LT(std::abs(ss.estimate.lag1_batch_correlation), 2.0 / std::sqrt(k));
  EXPECT_GT(r.mass_flow_kg_s, 0.0);
  EXPECT_LT(r.mass_flow_kg_s, r.fill_ratio.mean * r.plug_flow_bound_kg_s);
  EXPECT_LT(r.mass_flow_ci_kg_s, 0.05 * r.mass_flow_kg_s);

  // Revolution means recomputed from the samples (the same cycles as the estimate), split in two halves.
  std::vector<double> flow, window_end;
  for (const auto& s : r.samples) {
    flow.push_back(s.mass_flow_kg_s);
    window_end.push_back(s.time_s);
  }
  ASSERT_GE(flow.size(), 2u);
  const double first_start = window_end.front() - r.sample_interval_s;
  const auto cycles = dem::cycle_means(flow, window_end, first_start, r.revolution_period_s);
  ASSERT_EQ(cycles.size(), ss.cycles);
  const std::size_t from = ss.warmup_cycles, mid = from + (cycles.size() - from) / 2, to = cycles.size();
  ASSERT_GE(mid - from, 3u);
  // Each half as batches of one revolution: its mean and standard error s/sqrt(n).
  const auto half = [&](std::size_t a, std::size_t b) {
    const std::vector<double> v(cycles.begin() + static_cast<std::ptrdiff_t>(a),
                                cycles.begin() + static_cast<std::ptrdiff_t>(b));
    return dem::batch_means(v, v.size());
  };
  const auto h1 = half(from, mid), h2 = half(mid, to);
  const double m1 = h1.mean, m2 = h2.mean;
  const double se = std::hypot(h1.standard_error, h2.standard_error);
  std::printf("revolution means:");
  for (double v : cycles) std::printf(" %.4f", v);
  std::printf("\nsteady halves %.4f and %.4f kg/s, difference %.4f, its standard error %.4f\n", m1, m2, m2 - m1, se);
  EXPECT_LT(std::abs(m2 - m1), 3.0 * se);
  // The batch-means mean is the mean of the kept revolutions (one-revolution batches from the end).
  const std::size_t used = ss.estimate.samples_used;
  EXPECT_NEAR(ss.estimate.mean,
              std::accumulate(cycles.end() - static_cast<std::ptrdiff_t>(used), cycles.end(), 0.0) /
                  static_cast<double>(used),
              1e-9 * r.mass_flow_kg_s);

  double sensor_mass = 0.0, t_prev = first_start;
  for (const auto& s : r.samples) {
    sensor_mass += s.mass_flow_kg_s * (s.time_s - t_prev);
    t_prev = s.time_s;
  }
  const double discharged = r.ledger.discharged_mass_kg();
  std::printf("sensor net mass %.4f kg, ledger discharged %.4f kg (%lld spheres), %lld inserted, %lld in the system\n",
              sensor_mass, discharged, static_cast<long long>(r.ledger.discharged_count()),
              static_cast<long long>(r.ledger.inserted_count()), static_cast<long long>(r.in_system_count));
  EXPECT_NEAR(sensor_mass, discharged, 0.03 * discharged);
  EXPECT_EQ(r.ledger.inserted_count(), r.in_system_count + r.ledger.discharged_count());
}

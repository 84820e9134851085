// Google Benchmark of the helicoid screw's contact query on a conveyor-like point cloud (docs/screw-geometry.md
// "Helicoid contact"): the study conveyor (pitch 0.1 m, shaft 0.035 m, flight 0.12 m, thickness 3 mm) and 4000
// sphere centres of radius 3 mm spread uniformly over the free space of one pitch between shaft and a 0.13 m tube
// (centres at least 0.97 R from flight and shaft: the small overlaps of a loaded bed), queried at a screw angle that
// advances every pass as in a run.
// Run: build/release/validation/benchmarks/helicoid/bench_helicoid [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "auger/dem/helicoid.hpp"

namespace {

using auger::dem::HelicoidGeometry;
using auger::dem::HelicoidScrew;
using auger::dem::Vec3;
using auger::dem::WallContact;

constexpr double sphere_radius_m = 0.003;
constexpr double tube_radius_m = 0.065;

HelicoidGeometry slice_geometry() {
  HelicoidGeometry g = HelicoidGeometry::study_conveyor();  // flight over [0, 1] m; the cloud sits in its middle
  return g;
}

std::vector<Vec3> conveyor_cloud(const HelicoidScrew& screw, int count) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double rs = 0.5 * screw.geometry().shaft_diameter_m;
  std::vector<Vec3> pts;
  while (static_cast<int>(pts.size()) < count) {
    const double r_lo = rs + sphere_radius_m, r_hi = tube_radius_m - sphere_radius_m;
    const double r = std::sqrt(r_lo * r_lo + (r_hi * r_hi - r_lo * r_lo) * U(rng));  // uniform over the area
    const double phi = 2.0 * std::numbers::pi * U(rng);
    const Vec3 q{0.45 + 0.1 * U(rng), r * std::cos(phi), r * std::sin(phi)};
    if (screw.closest_point_flight(q, false).signed_distance < 0.97 * sphere_radius_m) continue;
    pts.push_back(q);
  }
  return pts;
}

template <class Query>
void run_queries(benchmark::State& state, Query&& query) {
  HelicoidScrew screw(slice_geometry(), 100.0);
  const std::vector<Vec3> pts = conveyor_cloud(screw, 4000);
  std::vector<WallContact> contacts;
  contacts.reserve(16);
  double time_s = 0.0;
  std::size_t found = 0;
  for (auto _ : state) {
    screw.set_time(time_s);
    time_s += 7.5e-5;  // the slice's time step
    for (const Vec3& q : pts) found += query(screw, q, contacts);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(pts.size()));
  state.counters["contacts_per_query"] =
      static_cast<double>(found) / static_cast<double>(state.iterations() * pts.size());
}

// The engine's query: every contact within the sphere's reach (JKR range 0 here).
void BM_FindContacts(benchmark::State& state) {
  run_queries(state, [](const HelicoidScrew& screw, const Vec3& q, std::vector<WallContact>& contacts) {
    contacts.clear();
    screw.find_contacts(q, sphere_radius_m, 0.0, contacts);
    return contacts.size();
  });
}
BENCHMARK(BM_FindContacts);

// The rejection bound alone (one start).
void BM_FlightLowerBound(benchmark::State& state) {
  run_queries(state, [](const HelicoidScrew& screw, const Vec3& q, std::vector<WallContact>&) {
    return static_cast<std::size_t>(screw.flight_distance_lower_bound(q, 0) < sphere_radius_m);
  });
}
BENCHMARK(BM_FlightLowerBound);

// The exact closest point of the flight (what every query paid before the rejection bound).
void BM_ExactClosestPoint(benchmark::State& state) {
  run_queries(state, [](const HelicoidScrew& screw, const Vec3& q, std::vector<WallContact>&) {
    return static_cast<std::size_t>(screw.closest_point_flight(q, false).signed_distance < sphere_radius_m);
  });
}
BENCHMARK(BM_ExactClosestPoint);

}  // namespace

BENCHMARK_MAIN();

// Google Benchmark of the reduced screw-throughput model against the budgets (issue #5): a steady-state
// prediction <= 1 ms; a 60-140 r/min sweep (5 speeds) and a 15-run Box-Behnken on the surrogate together <= 1 s;
// and the cost of a start-up transient (CVODE BDF, banded analytic Jacobian) for reference.
// Run: build/<dir>/validation/reduced_model/bench_reduced [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <filesystem>

#include "auger/calib/model_card.hpp"
#include "auger/reduced/simulation.hpp"
#include "auger/reduced/steady_state.hpp"
#include "auger/stats/design.hpp"

namespace {

using auger::reduced::ReducedModelParameters;

// The shipped default card (the parameters a user predicts with), cells_per_pitch overridden by the benchmark arg.
ReducedModelParameters card_parameters(int cells_per_pitch) {
  const std::filesystem::path card = std::filesystem::path(AUGER_SOURCE_DIR) / "models/reduced/wheat_flour_default.toml";
  ReducedModelParameters p = auger::calib::read_reduced_model_card(card).parameters;
  p.cells_per_pitch = cells_per_pitch;
  return p;
}

// One steady-state prediction at 100 r/min (budget: 1 ms).
void BM_SteadyPrediction(benchmark::State& state) {
  const ReducedModelParameters p = card_parameters(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(auger::reduced::predict_steady_mass_flow(p, 100.0));
}
BENCHMARK(BM_SteadyPrediction)->Arg(1)->Arg(4)->Unit(benchmark::kMicrosecond);

// The speed sweep 60:140:20 (5 speeds) plus a 15-run Box-Behnken (3 factors: speed 60-140 r/min, volumetric
// efficiency 0.8-1.0, max fill 0.8-1.0, 3 centre points) evaluated on the surrogate; budget: 1 s together.
void BM_SweepAndBoxBehnken(benchmark::State& state) {
  const ReducedModelParameters base = card_parameters(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    double total = 0.0;
    for (double rpm = 60.0; rpm <= 140.0 + 1e-9; rpm += 20.0) total += auger::reduced::predict_steady_mass_flow(base, rpm);
    const auto design = auger::stats::box_behnken(
        {{"speed_rpm", 60.0, 140.0, "r/min"}, {"volumetric_efficiency", 0.8, 1.0, ""}, {"max_fill", 0.8, 1.0, ""}}, 3);
    const Eigen::MatrixXd x = design.actual();
    for (Eigen::Index r = 0; r < x.rows(); ++r) {
      ReducedModelParameters p = base;
      p.volumetric_efficiency = x(r, 1);
      p.max_fill = x(r, 2);
      total += auger::reduced::predict_steady_mass_flow(p, x(r, 0));
    }
    benchmark::DoNotOptimize(total);
  }
  state.counters["evaluations"] = 5 + 15;
}
BENCHMARK(BM_SweepAndBoxBehnken)->Arg(1)->Arg(4)->Unit(benchmark::kMicrosecond);

// Start-up of the empty screw at 100 r/min to end_time_s with 0.1 s output (what `auger reduced transient` runs),
// once per benchmark iteration.
void time_start_up(benchmark::State& state, const ReducedModelParameters& p, double end_time_s) {
  auger::reduced::SimulationOptions options;
  options.end_time_s = end_time_s;
  options.output_interval_s = 0.1;
  for (auto _ : state) {
    const auto trajectory = auger::reduced::simulate(p, auger::reduced::SpeedSchedule::constant(100.0), options);
    benchmark::DoNotOptimize(trajectory.outflow_kg_s.back());
  }
}

void BM_StartUpTransient(benchmark::State& state) {
  time_start_up(state, card_parameters(static_cast<int>(state.range(0))), 20.0);
}
BENCHMARK(BM_StartUpTransient)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

// The main job's card against the one it replaced, side by side (the reduced-model issue's budgets: <= 1 ms per
// steady prediction, <= 10 ms for a 30 s transient from empty): arg 0 wheat_flour_dem.toml (the slice's card: one
// cell per pitch, 0.5 m), arg 1 wheat_flour_full.toml (the full conveyor's: 4 cells per pitch, 0.3 m), each with
// its own cells and at its contact reference point.
ReducedModelParameters main_job_card(int which) {
  const char* name = which == 0 ? "models/reduced/wheat_flour_dem.toml" : "models/reduced/wheat_flour_full.toml";
  return auger::calib::read_reduced_model_card(std::filesystem::path(AUGER_SOURCE_DIR) / name).parameters;
}

void BM_MainJobCardSteady(benchmark::State& state) {
  const ReducedModelParameters p = main_job_card(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(auger::reduced::predict_steady_mass_flow(p, 100.0));
  state.counters["cells"] = p.geometry.screw_length_m / p.geometry.pitch_m * p.cells_per_pitch;
}
BENCHMARK(BM_MainJobCardSteady)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_MainJobCardTransient30s(benchmark::State& state) {
  const ReducedModelParameters p = main_job_card(static_cast<int>(state.range(0)));
  time_start_up(state, p, 30.0);
  state.counters["cells"] = p.geometry.screw_length_m / p.geometry.pitch_m * p.cells_per_pitch;
}
BENCHMARK(BM_MainJobCardTransient30s)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

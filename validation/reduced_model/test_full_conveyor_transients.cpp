// Regression of the full-conveyor transient fits of docs/reduced-model.md ("Full-conveyor transients") on the
// committed DEM truth (models/reduced/truth/full_conveyor/, study_full start-ups from empty): card A (tau_in in
// seconds) and card B (intake per revolution, beta = 1) refitted on the 100 and 140 r/min runs, then compared with
// the held-out 60 and 120 r/min runs. Reference values: the figures of record in the docs, produced by
// validation/reduced_model/fit_full_conveyor.sh. Tolerances: fitted values to 1e-3 relative and errors to 0.1
// percentage point (the fit is deterministic; the slack covers CVODE and libm differences between builds, which
// move the optimum by ~1e-6), so a change of the model, the windowing or the fit shows here.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "auger/calib/model_card.hpp"
#include "auger/calib/transient_calibration.hpp"

namespace {

using namespace auger::calib;
const std::filesystem::path kRoot(AUGER_SOURCE_DIR);
const std::filesystem::path kTruth = kRoot / "models/reduced/truth/full_conveyor";

TransientObservation run(int rpm) {
  return read_dem_transient_run(kTruth / ("startup_" + std::to_string(rpm) + "rpm"), {}).observation;
}

struct Expected {
  double beta;
  double eta0, max_fill, tau_s;
  double held_steady_pct[2], held_start_up_pct[2];  // 60, 120 r/min
};

void check(const Expected& e) {
  auger::reduced::ReducedModelParameters start =
      resolve_card_parameters(read_reduced_model_card(kRoot / "models/reduced/study_full_base.toml"), {});
  start.intake_speed_exponent = e.beta;
  const TransientFit fit =
      fit_transient(start, {"volumetric_efficiency", "max_fill", "intake_time_constant_s"}, {run(100), run(140)});
  ASSERT_TRUE(fit.converged) << fit.status;
  EXPECT_NEAR(fit.parameters.volumetric_efficiency, e.eta0, 1e-3 * e.eta0);
  EXPECT_NEAR(fit.parameters.max_fill, e.max_fill, 1e-3 * e.max_fill);
  EXPECT_NEAR(fit.parameters.intake_time_constant_s, e.tau_s, 1e-3 * e.tau_s);
  const int held[2] = {60, 120};
  for (int k = 0; k < 2; ++k) {
    const TransientComparison c = compare_transient(fit.parameters, run(held[k]));
    EXPECT_NEAR(100.0 * c.steady_flow_relative_error, e.held_steady_pct[k], 0.1) << held[k] << " r/min";
    EXPECT_NEAR(100.0 * c.start_up_flow_rms_relative, e.held_start_up_pct[k], 0.1) << held[k] << " r/min";
  }
}

TEST(FullConveyorTransients, CardAInSecondsReproducesItsFiguresOfRecord) {
  check({0.0, 0.92653, 1.22467, 0.213364, {4.586, -2.447}, {6.335, 3.289}});
}

TEST(FullConveyorTransients, CardBPerRevolutionReproducesItsFiguresOfRecord) {
  check({1.0, 0.949388, 1.99986, 0.786849, {-8.234, -1.392}, {14.246, 2.306}});
}

}  // namespace

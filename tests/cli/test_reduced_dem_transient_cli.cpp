// `auger reduced dem-transient` end to end on a run directory laid out as a DEM run's (run.json + samples.csv).
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "auger/calib/model_card.hpp"
#include "auger/reduced/simulation.hpp"

#include "auger/io/json.hpp"
#include "cli_runner.hpp"

using namespace auger::test;

namespace {

const std::string card = std::string(AUGER_SOURCE_DIR) + "/models/reduced/wheat_flour_default.toml";

// A full-conveyor start-up at 100 r/min laid out as a DEM run, made by the reduced model of the default card with
// a planted volumetric efficiency of 0.8 (the card has 0.933): six samples per revolution of the mean discharge
// flow over each sample and the conveying-section holdup at its end, written at full precision.
constexpr double planted_efficiency = 0.8;

std::filesystem::path write_run(const std::string& name, const std::string& mode) {
  const auto dir = scratch_dir(name);
  write_text(dir / "run.json",
             "{\"case\": \"synthetic\", \"mode\": \"" + mode + "\", \"columns\": {\"rpm\": 100.0}}\n");
  auto p = auger::calib::read_reduced_model_card(card).parameters;
  p.volumetric_efficiency = planted_efficiency;
  auger::reduced::SimulationOptions o;
  o.end_time_s = 24.0;
  o.output_interval_s = 0.1;
  const auto schedule = auger::reduced::SpeedSchedule::constant(100.0);
  const auto tr = auger::reduced::simulate(p, schedule, o);
  const auger::reduced::CompartmentModel model(p, schedule);
  std::ostringstream s;
  s << std::setprecision(17) << "time_s,mass_flow_kg_s,holdup_kg\n";
  std::size_t previous = 0;
  for (std::size_t i = 1; i < tr.time_s.size(); ++i) {
    // Only the outputs on the 0.1 s grid (the trajectory also holds event rows, e.g. its steady-state time).
    const double steps = tr.time_s[i] / o.output_interval_s;
    if (std::abs(steps - std::round(steps)) > 1e-6 || tr.time_s[i] <= tr.time_s[previous] + 1e-9) continue;
    double conveying = 0.0;
    for (Eigen::Index c = model.feed_cell_count(); c < model.cell_count(); ++c)
      conveying += tr.states[i][auger::reduced::CompartmentModel::cell_index(c)];
    const double dt = tr.time_s[i] - tr.time_s[previous];
    s << tr.time_s[i] << "," << (tr.discharged_kg[i] - tr.discharged_kg[previous]) / dt << "," << conveying << "\n";
    previous = i;
  }
  write_text(dir / "samples.csv", s.str());
  return dir;
}

TEST(ReducedDemTransientCli, ComparesAndRefitsTheEfficiencyOnAStartUp) {
  const auto run = write_run("dem_transient", "full");
  const auto r = run_auger("reduced dem-transient " + card + " " + run.string() + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(r.out);
  ASSERT_EQ(j["comparison"].size(), 1u);
  const auto& c = j["comparison"][0];
  ASSERT_EQ(c["window_end_s"].size(), 40u);  // 240 samples of 0.1 s = 40 revolutions of 0.6 s
  // The card's efficiency 0.933 against the planted 0.8: the steady flow is 0.933/0.8 - 1 = 16.6 % high. The card
  // has one cell per pitch: 5 conveying tanks at r_f = 0.8 x 100/60 per s for the data, whose second half starts at
  // 12 s, when the Erlang CDF P(5, 16) = 0.9996: steady to well within the 1 % allowed.
  const double before = c["steady_flow_relative_error"].get<double>();
  EXPECT_NEAR(before, 0.933 / planted_efficiency - 1.0, 0.01);

  const auto out_card = run / "refitted.toml";
  const auto f = run_auger("reduced dem-transient " + card + " " + run.string() +
                           " --fit volumetric_efficiency --out-card " + out_card.string() + " --format json");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const auto jf = auger::io::Json::parse(f.out);
  ASSERT_TRUE(jf["fit"]["converged"].get<bool>());
  // Noise-free data of the same model: the planted value to the integration tolerance.
  EXPECT_NEAR(jf["fit"]["parameters"][0]["value"].get<double>(), planted_efficiency, 1e-4);
  EXPECT_LT(std::abs(jf["fit"]["comparison"][0]["steady_flow_relative_error"].get<double>()), 1e-4);
  ASSERT_TRUE(std::filesystem::exists(out_card));
  const auto p = run_auger("reduced predict " + out_card.string() + " --rpm 100 --format json");
  EXPECT_EQ(p.exit_code, 0) << p.err;
  std::filesystem::remove_all(run);
}

TEST(ReducedDemTransientCli, BadRunsAndMissingOutputAreRefused) {
  const auto periodic = write_run("dem_transient_periodic", "periodic");
  const auto r = run_auger("reduced dem-transient " + card + " " + periodic.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("mode"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("full"), std::string::npos) << r.err;
  const auto full = write_run("dem_transient_nocard", "full");
  const auto n = run_auger("reduced dem-transient " + card + " " + full.string() + " --fit max_fill");
  EXPECT_EQ(n.exit_code, 2);
  EXPECT_NE(n.err.find("--out-card"), std::string::npos) << n.err;
  const auto h = run_auger("reduced dem-transient --help");
  EXPECT_EQ(h.exit_code, 0);
  std::filesystem::remove_all(periodic);
  std::filesystem::remove_all(full);
}

}  // namespace

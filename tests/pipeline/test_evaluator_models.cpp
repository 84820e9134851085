// DEM and reduced-model evaluators: closed-form checks of the reduced steady state, parameter mapping, cohesion
// scaling, failure kinds, and the run record carried through the cache.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "auger/calib/model_card.hpp"
#include "auger/core/error.hpp"
#include "auger/io/json.hpp"
#include "auger/pipeline/campaign.hpp"
#include "auger/pipeline/model_evaluators.hpp"
#include "auger/pipeline/runner.hpp"

namespace fs = std::filesystem;
using namespace auger::pipeline;

namespace {

const fs::path models = fs::path(AUGER_SOURCE_DIR) / "models";

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("auger_evaluator_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Full-fill capacity of the study's screw, from the geometry alone: rho_b * pi/4 (D_f^2 - d_s^2) * p * n.
double capacity_kg_s(double rpm) {
  return 500.13 * std::numbers::pi / 4 * (0.12 * 0.12 - 0.035 * 0.035) * 0.1 * rpm / 60.0;
}

TEST(ReducedEvaluator, SteadyFlowIsEfficiencyTimesFillTimesCapacity) {
  auto ev = ReducedEvaluator::from_card_file(models / "reduced" / "wheat_flour_default.toml", {"volumetric_efficiency", "max_fill"});
  EvaluationInput in;
  in.speed_rpm = 100;
  in.parameters = {{"volumetric_efficiency", 0.8}, {"max_fill", 0.9}};
  const auto r = ev.evaluate(in);
  ASSERT_TRUE(r.ok()) << r.reason;
  // Without back-flow and with a fast intake (tau_in n k = 0.083, deficit ~1e-6) the steady flow is
  // eta0 * phi_max * capacity; 1e-4 relative covers the intake deficit.
  EXPECT_NEAR(r.mass_flow_kg_s / (0.8 * 0.9 * capacity_kg_s(100)), 1.0, 1e-4);
  EXPECT_TRUE(std::isnan(r.std_error_kg_s));  // deterministic model: no standard error
  const auto j = auger::io::Json::parse(r.record_json);
  EXPECT_DOUBLE_EQ(j.at("parameters").at("volumetric_efficiency").get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(j.at("parameters").at("max_fill").get<double>(), 0.9);
  // proportional to speed
  in.speed_rpm = 60;
  EXPECT_NEAR(ev.evaluate(in).mass_flow_kg_s / (0.8 * 0.9 * capacity_kg_s(60)), 1.0, 1e-4);
}

// The delta method against its closed form. With a fast intake and no back-flow the steady flow is
// Q = (eta0 + s (n / n_ref - 1)) phi_max C(n), C the full-fill capacity, so dQ/deta0 = phi_max C and
// dQ/ds = phi_max C (n / n_ref - 1): var Q = (phi_max C)^2 (S00 + 2 g S01 + g^2 S11), g = n / n_ref - 1. The
// tolerance 1e-3 covers the intake deficit (~1e-6) and the central difference's truncation (the flow is linear in
// both coefficients up to that deficit).
TEST(ReducedEvaluator, FlowUncertaintyIsTheDeltaMethodThroughTheCardsCovariance) {
  const auto d = scratch("uncertainty");
  auto card = auger::calib::read_reduced_model_card(models / "reduced" / "wheat_flour_default.toml");
  card.uncertainty.coefficients = {"volumetric_efficiency.base", "volumetric_efficiency.speed"};
  const double s00 = 4e-4, s01 = -1e-4, s11 = 9e-4;
  card.uncertainty.covariance = {s00, s01, s01, s11};
  card.uncertainty.residual_sd_kg_s = 0.012;
  card.uncertainty.degrees_of_freedom = 7;
  auger::calib::write_reduced_model_card(card, d / "c.toml");
  const auto back = auger::calib::read_reduced_model_card(d / "c.toml");  // the table reads back
  ASSERT_EQ(back.uncertainty.covariance.size(), 4u);
  EXPECT_DOUBLE_EQ(back.uncertainty.covariance[1], s01);
  auto ev = ReducedEvaluator::from_card_file(d / "c.toml", {});
  EvaluationInput in;
  in.speed_rpm = 140;
  const auto u = ev.flow_uncertainty(in);
  ASSERT_TRUE(u.has_value());
  const double phi = back.parameters.max_fill, g = 140.0 / back.parameters.reference_speed_rpm - 1.0;
  const double expected = phi * capacity_kg_s(140) * std::sqrt(s00 + 2 * g * s01 + g * g * s11);
  EXPECT_NEAR(u->calibration_sd_kg_s / expected, 1.0, 1e-3);
  EXPECT_DOUBLE_EQ(u->residual_sd_kg_s, 0.012);
  EXPECT_EQ(u->degrees_of_freedom, 7);
  // a hand-set card has no uncertainty
  EXPECT_FALSE(ReducedEvaluator::from_card_file(models / "reduced" / "wheat_flour_default.toml", {}).flow_uncertainty(in));
  // a covariance of the wrong size, or names that do not match the card's closures, are refused naming the table
  std::string text = auger::calib::format_reduced_model_card(card);
  auto bad = text;
  bad.replace(bad.find("-0.0001"), 7, "");
  std::ofstream(d / "bad.toml") << bad;
  EXPECT_THROW(auger::calib::read_reduced_model_card(d / "bad.toml"), auger::InputError);
  card.uncertainty.coefficients = {"volumetric_efficiency.base", "volumetric_efficiency.friction_pw"};  // no contact term
  auger::calib::write_reduced_model_card(card, d / "bad2.toml");
  EXPECT_THROW(auger::calib::read_reduced_model_card(d / "bad2.toml"), auger::InputError);
}

TEST(ReducedEvaluator, UnknownParameterIsRefusedWhenMade) {
  try {
    (void)ReducedEvaluator::from_card_file(models / "reduced" / "wheat_flour_default.toml", {"pp_static_friction"});
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pp_static_friction"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("volumetric_efficiency"), std::string::npos);  // lists the accepted names
  }
  EXPECT_THROW((void)ReducedEvaluator::from_card_file(models / "reduced" / "no_such_card.toml", {}), auger::InputError);
}

TEST(ReducedEvaluator, PointOutsideTheModelDomainIsAFailedPoint) {
  auto ev = ReducedEvaluator::from_card_file(models / "reduced" / "wheat_flour_default.toml", {"max_fill"});
  EvaluationInput in;
  in.parameters = {{"max_fill", -0.5}};
  const auto r = ev.evaluate(in);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.reason.find("max_fill"), std::string::npos) << r.reason;
}

TEST(ReducedEvaluator, VersionChangesWithTheCardText) {
  const auto dir = scratch("version");
  const auto card = models / "reduced" / "wheat_flour_default.toml";
  std::string text;
  {
    std::ifstream f(card);
    text.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto a = ReducedEvaluator::from_card_file(card, {});
  const auto pos = text.find("volumetric_efficiency = 0.933");
  ASSERT_NE(pos, std::string::npos);
  std::string changed = text;
  changed.replace(pos, 29, "volumetric_efficiency = 0.934");
  std::ofstream(dir / "c.toml") << changed;
  auto b = ReducedEvaluator::from_card_file(dir / "c.toml", {});
  EXPECT_NE(a.version(), b.version());
}

TEST(DemEvaluator, MapsTheStudyFactorsOntoTheCaseAndScalesCohesion) {
  const auto case_card = models / "cases" / "tiny_periodic.toml";
  DemEvaluator ev(case_card, {"pp_static_friction", "pw_rolling_friction", "jkr_surface_energy"}, {"bond_number", 5e-5});
  EvaluationInput in;
  in.speed_rpm = 120;
  in.seed = 42;
  in.parameters = {{"pp_static_friction", 0.33}, {"pw_rolling_friction", 0.12}, {"jkr_surface_energy", 0.2}};
  const auto c = ev.case_for(in);
  EXPECT_DOUBLE_EQ(c.conveyor.contacts.particle_particle.friction, 0.33);
  EXPECT_DOUBLE_EQ(c.conveyor.contacts.particle_wall.rolling_friction, 0.12);
  EXPECT_DOUBLE_EQ(c.conveyor.speed_rpm, 120);
  EXPECT_EQ(c.conveyor.seed, 42u);
  // Bond-number rule: gamma' = s^2 gamma, s = case mean radius / 5e-5 m (Thakur et al. 2016)
  const double r = 0.5 * (c.conveyor.particles.radius_min_m + c.conveyor.particles.radius_max_m);
  const double s = r / 5e-5;
  EXPECT_NEAR(c.conveyor.contacts.particle_particle.surface_energy_j_m2, s * s * 0.2, 1e-12 * s * s);
  // the wall adhesion stays the material card's (the study calibrates none)
  EXPECT_EQ(c.conveyor.contacts.particle_wall.surface_energy_j_m2, ev.base_case().conveyor.contacts.particle_wall.surface_energy_j_m2);
  DemEvaluator bulk(case_card, {"jkr_surface_energy"}, {"bulk_stress", 5e-5});
  EXPECT_NEAR(bulk.case_for(in).conveyor.contacts.particle_particle.surface_energy_j_m2, s * 0.2, 1e-12 * s);
  EXPECT_NE(ev.version(), bulk.version());  // the scaling rule enters the cache key
}

TEST(DemEvaluator, RunLengthInRevolutionsSetsDurationAndBatchesPerSpeed) {
  const auto case_card = models / "cases" / "study_full.toml";
  DemEvaluator ev(case_card, {});
  EvaluationInput in;
  in.seed = 1;
  const std::string version_before = ev.version();
  ev.set_run_length({2.0, 10.0});
  EXPECT_NE(ev.version(), version_before);  // runs of another length are never taken from the cache
  for (double rpm : {60.0, 100.0, 140.0}) {
    in.speed_rpm = rpm;
    const auto c = ev.case_for(in);
    EXPECT_NEAR(c.conveyor.duration_s, 12.0 * 60.0 / rpm, 1e-12) << rpm;  // (2 + 10) revolutions of 60/n s
    EXPECT_EQ(c.conveyor.batches, 10u) << rpm;                            // one batch per steady revolution
    EXPECT_EQ(c.conveyor.min_steady_revolutions, 0.0) << rpm;             // no extension asked
  }
  // With max_revolutions the run may go on to that many revolutions until its cut leaves the steady ones asked.
  const std::string version_fixed = ev.version();
  ev.set_run_length({2.0, 10.0, 16.0});
  EXPECT_NE(ev.version(), version_fixed);  // an extensible run is another run for the cache
  in.speed_rpm = 120.0;
  const auto extensible = ev.case_for(in);
  EXPECT_NEAR(extensible.conveyor.duration_s, 12.0 * 0.5, 1e-12);
  EXPECT_EQ(extensible.conveyor.min_steady_revolutions, 10.0);
  EXPECT_NEAR(extensible.conveyor.max_duration_s, 16.0 * 0.5, 1e-12);
  ev.set_run_length({1.5, 3.0});
  in.speed_rpm = 80;
  EXPECT_NEAR(ev.case_for(in).conveyor.duration_s, 4.5 * 0.75, 1e-12);
  EXPECT_EQ(ev.case_for(in).conveyor.batches, 3u);
  ev.set_run_length({});  // inactive: the card's own duration
  EXPECT_EQ(ev.version(), version_before);
  EXPECT_DOUBLE_EQ(ev.case_for(in).conveyor.duration_s, ev.base_case().conveyor.duration_s);
  EXPECT_THROW(ev.set_run_length({-1.0, 3.0}), auger::InputError);
  ev.set_run_length({1.0, 3.0});
  in.speed_rpm = 0;
  EXPECT_THROW(ev.case_for(in), auger::InputError);  // revolutions need a speed
}

TEST(CampaignCard, StudyCardVerifiesOnTheFullConveyorForTenRevolutions) {
  const auto c = load_campaign_card(models / "campaigns" / "wheat_flour_study.toml");
  EXPECT_EQ(c.verification_case.filename(), "study_full.toml");
  EXPECT_GE(c.verification_run_length.steady_revolutions, 10.0);
  // its run goes on when the cut leaves fewer than 10 steady revolutions
  EXPECT_GT(c.verification_run_length.max_revolutions,
            c.verification_run_length.warmup_revolutions + c.verification_run_length.steady_revolutions);
  EXPECT_TRUE(c.sweep_run_length.active());
  EXPECT_GE(c.sweep_speeds_rpm.size(), 5u);
}

TEST(DemEvaluator, RefusesUnknownNamesAndMissingCases) {
  const auto case_card = models / "cases" / "tiny_periodic.toml";
  EXPECT_THROW(DemEvaluator(case_card, {"particle_shear_modulus_pa"}), auger::InputError);
  EXPECT_THROW(DemEvaluator(models / "cases" / "no_such_case.toml", {}), auger::InputError);
  EXPECT_THROW(DemEvaluator(case_card, {}, {"bond_number", 0.0}), auger::InputError);
}

// A copy of the tiny case with another [run] table, beside absolute geometry/material paths.
fs::path tiny_case_with_run(const fs::path& dir, const std::string& run_table) {
  const auto p = dir / "case.toml";
  std::ofstream(p) << "name = \"tiny_variant\"\nmode = \"periodic\"\ngeometry = \"" << (models / "geometries" / "study_conveyor.toml").string()
                   << "\"\nmaterial = \"" << (models / "materials" / "test_coarse_spheres.toml").string()
                   << "\"\n[operation]\nspeed_rpm = 150.0\n[periodic]\nfill_level = 0.3\n" << run_table;
  return p;
}

TEST(DemEvaluator, TinyRunGivesASteadyFlowWithItsStandardErrorAndRecord) {
  const auto case_card = models / "cases" / "tiny_periodic.toml";
  DemEvaluator ev(case_card, {"pp_static_friction"});
  EvaluationInput in;
  in.speed_rpm = 150;
  in.seed = 3;
  in.parameters = {{"pp_static_friction", 0.4}};
  const auto r = ev.evaluate(in);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GT(r.mass_flow_kg_s, 0.0);
  // a periodic slice cannot carry more than the plug-flow bound rho_b A p n at its fill level (≤ 1 × bound)
  const auto j = auger::io::Json::parse(r.record_json);
  const auto& cols = j.at("columns");
  EXPECT_LE(r.mass_flow_kg_s, cols.at("plug_flow_bound_kg_s").get<double>());
  EXPECT_DOUBLE_EQ(cols.at("friction_pp").get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(cols.at("mass_flow_kg_s").get<double>(), r.mass_flow_kg_s);
  EXPECT_GT(r.std_error_kg_s, 0.0);
  EXPECT_TRUE(std::isfinite(r.std_error_kg_s));
}

TEST(DemEvaluator, TooShortARunIsNoSteadyState) {
  const auto dir = scratch("short");
  // 0.06 s sampled every 0.02 s: 3 samples for 5 batches — MSER-5/batch means cannot give a steady mean
  const auto card = tiny_case_with_run(dir, "[run]\nduration_s = 0.06\nsample_interval_s = 0.02\noutput_interval_s = 0.02\nbatches = 5\n");
  DemEvaluator ev(card, {});
  EvaluationInput in;
  in.speed_rpm = 150;
  const auto r = ev.evaluate(in);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.failure, FailureKind::no_steady_state) << r.reason;
}

TEST(Runner, RecordTravelsThroughTheCache) {
  const auto dir = scratch("record");
  auto ev = ReducedEvaluator::from_card_file(models / "reduced" / "wheat_flour_default.toml", {"max_fill"});
  RunnerOptions o;
  o.cache_dir = dir / "cache";
  EvaluationInput in;
  in.parameters = {{"max_fill", 0.95}};
  Runner first(ev, o);
  const auto a = first.run({in}, "t");
  Runner second(ev, o);
  const auto b = second.run({in}, "t");
  ASSERT_TRUE(b[0].cached);
  EXPECT_EQ(a[0].result.record_json, b[0].result.record_json);
  EXPECT_FALSE(b[0].result.record_json.empty());
}

TEST(CampaignCard, DemBackendNeedsAnExistingCase) {
  const auto dir = scratch("card");
  const std::string base = R"([campaign]
title = "t"
backend = "dem"
[target]
[[factor]]
name = "pp_static_friction"
low = 0.2
high = 0.4
[[factor]]
name = "pw_static_friction"
low = 0.2
high = 0.4
)";
  EXPECT_THROW((void)parse_campaign_card(base, (dir / "a.toml").string()), auger::InputError);  // no [dem] case
  const auto card = parse_campaign_card(base + "[dem]\ncase = \"missing_case.toml\"\n", (dir / "a.toml").string());
  try {
    (void)make_evaluator(card);
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_case.toml"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

TEST(ReducedCampaign, DemoCardReachesTheTarget) {
  const auto dir = scratch("reduced_campaign");
  const auto card = load_campaign_card(models / "campaigns" / "reduced_demo.toml");
  CampaignOptions o;
  o.out_dir = dir;
  o.charts = false;
  const auto out = run_campaign(card, o);
  // deterministic model: the verification run is the model itself at the optimum, which the fitted quadratic put
  // at the target; over a path step's box the quadratic's error is a fraction of a per cent
  EXPECT_LT(std::abs(out.verification_error_percent), 1.0);
  EXPECT_TRUE(out.failed.empty());
  EXPECT_GE(out.selected.size(), 2u);
  // volumetric efficiency and max fill multiply the capacity: both must be selected
  EXPECT_NE(std::find(out.selected.begin(), out.selected.end(), "volumetric_efficiency"), out.selected.end());
  EXPECT_NE(std::find(out.selected.begin(), out.selected.end(), "max_fill"), out.selected.end());
}

}  // namespace

namespace {

TEST(ReducedCampaign, UnreachableTargetReportsTheClosestPoint) {
  const auto dir = scratch("unreachable");
  auto card = load_campaign_card(models / "campaigns" / "reduced_demo.toml");
  // the flow cannot exceed the full-fill capacity rho_b A p n = 0.8625 kg/s at 100 r/min (closed form, the
  // study's screw): a target of 2 kg/s is out of reach whatever the parameters
  card.target_mass_flow_kg_s = 2.0;
  CampaignOptions o;
  o.out_dir = dir;
  o.charts = false;
  const auto out = run_campaign(card, o);
  EXPECT_FALSE(out.target_reached);
  EXPECT_LE(out.optimum.prediction.value, capacity_kg_s(100) * 1.01);
  EXPECT_GE(out.optimum.prediction.value, out.optimum.range.max - 1e-9);  // the closest point: the surface's maximum
  bool noted = false;
  for (const auto& n : out.notes) noted = noted || n.find("closest achievable point") != std::string::npos;
  EXPECT_TRUE(noted);
}

}  // namespace

namespace {

TEST(ReducedEvaluator, CalibratedCardTakesTheStudyFactorsAsContactInputs) {
  const auto card_path = models / "reduced" / "coarse_spheres_dem.toml";
  auto ev = ReducedEvaluator::from_card_file(card_path, {"pp_static_friction", "pw_static_friction"});
  const auto card = auger::calib::read_reduced_model_card(card_path);
  EvaluationInput in;
  in.speed_rpm = 100;
  in.parameters = {{"pp_static_friction", 0.6}, {"pw_static_friction", 0.3}};
  // the same as the card's own resolution with its run-record names (independent path through calib)
  const auto expected = auger::calib::resolve_card_parameters(card, {{"friction_pp", 0.6}, {"friction_pw", 0.3}});
  const auto got = ev.parameters_for(in);
  EXPECT_DOUBLE_EQ(got.volumetric_efficiency, expected.volumetric_efficiency);
  EXPECT_DOUBLE_EQ(got.max_fill, expected.max_fill);
  EXPECT_DOUBLE_EQ(got.backflow_coefficient, expected.backflow_coefficient);
  EXPECT_TRUE(ev.evaluate(in).ok());
  // a contact parameter the card has no input for is refused
  EXPECT_THROW((void)ReducedEvaluator::from_card_file(card_path, {"pp_restitution"}), auger::InputError);
}

}  // namespace

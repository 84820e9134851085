// The zero-friction, no-cohesion limit of a periodic slice. Without friction on the flight nothing drags the
// spheres round with the screw and without friction on the tube and between spheres nothing resists their axial
// motion: the bed stays at the bottom of the tube (gravity), and the flight slides under it and pushes it one lead
// per revolution, ṁ = M·n·p/L, with a mean axial velocity p·n; the screw then only does the work that the
// collisions dissipate, so its drive torque falls far below that of the frictional slice (Roberts, Powder Technol.
// 104 (1999) 56: the screw's torque is the friction on flight and casing plus lifting). Spheres larger than the
// clearance (tiny_periodic: 10 mm) so that no leakage blurs the kinematic limit.
#include <gtest/gtest.h>

#include <cstdio>

#include "auger/pipeline/dem_case.hpp"

using namespace auger;

TEST(ConveyorValidation, ZeroFrictionNoCohesionSliceIsPushedOneLeadPerRevolutionWithLittleTorque) {
  const std::string card = std::string(AUGER_SOURCE_DIR) + "/models/cases/tiny_periodic.toml";
  const pipeline::CardOverrides common = {{"run.duration_s", "0.6"}, {"run.sample_interval_s", "0.01"},
                                          {"run.batches", "10"}, {"operation.speed_rpm", "120"}};
  pipeline::CardOverrides frictionless = common;
  for (const char* pair : {"particle_particle", "particle_wall"}) {
    for (const char* key : {"friction", "rolling_friction", "surface_energy_j_m2"}) {
      frictionless.emplace_back(std::string(pair) + "." + key, "0");
    }
  }
  pipeline::CardOverrides frictional = common;
  frictional.emplace_back("particle_wall.friction", "0.6");
  frictional.emplace_back("particle_particle.friction", "0.6");
  const auto smooth = pipeline::run_dem_case(pipeline::load_dem_case(card, frictionless), {});
  const auto rough = pipeline::run_dem_case(pipeline::load_dem_case(card, frictional), {});
  const auto& r = smooth.result;
  const double n = 120.0 / 60.0, p = 0.1;
  const double kinematic = r.in_system_mass_kg * n * p / p;  // one-lead slice: L = p
  // Tolerance: the 95 % batch-means CI plus 3 % for the start-up left in the record.
  EXPECT_NEAR(r.mass_flow_kg_s, kinematic, r.mass_flow_ci_kg_s + 0.03 * kinematic)
      << "DEM " << r.mass_flow_kg_s << " +- " << r.mass_flow_ci_kg_s << " kg/s, M n = " << kinematic;
  EXPECT_NEAR(r.axial_velocity_m_s.mean, p * n, r.axial_velocity_m_s.ci_half_width + 0.03 * p * n);
  // The frictional slice needs several times the torque (measured: see docs/conveyor.md); 0.5 leaves room.
  EXPECT_GT(rough.result.torque_nm.mean, 0.0);
  EXPECT_LT(r.torque_nm.mean, 0.5 * rough.result.torque_nm.mean)
      << "frictionless " << r.torque_nm.mean << " N m, frictional " << rough.result.torque_nm.mean << " N m";
  std::printf("zero-friction limit: mdot %.5g +- %.3g kg/s (M n %.5g), v_ax %.4g m/s (p n %.4g), torque %.4g N m "
              "vs frictional %.4g N m (mdot %.5g)\n",
              r.mass_flow_kg_s, r.mass_flow_ci_kg_s, kinematic, r.axial_velocity_m_s.mean, p * n, r.torque_nm.mean,
              rough.result.torque_nm.mean, rough.result.mass_flow_kg_s);
}

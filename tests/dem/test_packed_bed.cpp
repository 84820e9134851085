// Packed-bed benchmark set-up (issue #3): lattice sizes, bad counts, and a small bed that settles to rest
// with the floor carrying its weight.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>

#include "auger/core/error.hpp"
#include "auger/dem/packed_bed.hpp"

using namespace auger::dem;

TEST(PackedBed, LatticeSizesOfTheIssue) {
  const PackedBedLattice small = packed_bed_lattice(20480);
  EXPECT_EQ(small.nx, 32);
  EXPECT_EQ(small.ny, 32);
  EXPECT_EQ(small.nz, 20);
  const PackedBedLattice large = packed_bed_lattice(100820);
  EXPECT_EQ(large.nx, 71);
  EXPECT_EQ(large.count(), 100820u);
  EXPECT_EQ(packed_bed_lattice(320).nx, 4);
}

TEST(PackedBed, CountsThatAreNotNSquaredTimesTwentyAreRejected) {
  EXPECT_THROW(packed_bed_lattice(20000), auger::InputError);  // 1000 per layer is not a square
  EXPECT_THROW(packed_bed_lattice(20481), auger::InputError);  // not a multiple of 20
  EXPECT_THROW(packed_bed_lattice(180), auger::InputError);    // 3x3x20: periodic box shorter than 2 cutoffs
  EXPECT_THROW(packed_bed_lattice(0), auger::InputError);
}

TEST(PackedBed, LatticeIsJitteredWithinBoundsAndSeeded) {
  PackedBedSpec spec;
  spec.particles = 320;
  auto a = make_packed_bed_simulation(spec);
  auto b = make_packed_bed_simulation(spec);
  add_packed_bed_lattice(*a, spec);
  add_packed_bed_lattice(*b, spec);
  ASSERT_EQ(a->particles().size(), 320u);
  double max_jitter = 0.0, max_speed = 0.0;
  for (std::size_t i = 0; i < 320; ++i) {
    EXPECT_EQ(a->particles().position_m[i], b->particles().position_m[i]);  // same seed, same bed
    const Vec3 x = a->particles().position_m[i];
    for (int axis = 0; axis < 3; ++axis) {
      const double site = (std::floor(x[axis] / spec.lattice_spacing_m) + 0.5) * spec.lattice_spacing_m;
      max_jitter = std::max(max_jitter, std::abs(x[axis] - site));
      max_speed = std::max(max_speed, std::abs(a->particles().velocity_m_s[i][axis]));
    }
  }
  EXPECT_LE(max_jitter, spec.jitter_m);
  EXPECT_GT(max_jitter, 0.5 * spec.jitter_m);  // 960 uniform draws: the largest is near the bound
  EXPECT_LE(max_speed, spec.initial_speed_m_s);
  EXPECT_GT(max_speed, 0.9 * spec.initial_speed_m_s);
}

TEST(PackedBed, SmallBedSettlesAndTheFloorCarriesItsWeight) {
  PackedBedSpec spec;
  spec.particles = 320;  // 4 x 4 x 20
  auto sim = make_packed_bed_simulation(spec);
  add_packed_bed_lattice(*sim, spec);
  // The benchmark's 2.5e-12 J takes this small bed (like LAMMPS's 20k bed) past 40,000 steps; 1e-11 J
  // (v_rms ~ 2 mm/s) is reached well before and is as good for the force balance below.
  const double threshold = 1e-11;
  const SettleOutcome outcome = settle_packed_bed(*sim, threshold, 40000, 1000);
  ASSERT_TRUE(outcome.settled) << "KE per particle " << outcome.kinetic_energy_per_particle_j << " J after "
                               << outcome.steps << " steps";
  EXPECT_LT(outcome.kinetic_energy_per_particle_j, threshold);
  // Force balance at rest: the floor carries N m g. The residual KE (< 1e-11 J, v_rms ~ 2 mm/s) leaves
  // accelerations of order v/t_contact, which average out over the bed; 2 % allows for that.
  const double mass = PackedBedMaterial::density_kg_m3 * 4.0 / 3.0 * std::numbers::pi *
                      std::pow(PackedBedMaterial::radius_m, 3);
  const double weight = 320.0 * mass * 9.81;
  EXPECT_NEAR(sim->wall_loads().at(0).force_n.z, -weight, 0.02 * weight);
  // A settled frictional monodisperse bed: mean coordination between the isostatic frictional limit (4) less
  // the loose top and floor layers, and the frictionless limit 6.
  const double z = packed_bed_coordination(*sim);
  EXPECT_GT(z, 3.0);
  EXPECT_LT(z, 6.5);
  for (const Vec3& x : sim->particles().position_m) EXPECT_GT(x.z, 0.5 * PackedBedMaterial::radius_m);
}

TEST(PackedBed, LammpsDataFileGivesTheSameSpheresInIdOrder) {
  // A LAMMPS write_data file written here from a known lattice (ids shuffled, one image flag set, velocities
  // in a separate section) must come back as the same spheres in id order, the imaged one unwrapped.
  PackedBedSpec spec;
  spec.particles = 320;
  auto reference = make_packed_bed_simulation(spec);
  add_packed_bed_lattice(*reference, spec);
  const auto& p = reference->particles();
  const double lx = 4 * spec.lattice_spacing_m;
  const std::string path = std::string(AUGER_BINARY_DIR) + "/test_packed_bed_lammps.data";
  {
    std::ofstream f(path);
    f.precision(17);
    f << "LAMMPS data file via write_data, version 29 Sep 2021, timestep = 0\n\n320 atoms\n1 atom types\n\n"
      << "0 " << lx << " xlo xhi\n0 " << lx << " ylo yhi\n0 0.176 zlo zhi\n\nAtoms # sphere\n\n";
    for (std::size_t k = 0; k < 320; ++k) {
      const std::size_t i = (k * 7) % 320;  // shuffled order (7 and 320 are coprime)
      const int image = i == 5 ? 1 : 0;     // sphere 5 stored one box length to the left, image flag +1
      f << i + 1 << " 1 " << 2.0 * p.radius_m[i] << " 1320 " << p.position_m[i].x - image * lx << " "
        << p.position_m[i].y << " " << p.position_m[i].z << " " << image << " 0 0\n";
    }
    f << "\nVelocities\n\n";
    for (std::size_t i = 0; i < 320; ++i) {
      f << i + 1 << " " << p.velocity_m_s[i].x << " " << p.velocity_m_s[i].y << " " << p.velocity_m_s[i].z
        << " 0 0 " << 0.5 * static_cast<double>(i) << "\n";
    }
  }
  auto loaded = make_packed_bed_simulation(spec);
  add_lammps_sphere_data(*loaded, spec, path);
  ASSERT_EQ(loaded->particles().size(), 320u);
  for (std::size_t i = 0; i < 320; ++i) {
    // 17 significant digits round-trip exactly; the unwrapped sphere is within round-off of x − L + L.
    EXPECT_NEAR(loaded->particles().position_m[i].x, p.position_m[i].x, 1e-15) << i;
    EXPECT_EQ(loaded->particles().position_m[i].z, p.position_m[i].z) << i;
    EXPECT_EQ(loaded->particles().velocity_m_s[i], p.velocity_m_s[i]) << i;
    EXPECT_EQ(loaded->particles().angular_velocity_rad_s[i].z, 0.5 * static_cast<double>(i)) << i;
    EXPECT_EQ(loaded->particles().radius_m[i], PackedBedMaterial::radius_m);
  }
  PackedBedSpec other = spec;
  other.particles = 20480;
  auto wrong_size = make_packed_bed_simulation(other);
  EXPECT_THROW(add_lammps_sphere_data(*wrong_size, other, path), auger::InputError);
  {
    std::ofstream f(path);
    f << "LAMMPS data file\n\n2 atoms\n\nAtoms # sphere\n\n1 1 0.002 1320 0 0 zero 0 0 0\n";
  }
  auto broken = make_packed_bed_simulation(spec);
  EXPECT_THROW(add_lammps_sphere_data(*broken, spec, path), auger::IoError);
  EXPECT_THROW(add_lammps_sphere_data(*broken, spec, path + ".missing"), auger::IoError);
  std::remove(path.c_str());
}

TEST(PackedBed, TimedRunsAreTimedOneAfterTheOtherAndTheFastestIsReported) {
  // run_vs_lammps.sh times two runs per code, as bench.in does, and reports the faster of each: the figures
  // must be those of the fastest run, and the runs must continue one another (the particle-steps add up).
  PackedBedBenchmarkOptions o;
  o.spec.particles = 320;
  o.steps = 30;
  o.relax_steps = 0;
  o.settle_max_steps = 50;
  o.timed_runs = 3;
  const PackedBedBenchmarkResult r = run_packed_bed_benchmark(o);
  ASSERT_EQ(r.run_wall_s.size(), 3u);
  double fastest = r.run_wall_s[0];
  for (const double s : r.run_wall_s) {
    EXPECT_GT(s, 0.0);
    fastest = std::min(fastest, s);
  }
  EXPECT_EQ(r.wall_s, fastest);
  EXPECT_DOUBLE_EQ(r.particle_steps_per_s, 320.0 * 30.0 / fastest);
  EXPECT_EQ(r.steps, 30u);

  // Three runs of 30 steps leave the bed where one of 90 does (the same steps, timed in three pieces).
  PackedBedBenchmarkOptions once = o;
  once.steps = 90;
  once.timed_runs = 1;
  const PackedBedBenchmarkResult one = run_packed_bed_benchmark(once);
  EXPECT_EQ(one.run_wall_s.size(), 1u);
  EXPECT_EQ(one.kinetic_energy_per_particle_j, r.kinetic_energy_per_particle_j);

  o.timed_runs = 0;
  EXPECT_THROW(run_packed_bed_benchmark(o), auger::InputError);
}

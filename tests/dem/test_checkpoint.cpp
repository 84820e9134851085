// Checkpoint/restart: a restarted run continues the original one; damaged or foreign files are refused.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "auger/core/error.hpp"
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"

using namespace auger::dem;

namespace {

std::unique_ptr<Simulation> make_case(bool with_particles, TangentialLaw tangential = TangentialLaw::mindlin) {
  SimulationSettings s;
  s.model.tangential = tangential;
  const double w = 0.01;
  s.box = Box{{0, 0, 0}, {w, w, 0.03}, {true, true, false}};
  s.model.normal = NormalLaw::jkr;
  s.model.rolling = RollingLaw::epsd;
  auto sim = std::make_unique<Simulation>(s);
  const int m = sim->add_material(Material{"soft", 2500.0, 5e6, 0.3});
  InteractionProperties props;
  props.restitution = 0.4;
  props.friction = 0.5;
  props.rolling_friction = 0.1;
  props.surface_energy_j_m2 = 0.05;
  sim->set_interaction(m, m, props);
  sim->add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m));
  if (with_particles) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ur(0.8e-3, 1.0e-3), uv(-0.1, 0.1);
    for (int layer = 0; layer < 3; ++layer) {
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
          sim->add_particle({(i + 0.5) * 2.5e-3, (j + 0.5) * 2.5e-3, (layer + 0.6) * 2.1e-3},
                            {uv(rng), uv(rng), 0.0}, ur(rng), m);
        }
      }
    }
  }
  return sim;
}

std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("auger_dem_") + name + "_" + std::to_string(::getpid()))).string();
}

}  // namespace

namespace {

/// Runs the case with `law` until histories exist, checkpoints, restarts a fresh copy from the file and checks
/// both runs agree to 1e-12 m after 500 further steps.
void expect_restart_continues_the_run(TangentialLaw law, const char* file_name) {
  auto original = make_case(true, law);
  original->initialize();
  while (original->time_s() < 0.02) original->step();  // particles have landed: wall and pair histories exist
  EXPECT_GT(original->active_contacts(), 20u);
  const std::string path = temp_path(file_name);
  original->write_checkpoint(path);
  // Written through auger::write_file_atomic: no temporary file ("<name>.tmp.<pid>-<random>") stays beside it.
  const std::string temporary_prefix = std::filesystem::path(path).filename().string() + ".tmp";
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
    EXPECT_NE(e.path().filename().string().rfind(temporary_prefix, 0), 0u) << e.path();
  }
  auto restarted = make_case(false, law);
  restarted->read_checkpoint(path);
  EXPECT_EQ(restarted->time_s(), original->time_s());
  EXPECT_EQ(restarted->time_step_s(), original->time_step_s());
  ASSERT_EQ(restarted->particles().size(), original->particles().size());
  for (int s = 0; s < 500; ++s) {
    original->step();
    restarted->step();
  }
  // Same state to round-off: the restart rebuilds the neighbour list at another moment, which can change the
  // order in which pair forces are summed (last-bit differences, amplified a little over 500 steps).
  // Without the stored springs and forces the difference would be O(the spring displacement) ~ 1e-6 m.
  std::vector<Vec3> xa(original->particles().size()), xb(original->particles().size());
  for (std::size_t i = 0; i < xa.size(); ++i) {
    xa[original->particles().id[i]] = original->particles().position_m[i];
    xb[restarted->particles().id[i]] = restarted->particles().position_m[i];
  }
  for (std::size_t k = 0; k < xa.size(); ++k) EXPECT_LT(norm(xa[k] - xb[k]), 1e-12) << "id " << k;
  std::filesystem::remove(path);
}

}  // namespace

TEST(Checkpoint, RestartContinuesTheRun) { expect_restart_continues_the_run(TangentialLaw::mindlin, "restart.ckpt"); }

// Format version 2 stores every field of the contact history (for_each_history_field), so a run with the
// history-rich Mindlin–Deresiewicz slot (branch, turning-point loads T*, T**) restarts onto the same branches
// (with the branch and T*, T** dropped on reading, as version 1 did, positions differ by up to 1e-6 m).
TEST(Checkpoint, RestartContinuesAMindlinDeresiewiczRun) {
  expect_restart_continues_the_run(TangentialLaw::mindlin_deresiewicz, "restart_md.ckpt");
}

TEST(Checkpoint, DamagedAndForeignFilesAreRefused) {
  auto sim = make_case(true);
  sim->initialize();
  sim->run_steps(10);
  const std::string path = temp_path("damaged.ckpt");
  sim->write_checkpoint(path);
  const auto size = std::filesystem::file_size(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size / 2));
    f.put('\x5a');
  }
  auto target = make_case(false);
  EXPECT_THROW(target->read_checkpoint(path), auger::IoError);
  std::filesystem::resize_file(path, size / 3);
  EXPECT_THROW(target->read_checkpoint(path), auger::IoError);
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << "not a checkpoint at all, just some text";
  }
  EXPECT_THROW(target->read_checkpoint(path), auger::IoError);
  EXPECT_THROW(target->read_checkpoint(temp_path("does_not_exist.ckpt")), auger::IoError);
  std::filesystem::remove(path);
}

// Found by review while fuzzing the readers (docs/reliability.md): a particle or pair count that does not fit the
// file used to reach vector::reserve and threw std::length_error / bad_alloc instead of an IoError. The count is
// patched and the checksum recomputed (same 64-bit FNV-1a loop and constants as src/dem/checkpoint.cpp), so that
// only the count check can refuse the file.
TEST(Checkpoint, CountsLargerThanTheFileAreRefused) {
  auto sim = make_case(true);
  sim->initialize();
  sim->run_steps(5);
  const std::string path = temp_path("huge_count.ckpt");
  sim->write_checkpoint(path);
  std::vector<unsigned char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 80u);
  // magic 8 | u32 version | u32 marker | f64 time | f64 dt | u32 next_id | u64 rebuilds | f64 mass | u64 count = 60
  const std::size_t n_offset = 60;
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data() + n_offset, sizeof n);
  ASSERT_EQ(n, 48u);  // make_case(true) inserts 3 x 4 x 4 particles
  const std::uint64_t huge = std::uint64_t{1} << 60;
  std::memcpy(bytes.data() + n_offset, &huge, sizeof huge);
  const std::size_t payload = bytes.size() - sizeof(std::uint64_t);
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a 64-bit offset basis (Fowler, Noll, Vo)
  for (std::size_t k = 0; k < payload; ++k) {
    hash ^= bytes[k];
    hash *= 1099511628211ULL;
  }
  std::memcpy(bytes.data() + payload, &hash, sizeof hash);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  auto target = make_case(false);
  EXPECT_THROW(target->read_checkpoint(path), auger::IoError);
  std::filesystem::remove(path);
}

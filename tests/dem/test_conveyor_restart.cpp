// Restart equivalence of a conveyor run: a run stopped at a checkpoint and resumed from it ends in the same state
// as the uninterrupted run with the same checkpoints — every flow sample, the ledger, the residence times, the
// step count and every particle position bit for bit (fixed thread count) — for the full conveyor (factory RNG,
// spheres discharged and deleted from the engine, sensors) and the periodic slice. A damaged or foreign state file is refused. What a
// SIGKILL while a checkpoint is being written leaves behind (a half-filled staging directory beside the checkpoint
// directory, auger/core/atomic_file.hpp) is ignored by the resume and removed; a disk that fills up while a later
// checkpoint is written stops the run with an IoError and keeps the last good checkpoint, which resumes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/dem/conveyor.hpp"
#include "soft_conveyor.hpp"

using namespace auger::dem;
namespace fs = std::filesystem;

namespace {

// A fresh directory per test and name: the test's own name is part of it, so that tests running at the same time
// (ctest -j) never share one (two tests that call check_restart on the same case once clobbered each other's).
fs::path scratch(const std::string& name) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string owner = test != nullptr ? std::string(test->name()) + "_" : std::string();
  // The process id too: two builds testing on one machine at once must not share (and clobber) a directory.
  auto d = fs::temp_directory_path() /
           ("auger_conveyor_restart_" + owner + name + "_" + std::to_string(static_cast<long>(::getpid())));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The tiny soft-sphere conveyor of test_conveyor.cpp (r = 5 mm, E = 5 MPa), short.
ConveyorCase tiny(ConveyorMode mode) {
  ConveyorCase c = auger::test_conveyor::soft_sphere_conveyor();
  c.name = mode == ConveyorMode::full ? "tiny_full" : "tiny_periodic";
  c.mode = mode;
  c.periodic_pitches = 1;
  c.fill_level = 0.3;
  c.particles.radius_min_m = 0.0045;  // a size range, so the factory's radius draws are part of the state
  c.sample_interval_s = 0.02;
  c.output_interval_s = 0.04;
  c.batches = 5;
  if (mode == ConveyorMode::full) {
    c.screw.flight_start_m = c.screw.shaft_start_m = c.tube_start_m = 0.0;
    c.screw.flight_end_m = c.screw.shaft_end_m = c.tube_end_m = 0.15;
    c.feed_length_m = 0.07;
    c.hopper.width_m = 0.08;
    c.hopper.height_m = 0.06;
    c.hopper.max_per_feed = 40;
    c.hopper.feed_interval_s = 0.04;
    c.duration_s = 0.96;
  } else {
    c.duration_s = 0.4;
  }
  return c;
}

struct Final {
  ConveyorResult result;
  std::map<std::uint32_t, Vec3> position;  // at the last output step, by id
  std::map<std::uint32_t, Vec3> velocity;
};

Final run(const ConveyorCase& c, const ConveyorRunControl& control) {
  Final out;
  ConveyorObserver obs;
  obs.on_output = [&](const ConveyorFrame& f) {
    out.position.clear();
    out.velocity.clear();
    for (std::size_t i = 0; i < f.particles->size(); ++i) {
      out.position[f.particles->id[i]] = f.particles->position_m[i];
      out.velocity[f.particles->id[i]] = f.particles->velocity_m_s[i];
    }
  };
  out.result = run_conveyor(c, obs, control);
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_identical(const Final& a, const Final& b) {
  const ConveyorResult &x = a.result, &y = b.result;
  EXPECT_EQ(x.steps, y.steps);
  ASSERT_EQ(x.samples.size(), y.samples.size());
  for (std::size_t k = 0; k < x.samples.size(); ++k) {
    const FlowSample &s = x.samples[k], &t = y.samples[k];
    SCOPED_TRACE("sample " + std::to_string(k));
    EXPECT_TRUE(same_bits(s.time_s, t.time_s));
    EXPECT_TRUE(same_bits(s.mass_flow_kg_s, t.mass_flow_kg_s)) << s.mass_flow_kg_s << " vs " << t.mass_flow_kg_s;
    EXPECT_TRUE(same_bits(s.forward_kg_s, t.forward_kg_s));
    EXPECT_TRUE(same_bits(s.backflow_kg_s, t.backflow_kg_s));
    EXPECT_TRUE(same_bits(s.axial_velocity_m_s, t.axial_velocity_m_s));
    EXPECT_TRUE(same_bits(s.load_torque_nm, t.load_torque_nm));
    EXPECT_TRUE(same_bits(s.kinetic_energy_j, t.kinetic_energy_j));
    EXPECT_EQ(s.contact_count, t.contact_count);
    EXPECT_EQ(s.particle_count, t.particle_count);
  }
  EXPECT_TRUE(same_bits(x.mass_flow_kg_s, y.mass_flow_kg_s));
  EXPECT_TRUE(same_bits(x.mass_flow_ci_kg_s, y.mass_flow_ci_kg_s));
  EXPECT_EQ(x.ledger.inserted_count(), y.ledger.inserted_count());
  EXPECT_EQ(x.ledger.discharged_count(), y.ledger.discharged_count());
  EXPECT_TRUE(same_bits(x.ledger.inserted_mass_kg(), y.ledger.inserted_mass_kg()));
  EXPECT_EQ(x.ledger.checks(), y.ledger.checks());
  EXPECT_EQ(x.residence_count, y.residence_count);
  EXPECT_TRUE(same_bits(x.residence_time_mean_s, y.residence_time_mean_s) ||
              (std::isnan(x.residence_time_mean_s) && std::isnan(y.residence_time_mean_s)));
  EXPECT_EQ(x.particles_total, y.particles_total);
  ASSERT_EQ(a.position.size(), b.position.size());
  std::size_t differing = 0;
  for (const auto& [id, p] : a.position) {
    const Vec3& q = b.position.at(id);
    const Vec3& v = a.velocity.at(id);
    const Vec3& w = b.velocity.at(id);
    if (!same_bits(p.x, q.x) || !same_bits(p.y, q.y) || !same_bits(p.z, q.z) || !same_bits(v.x, w.x) ||
        !same_bits(v.y, w.y) || !same_bits(v.z, w.z)) {
      ++differing;
    }
  }
  EXPECT_EQ(differing, 0u) << "particles whose final position or velocity differs";
}

/// Plants what a writer killed while publishing leaves beside `dir`: a staging directory of a dead process with a
/// truncated engine checkpoint, a garbage state file and a temporary file. Returns its path.
fs::path plant_kill_leftover(const fs::path& dir) {
  const pid_t pid = ::fork();  // a pid that has exited, as the killed writer's has
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const fs::path staging = dir.string() + ".staging-" + std::to_string(pid) + "-0badc0de";
  fs::create_directories(staging);
  const auto size = fs::file_size(dir / "engine.ckpt");
  fs::copy_file(dir / "engine.ckpt", staging / "engine.ckpt");
  fs::resize_file(staging / "engine.ckpt", size / 2);
  std::ofstream(staging / "conveyor.state") << "auger-conveyor-state 1\ncase tiny_periodic\ntime 1e9\n";
  std::ofstream(staging / "conveyor.state.tmp.1-2") << "half";
  return staging;
}

/// Siblings of `dir` whose name starts with its name and a dot (staging or ".previous" leftovers).
std::vector<std::string> leftovers_beside(const fs::path& dir) {
  std::vector<std::string> found;
  const std::string prefix = dir.filename().string() + ".";
  for (const auto& e : fs::directory_iterator(dir.parent_path())) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) found.push_back(name);
  }
  return found;
}

void check_restart(ConveyorMode mode, std::size_t every, std::size_t stop_after, bool with_kill_leftover = false,
                   double prefill = 0.0, bool extended = false) {
  ConveyorCase c = tiny(mode);
  c.prefill_fill_level = prefill;
  if (prefill > 0.0) c.name += "_prefilled";
  if (extended) {  // 2 revolutions planned, 3 steady ones asked after the cut: the run goes on
    c.duration_s = 2 * 60.0 / c.speed_rpm;
    c.min_steady_revolutions = 3;
    c.max_duration_s = 6 * 60.0 / c.speed_rpm;
  }
  const fs::path dir_a = scratch(c.name + "_a"), dir_b = scratch(c.name + "_b");
  ConveyorRunControl uninterrupted;
  uninterrupted.threads = 1;
  uninterrupted.checkpoint_every = every;
  uninterrupted.checkpoint_dir = dir_a.string();
  const Final a = run(c, uninterrupted);
  ASSERT_FALSE(a.result.interrupted);
  if (extended) {
    ASSERT_GE(a.result.extensions, 1u);
    ASSERT_GT(a.result.simulated_time_s, c.duration_s + 0.32);  // the stop below falls inside the extension
  }

  ConveyorRunControl first = uninterrupted;
  first.checkpoint_dir = dir_b.string();
  first.stop_after_checkpoints = stop_after;
  const Final part = run(c, first);
  ASSERT_TRUE(part.result.interrupted);
  EXPECT_LT(part.result.simulated_time_s, a.result.simulated_time_s);
  if (extended) {
    EXPECT_GT(part.result.simulated_time_s, c.duration_s);
  }
  EXPECT_TRUE(fs::exists(dir_b / "engine.ckpt"));
  EXPECT_TRUE(fs::exists(dir_b / "conveyor.state"));

  EXPECT_TRUE(leftovers_beside(dir_b).empty()) << ::testing::PrintToString(leftovers_beside(dir_b));
  const fs::path leftover = with_kill_leftover ? plant_kill_leftover(dir_b) : fs::path();

  ConveyorRunControl second = uninterrupted;
  second.checkpoint_dir = dir_b.string();
  second.resume_dir = dir_b.string();
  const Final b = run(c, second);
  ASSERT_FALSE(b.result.interrupted);
  EXPECT_GT(b.result.resumed_at_s, 0.0);
  expect_identical(a, b);
  EXPECT_EQ(a.result.extensions, b.result.extensions);
  if (with_kill_leftover) {
    EXPECT_FALSE(fs::exists(leftover)) << "the killed writer's staging directory stayed";
  }
  EXPECT_TRUE(leftovers_beside(dir_b).empty()) << ::testing::PrintToString(leftovers_beside(dir_b));
  EXPECT_TRUE(leftovers_beside(dir_a).empty()) << ::testing::PrintToString(leftovers_beside(dir_a));
  fs::remove_all(dir_a);
  fs::remove_all(dir_b);
}

}  // namespace

TEST(ConveyorRestart, FullConveyorResumedMidwayMatchesTheUninterruptedRunBitForBit) {
  // Checkpoints every 8 output steps (0.32 s); stopped after the second (0.64 s), when spheres have been
  // discharged, deleted from the engine and fed again.
  check_restart(ConveyorMode::full, 8, 2);
}

TEST(ConveyorRestart, ExtendedFullConveyorResumedInItsExtensionMatchesTheUninterruptedRun) {
  // 2 revolutions (0.8 s) planned and extended (run.min_steady_revolutions): checkpoints every 0.32 s, stopped
  // after the third (0.96 s), past the planned end; the resumed run must end where the uninterrupted one ends.
  check_restart(ConveyorMode::full, 8, 3, false, 0.0, true);
}

TEST(ConveyorRestart, PrefilledFullConveyorResumedMidwayMatchesTheUninterruptedRunBitForBit) {
  // The pre-filled start discharges from the first revolution on: many deletions before the checkpoint.
  check_restart(ConveyorMode::full, 8, 2, false, 0.6);
}

TEST(ConveyorRestart, PeriodicSliceResumedMidwayMatchesTheUninterruptedRunBitForBit) {
  check_restart(ConveyorMode::periodic, 4, 1);
}

TEST(ConveyorRestart, HalfWrittenStagingLeftOverByAKillIsIgnoredAndRemovedOnResume) {
  check_restart(ConveyorMode::periodic, 4, 1, true);
}

TEST(ConveyorRestart, DiskFullAtALaterCheckpointStopsCleanlyAndKeepsTheLastGoodOne) {
  const ConveyorCase c = tiny(ConveyorMode::periodic);
  const fs::path dir_a = scratch("diskfull_a"), dir_b = scratch("diskfull_b"), dir_c = scratch("diskfull_c");
  ConveyorRunControl control;
  control.threads = 1;
  control.checkpoint_every = 2;  // several checkpoints in the 0.4 s run
  control.checkpoint_dir = dir_a.string();
  const Final a = run(c, control);
  // The files of the first checkpoint; later ones are larger (more flow samples in conveyor.state).
  ConveyorRunControl first = control;
  first.checkpoint_dir = dir_b.string();
  first.stop_after_checkpoints = 1;
  ASSERT_TRUE(run(c, first).result.interrupted);
  std::uintmax_t largest = 0;
  for (const auto& e : fs::directory_iterator(dir_b)) largest = std::max(largest, fs::file_size(e.path()));
  std::uintmax_t largest_final = 0;
  for (const auto& e : fs::directory_iterator(dir_a)) largest_final = std::max(largest_final, fs::file_size(e.path()));
  ASSERT_GT(largest_final, largest + 64) << "the later checkpoints must be larger for this fault to hit them";

  // A full disk, simulated by a file-size limit just above the first checkpoint's files in a forked child
  // (SIGXFSZ ignored, so write(2) fails with EFBIG the way it fails with ENOSPC). Child exit codes: 0 the run
  // stopped with an IoError, 1 it finished, 2 another exception, 3 the limit could not be set.
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit limit{};
    ::getrlimit(RLIMIT_FSIZE, &limit);
    limit.rlim_cur = static_cast<rlim_t>(largest + 64);
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(3);
    ConveyorRunControl faulty = control;
    faulty.checkpoint_dir = dir_c.string();
    int code = 1;
    try {
      run_conveyor(c, {}, faulty);
    } catch (const auger::IoError& e) {
      code = std::string(e.what()).find(dir_c.string()) != std::string::npos ? 0 : 4;
    } catch (...) {
      code = 2;
    }
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the child died of signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  ASSERT_EQ(WEXITSTATUS(status), 0) << "1: finished despite the full disk; 2: not an IoError; 4: path not named";
  // The first checkpoint is whole and untouched (byte for byte the one of the run stopped there), nothing else.
  for (const char* name : {"engine.ckpt", "conveyor.state"}) {
    std::ifstream x(dir_b / name, std::ios::binary), y(dir_c / name, std::ios::binary);
    const std::string bx((std::istreambuf_iterator<char>(x)), {}), by((std::istreambuf_iterator<char>(y)), {});
    EXPECT_EQ(bx, by) << name;
  }
  EXPECT_TRUE(leftovers_beside(dir_c).empty()) << ::testing::PrintToString(leftovers_beside(dir_c));
  // and it resumes to the uninterrupted result.
  ConveyorRunControl resume = control;
  resume.checkpoint_dir = dir_c.string();
  resume.resume_dir = dir_c.string();
  const Final b = run(c, resume);
  expect_identical(a, b);
  for (const auto& d : {dir_a, dir_b, dir_c}) fs::remove_all(d);
}

TEST(ConveyorRestart, DamagedOrForeignStateIsRefused) {
  const ConveyorCase c = tiny(ConveyorMode::periodic);
  const fs::path dir = scratch("damaged");
  ConveyorRunControl first;
  first.threads = 1;
  first.checkpoint_every = 2;
  first.checkpoint_dir = dir.string();
  first.stop_after_checkpoints = 1;
  ASSERT_TRUE(run_conveyor(c, {}, first).interrupted);
  // Another case cannot resume it.
  ConveyorCase other = c;
  other.name = "another_case";
  ConveyorRunControl resume;
  resume.resume_dir = dir.string();
  EXPECT_THROW(run_conveyor(other, {}, resume), auger::InputError);
  // A truncated state file is an IoError, not a crash or a silent restart.
  const fs::path state = dir / "conveyor.state";
  const auto size = fs::file_size(state);
  fs::resize_file(state, size / 2);
  EXPECT_THROW(run_conveyor(c, {}, resume), auger::IoError);
  // A version-1 state (the parking lattice) is refused with the reason and what to do.
  std::ofstream(state) << "auger-conveyor-state 1\ncase tiny_periodic\n";
  try {
    run_conveyor(c, {}, resume);
    ADD_FAILURE() << "a version-1 state was accepted";
  } catch (const auger::IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("version 1"), std::string::npos) << what;
    EXPECT_NE(what.find("rerun"), std::string::npos) << what;
  }
  // No state at all.
  fs::remove(state);
  EXPECT_THROW(run_conveyor(c, {}, resume), auger::IoError);
  fs::remove_all(dir);
}

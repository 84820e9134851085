// Crash consistency of `auger dem run` (issue #8): the real executable runs models/cases/tiny_periodic.toml with a
// restart checkpoint at every output step and is killed with SIGKILL at seeded random moments, several times per
// trial; each time, every file it left under the output directory must be whole (JSON parses, CSV parses with a
// rectangular table, no checkpoint that the resumed run refuses), and the run is resumed from its checkpoint (or
// started afresh when it died before the first one). The final run.json of every trial must equal that of an
// uninterrupted run with the same options, number for number (the driver re-reads every checkpoint it writes, so
// an uninterrupted run takes the same path as a resumed one; see src/dem/conveyor.cpp).
//
// The harness is the campaign's (tests/pipeline/test_campaign.cpp: fork, SIGKILL, resume, compare), applied to the
// executable instead of a function. Kill moments are uniform in (0.02, 0.9) × the uninterrupted wall time, divided
// by the attempt number (a resumed run has less left to do), so some land before the first checkpoint, some between
// checkpoints and some during the final moves.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/csv.hpp"

namespace fs = std::filesystem;

namespace {

/// True when `nobody` may walk down to `p` (every ancestor has the others-search bit): the tests that drop root
/// need it; a checkout under a mode-0700 directory (mktemp -d) does not give it.
bool unprivileged_can_reach(const fs::path& p) {
  for (fs::path a = fs::absolute(p); a != a.root_path(); a = a.parent_path())
    if ((fs::status(a).permissions() & fs::perms::others_exec) == fs::perms::none) return false;
  return true;
}

// The executable of this build tree; AUGER_EXE may name another one (e.g. to test a release build).
const fs::path auger_exe = std::getenv("AUGER_EXE") != nullptr ? fs::path(std::getenv("AUGER_EXE"))
                                                                : fs::path(AUGER_BINARY_DIR) / "auger";
const fs::path case_card = fs::path(AUGER_SOURCE_DIR) / "models" / "cases" / "tiny_periodic.toml";

// One folder per test: ctest -j runs these tests at the same time, and a test that wiped the common parent
// removed another's files under it (seen 2026-12-20: "cannot set permissions ... readonly/locked").
fs::path scratch(const std::string& name) {
  if (name.empty()) throw std::invalid_argument("scratch: give each test its own folder name");
  const fs::path dir = fs::path(AUGER_BINARY_DIR) / "test-scratch" / "kill_resume" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// Starts auger with `args`, standard output and error to `log`; returns the child's pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f == nullptr || ::dup2(::fileno(stdout), 2) < 0) ::_exit(126);
    std::vector<char*> argv;
    std::string exe = auger_exe.string();
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::setenv("OMP_NUM_THREADS", "1", 1);  // the result does not depend on it; one thread keeps the machine free
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

struct Exit {
  bool killed = false;  ///< died by our SIGKILL
  int code = -1;        ///< exit code when it exited
};

/// Waits for `pid`; with `kill_after` > 0 sends SIGKILL once that much time has passed (if still running).
Exit wait_or_kill(pid_t pid, std::chrono::microseconds kill_after) {
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, kill_after.count() > 0 ? WNOHANG : 0);
    if (r == pid) break;
    if (std::chrono::steady_clock::now() - start >= kill_after) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  Exit e;
  if (WIFSIGNALED(status)) e.killed = WTERMSIG(status) == SIGKILL;
  if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
  return e;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Every file a run leaves under `out` must be whole: JSON parses, CSV parses into a rectangular table with at
/// least one row. Returns the problems found (empty: all whole). Temporary files (".tmp" in the name) and hidden
/// staging folders are not outputs; they are counted in `leftovers`.
std::vector<std::string> check_files_whole(const fs::path& out, std::size_t& leftovers) {
  std::vector<std::string> problems;
  if (!fs::exists(out)) return problems;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    const std::string rel = fs::relative(e.path(), out).string();
    if (name.find(".tmp") != std::string::npos || rel.find(".staging-") != std::string::npos) {
      ++leftovers;
      continue;
    }
    const std::string text = slurp(e.path());
    if (e.path().extension() == ".json") {
      if (!nlohmann::json::accept(text)) problems.push_back(rel + ": JSON does not parse (" + std::to_string(text.size()) + " bytes)");
    } else if (e.path().extension() == ".csv") {
      try {
        const auto t = auger::io::parse_csv(text, rel);
        if (t.n_rows() == 0) problems.push_back(rel + ": CSV without rows");
      } catch (const auger::Error& err) {
        problems.push_back(rel + ": " + err.what());
      }
    } else if (text.empty()) {
      problems.push_back(rel + ": empty file");
    }
  }
  return problems;
}

/// The run record without the fields that legitimately differ between runs (wall time, paths, host).
nlohmann::json comparable(nlohmann::json j) {
  if (j.contains("columns")) {
    for (const char* k : {"wall_time_s", "start_time", "host", "source", "out_dir", "threads"}) j["columns"].erase(k);
  }
  for (const char* k : {"wall_time_s", "start_time", "host", "files", "out_dir", "threads", "labels"}) j.erase(k);
  return j;
}

bool supports_checkpoints() {
  const fs::path log = fs::path(AUGER_BINARY_DIR) / "test-scratch" / "kill_resume_help.txt";
  fs::create_directories(log.parent_path());
  const Exit e = wait_or_kill(spawn({"dem", "run", "--help"}, log), std::chrono::microseconds(0));
  return e.code == 0 && slurp(log).find("--checkpoint-every") != std::string::npos;
}

}  // namespace

TEST(KillResume, DemRunKilledAtRandomMomentsResumesToTheUninterruptedResult) {
  ASSERT_TRUE(fs::exists(auger_exe)) << auger_exe;
  if (!supports_checkpoints()) GTEST_SKIP() << "auger dem run has no --checkpoint-every yet";

  // Reference: one uninterrupted run with the same options (a checkpoint at every output step).
  const fs::path base = scratch("random_kills");
  const fs::path ref = base / "reference";
  const std::vector<std::string> run_args = {"dem", "run", case_card.string(), "--checkpoint-every", "1",
                                             "--format", "json"};
  auto with_out = [&](const fs::path& out, bool resume) {
    std::vector<std::string> a = run_args;
    a.insert(a.end(), {"--out", out.string()});
    if (resume) a.insert(a.end(), {"--resume", (out / "checkpoint").string()});
    return a;
  };
  // Run twice: the second run must equal the first (determinism), and the shorter wall time of the two scales
  // the kill moments (on a loaded machine one run can be slowed by a burst; too long a scale lands no kills).
  std::chrono::microseconds ref_wall{0};
  nlohmann::json ref_record;
  std::string ref_samples;
  for (int pass = 0; pass < 2; ++pass) {
    const fs::path dir = pass == 0 ? ref : base / "reference_again";
    const auto t0 = std::chrono::steady_clock::now();
    const Exit ref_exit = wait_or_kill(spawn(with_out(dir, false), base / "reference.log"), std::chrono::microseconds(0));
    const auto wall = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
    ASSERT_EQ(ref_exit.code, 0) << slurp(base / "reference.log");
    ASSERT_TRUE(fs::exists(dir / "run.json"));
    const nlohmann::json record = comparable(nlohmann::json::parse(slurp(dir / "run.json")));
    if (pass == 0) {
      ref_wall = wall;
      ref_record = record;
      ref_samples = slurp(dir / "samples.csv");
    } else {
      ref_wall = std::min(ref_wall, wall);
      EXPECT_EQ(record, ref_record) << "two uninterrupted runs differ";
      EXPECT_EQ(slurp(dir / "samples.csv"), ref_samples) << "two uninterrupted runs differ";
    }
  }

  // Trials: seeded kill moments; up to three kills per trial, then the run is let finish.
  constexpr int trials = 6;
  constexpr int kills_per_trial = 3;
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> moment(0.02, 0.9);
  int kills_landed = 0, resumed_from_checkpoint = 0, restarted_fresh = 0, finished_before_kill = 0;
  std::size_t leftovers = 0, output_staging_left = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const fs::path out = base / ("trial_" + std::to_string(trial));
    bool done = false;
    for (int attempt = 0; attempt <= kills_per_trial && !done; ++attempt) {
      // A restart point is the directory checkpoint/ with engine.ckpt and conveyor.state, published as one (a
      // staging directory exchanged with it): when it exists it is whole, and the resume must accept it.
      const bool resume = fs::exists(out / "checkpoint" / "conveyor.state");
      const auto kill_after = attempt < kills_per_trial
                                  ? std::chrono::microseconds(static_cast<long>(moment(rng) * ref_wall.count() / (attempt + 1)))
                                  : std::chrono::microseconds(0);
      const fs::path log = base / ("trial_" + std::to_string(trial) + "_" + std::to_string(attempt) + ".log");
      const Exit e = wait_or_kill(spawn(with_out(out, resume), log), kill_after);
      if (e.killed) {
        ++kills_landed;
      } else {
        ASSERT_EQ(e.code, 0) << "trial " << trial << " attempt " << attempt << (resume ? " (resumed)" : "") << ":\n"
                             << slurp(log);
        done = true;
        if (attempt < kills_per_trial) ++finished_before_kill;
      }
      if (resume) ++resumed_from_checkpoint;
      else if (attempt > 0) ++restarted_fresh;
      const auto problems = check_files_whole(out, leftovers);
      EXPECT_TRUE(problems.empty()) << "trial " << trial << " attempt " << attempt << ": half-written output:\n"
                                    << ::testing::PrintToString(problems);
    }
    ASSERT_TRUE(done);
    // The finished run leaves no checkpoint staging directory or temporary file behind (every checkpoint write and
    // the resume tidy what a killed writer left; auger/core/atomic_file.hpp).
    for (const auto& e : fs::recursive_directory_iterator(out)) {
      const std::string name = e.path().filename().string();
      const bool checkpoint_leftover = name.rfind("checkpoint.staging-", 0) == 0 || name == "checkpoint.previous" ||
                                       (name.find(".tmp") != std::string::npos &&
                                        e.path().parent_path().filename() == "checkpoint");
      EXPECT_FALSE(checkpoint_leftover) << "trial " << trial << ": " << e.path();
      // The run's own output staging (OUT/output.staging-<pid>-<random>, src/pipeline/dem_case.cpp) of a killed
      // attempt is removed by the next run in that folder (recover_directory), so none survives the final run.
      if (name.rfind("output.staging-", 0) == 0 && e.path().parent_path() == out) ++output_staging_left;
    }
    const nlohmann::json record = comparable(nlohmann::json::parse(slurp(out / "run.json")));
    EXPECT_EQ(record, ref_record) << "trial " << trial << ": the resumed run differs from the uninterrupted one";
    EXPECT_EQ(slurp(out / "samples.csv"), ref_samples) << "trial " << trial;
  }
  std::printf("kill-and-resume: %d trials, %d SIGKILLs landed, %d resumes from a checkpoint, %d fresh restarts, "
              "%d runs finished before their kill, %zu temporary/staging leftovers seen after kills, %zu output staging "
              "directories of killed attempts left after the final runs; uninterrupted run %.2f s\n",
              trials, kills_landed, resumed_from_checkpoint, restarted_fresh, finished_before_kill, leftovers,
              output_staging_left, 1e-6 * static_cast<double>(ref_wall.count()));
  EXPECT_EQ(output_staging_left, 0u) << "output staging folders of killed attempts were left behind";
  EXPECT_GE(kills_landed, trials / 2) << "too few kills landed to test anything";
  EXPECT_GT(resumed_from_checkpoint, 0) << "no kill landed after a checkpoint";
}

// `--out` in a directory the user cannot write: a clear IoError (exit code 3) naming the directory before any
// work starts (no progress line printed). The child drops root to `nobody`, since root may write anywhere.
TEST(KillResume, UnwritableOutputDirectoryIsRefusedBeforeWorkStarts) {
  ASSERT_TRUE(fs::exists(auger_exe)) << auger_exe;
  const fs::path base = scratch("readonly");
  if (::geteuid() == 0 && !(unprivileged_can_reach(base) && unprivileged_can_reach(auger_exe))) {
    GTEST_SKIP() << "runs as root and drops to nobody, who cannot reach " << base << " or " << auger_exe
                 << ": build in a directory others may traverse (the CI clone is)";
  }
  const fs::path locked = base / "locked";
  fs::create_directories(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                              fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const fs::path log = base / "run.log";
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);  // opened as root, before dropping privileges
    if (f == nullptr || ::dup2(::fileno(stdout), 2) < 0) ::_exit(126);
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(125);
    const std::string exe = auger_exe.string(), card = case_card.string(), out = (locked / "out").string();
    ::execl(exe.c_str(), exe.c_str(), "dem", "run", card.c_str(), "--out", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const Exit e = wait_or_kill(pid, std::chrono::microseconds(0));
  fs::permissions(locked, fs::perms::owner_all, fs::perm_options::add);
  const std::string text = slurp(log);
  EXPECT_EQ(e.code, 3) << "an unwritable --out is an IoError (exit 3):\n" << text;
  EXPECT_NE(text.find((locked / "out").string()), std::string::npos) << text;
  EXPECT_NE(text.find("fix"), std::string::npos) << text;
  EXPECT_EQ(text.find("t = "), std::string::npos) << "the run started before the output directory was checked";
}

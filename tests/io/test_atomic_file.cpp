// Faults of the atomic writer: a write that fails part-way (file-size limit standing in for a full disk), an
// unwritable output directory, and the guarantee that the previous file survives a failed replacement.
#include <gtest/gtest.h>
#include <pwd.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"

namespace fs = std::filesystem;
using auger::IoError;
using auger::io::ensure_writable_directory;
using auger::io::read_file;
using auger::io::write_file_atomic;

namespace {

/// True when `nobody` may walk down to `p` (every ancestor has the others-search bit): the tests that drop root
/// need it; a checkout under a mode-0700 directory (mktemp -d) does not give it.
bool unprivileged_can_reach(const fs::path& p) {
  for (fs::path a = fs::absolute(p); a != a.root_path(); a = a.parent_path())
    if ((fs::status(a).permissions() & fs::perms::others_exec) == fs::perms::none) return false;
  return true;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(AUGER_BINARY_DIR) / "test-scratch" / "atomic_file" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// Runs `body` in a forked child and returns its exit status (0: every check inside passed). Limits and
/// privileges changed in the child do not leak into the test process. Child codes: 0 pass, 1 check failed,
/// 2 unexpected exception, 3 could not set the fault up.
int in_child(const std::function<int()>& body) {
  const pid_t pid = ::fork();
  if (pid < 0) return 100;
  if (pid == 0) {
    int code = 2;
    try {
      code = body();
    } catch (...) {
      code = 2;
    }
    ::_exit(code);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return 101;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 200 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

/// Drops root to `nobody` in a child: a root process may write into a mode 0555 directory, a user may not.
bool drop_root() {
  if (::geteuid() != 0) return true;
  const passwd* nobody = ::getpwnam("nobody");
  const uid_t uid = nobody ? nobody->pw_uid : 65534;
  const gid_t gid = nobody ? nobody->pw_gid : 65534;
  return ::setgid(gid) == 0 && ::setuid(uid) == 0;
}

bool only_file_is(const fs::path& dir, const std::string& name) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename() != name) return false;
    ++n;
  }
  return n == 1;
}

}  // namespace

TEST(AtomicFile, WritesReplacesAndReadsBack) {
  const auto dir = scratch("roundtrip");
  write_file_atomic(dir / "sub" / "a.txt", "first");
  EXPECT_EQ(read_file(dir / "sub" / "a.txt"), "first");
  write_file_atomic(dir / "sub" / "a.txt", std::string(100000, 'x'));
  EXPECT_EQ(read_file(dir / "sub" / "a.txt"), std::string(100000, 'x'));
  EXPECT_TRUE(only_file_is(dir / "sub", "a.txt")) << "no temporary file may remain";
}

// Disk full, simulated: RLIMIT_FSIZE makes write(2) fail with EFBIG once the file would pass 4096 bytes (SIGXFSZ
// ignored so that the call returns instead of killing the process). The writer must throw IoError naming the
// target and a fix, keep the previous content byte for byte and leave no temporary file.
TEST(AtomicFile, WriteFailingMidwayKeepsThePreviousFileAndNamesThePath) {
  const auto dir = scratch("fsize");
  const fs::path target = dir / "checkpoint.bin";
  const std::string good(1000, 'g');
  write_file_atomic(target, good);
  const int code = in_child([&] {
    if (::signal(SIGXFSZ, SIG_IGN) == SIG_ERR) return 3;
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) return 3;
    try {
      write_file_atomic(target, std::string(1 << 20, 'n'));
      std::fprintf(stderr, "write over RLIMIT_FSIZE did not throw\n");
      return 1;
    } catch (const IoError& e) {
      const std::string m = e.what();
      const bool ok = m.find(target.string()) != std::string::npos && m.find("fix:") != std::string::npos;
      if (!ok) std::fprintf(stderr, "message lacks the path or the fix: %s\n", m.c_str());
      return ok ? 0 : 1;
    }
  });
  EXPECT_EQ(code, 0);
  EXPECT_EQ(read_file(target), good) << "the last good file must survive a failed replacement";
  EXPECT_TRUE(only_file_is(dir, "checkpoint.bin")) << "the failed write left a temporary file";
}

TEST(AtomicFile, ReadOnlyDirectoryIsRefusedWithThePath) {
  const auto dir = scratch("readonly");
  if (::geteuid() == 0 && !unprivileged_can_reach(dir)) {
    GTEST_SKIP() << "runs as root and drops to nobody, who cannot reach " << dir << ": build in a directory others "
                 << "may traverse (the CI clone is)";
  }
  const fs::path locked = dir / "locked";
  fs::create_directories(locked);
  ASSERT_EQ(::chmod(locked.c_str(), 0555), 0);
  const int code = in_child([&] {
    if (!drop_root()) return 3;
    int failures = 0;
    try {
      ensure_writable_directory(locked);
      ++failures;
    } catch (const IoError& e) {
      if (std::string(e.what()).find(locked.string()) == std::string::npos) ++failures;
    }
    try {  // a missing subdirectory of a read-only one cannot be created either
      ensure_writable_directory(locked / "out");
      ++failures;
    } catch (const IoError& e) {
      if (std::string(e.what()).find("out") == std::string::npos) ++failures;
    }
    try {
      write_file_atomic(locked / "x.json", "{}");
      ++failures;
    } catch (const IoError& e) {
      if (std::string(e.what()).find("x.json") == std::string::npos) ++failures;
    }
    return failures == 0 ? 0 : 1;
  });
  ::chmod(locked.c_str(), 0755);
  EXPECT_EQ(code, 0);
  EXPECT_TRUE(fs::is_empty(locked));
}

TEST(AtomicFile, OutputPathThatIsAFileIsRefused) {
  const auto dir = scratch("notadir");
  write_file_atomic(dir / "plain", "x");
  EXPECT_THROW(ensure_writable_directory(dir / "plain"), IoError);
  EXPECT_THROW(ensure_writable_directory(dir / "plain" / "below"), IoError);
  EXPECT_THROW(write_file_atomic(dir / "plain" / "below.json", "{}"), IoError);
}

TEST(AtomicFile, WritableDirectoryPassesAndLeavesNoProbe) {
  const auto dir = scratch("probe");
  ensure_writable_directory(dir / "new");
  EXPECT_TRUE(fs::is_directory(dir / "new"));
  EXPECT_TRUE(fs::is_empty(dir / "new"));
}

// A free-space requirement larger than any disk (1 EiB) must be refused before work starts.
TEST(AtomicFile, TooLittleFreeSpaceIsRefusedBeforeWorkStarts) {
  const auto dir = scratch("space");
  ensure_writable_directory(dir, 1);
  try {
    ensure_writable_directory(dir, std::uintmax_t{1} << 60);
    FAIL() << "1 EiB free space accepted";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bytes free"), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, ReadRefusesMissingDirectoryAndOversizedFiles) {
  const auto dir = scratch("read");
  EXPECT_THROW(read_file(dir / "missing"), IoError);
  EXPECT_THROW(read_file(dir), IoError);
  write_file_atomic(dir / "big", std::string(2000, 'b'));
  EXPECT_THROW(read_file(dir / "big", 1999), auger::InputError);
  EXPECT_EQ(read_file(dir / "big", 2000).size(), 2000u);
}

#include "auger/lammps/runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "auger/core/error.hpp"

extern char** environ;

namespace auger::lammps {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The last `lines` lines of a text (for a failure without an ERROR line).
std::string tail(const std::string& text, int lines) {
  std::size_t pos = text.size();
  for (int k = 0; k <= lines && pos > 0; ++k) {
    pos = text.rfind('\n', pos - 1);
    if (pos == std::string::npos) return text;
  }
  return text.substr(pos + 1);
}

}  // namespace

fs::path find_lammps_executable(const std::string& name, const std::string& where) {
  if (name.find('/') != std::string::npos) {
    if (::access(name.c_str(), X_OK) == 0) return name;
  } else if (const char* path = std::getenv("PATH")) {
    std::stringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
      if (dir.empty()) continue;
      fs::path candidate = fs::path(dir) / name;
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
  }
  throw InputError(
      where, "the LAMMPS executable '" + name + "' is not installed (not found in PATH)",
      "apt-get install lammps (Debian 12: LAMMPS 20220106 with the GRANULAR package), or use --engine auger");
}

bool lammps_available(const std::string& name) {
  try {
    find_lammps_executable(name, "");
    return true;
  } catch (const InputError&) {
    return false;
  }
}

RunDirectory::RunDirectory(const fs::path& keep) {
  if (!keep.empty()) {
    std::error_code ec;
    fs::create_directories(keep, ec);
    if (ec) throw IoError("cannot create the LAMMPS run directory '" + keep.string() + "': " + ec.message());
    path_ = keep;
    return;
  }
  std::string pattern = (fs::temp_directory_path() / "auger-lammps-XXXXXX").string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (::mkdtemp(buffer.data()) == nullptr) {
    throw IoError("cannot create a temporary directory for LAMMPS in '" + fs::temp_directory_path().string() +
                  "': " + std::strerror(errno));
  }
  path_ = fs::path(std::string(buffer.data()));  // a copy of the name mkdtemp filled in
  remove_ = true;
}

RunDirectory::~RunDirectory() {
  if (!remove_) return;
  std::error_code ec;
  fs::remove_all(path_, ec);  // best effort: a destructor must not throw
}

std::string first_error_line(const std::string& text) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("ERROR", 0) == 0) return line;
  }
  return {};
}

void run_lammps(const fs::path& directory, const LammpsRun& run) {
  const fs::path executable = find_lammps_executable(run.executable, run.where);
  const fs::path log = directory / "log.lammps";
  const fs::path screen = directory / "screen.txt";
  std::error_code ec;
  fs::remove(log, ec);  // a kept directory may hold an earlier run's log: never report its errors
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, directory.c_str());
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, screen.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, screen.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  std::vector<std::string> args = {executable.string(), "-in", run.input_file, "-log", "log.lammps", "-nocite"};
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, executable.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw ModelError(run.where + ": cannot start LAMMPS '" + executable.string() + "': " + std::strerror(rc) +
                     " (fix: check that it runs: " + executable.string() + " -h)");
  }
  int status = 0;
  const auto start = std::chrono::steady_clock::now();
  bool timed_out = false;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) throw ModelError(run.where + ": lost the LAMMPS process " + std::to_string(pid));
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > run.timeout_s) {
      ::kill(pid, SIGKILL);  // the process this call started
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!timed_out && WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  const std::string log_text = read_text(log), screen_text = read_text(screen);
  std::string error = first_error_line(log_text);
  if (error.empty()) error = first_error_line(screen_text);
  std::string what;
  if (timed_out) {
    what = "LAMMPS did not finish within " + format_value(run.timeout_s) + " s";
  } else if (!error.empty()) {
    what = "LAMMPS stopped with '" + error + "'";
  } else if (WIFSIGNALED(status)) {
    what = "LAMMPS was killed by signal " + std::to_string(WTERMSIG(status)) + "; last output: " + tail(screen_text, 5);
  } else {
    what =
        "LAMMPS exited with status " + std::to_string(WEXITSTATUS(status)) + "; last output: " + tail(screen_text, 5);
  }
  throw ModelError(run.where + ": " + what +
                   " (fix: the parameter map in docs/lammps.md says what auger writes; rerun with the LAMMPS files "
                   "kept (--lammps-dir DIR) and read DIR/log.lammps)");
}

}  // namespace auger::lammps

#pragma once
// Runs the built `auger` executable and captures its exit code, standard output and standard error.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace auger::test {

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::filesystem::path scratch_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("auger_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::filesystem::path write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `args` is appended to the executable path as is (quote arguments with spaces yourself); `env` ("NAME=VALUE
/// ...", may be empty) is put in front of the command.
inline CliResult run_env_auger(const std::string& env, const std::string& args) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path() / "auger_cli_runs";
  std::filesystem::create_directories(dir);
  // tests run as parallel processes: the pid keeps their capture files apart
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(++counter);
  const auto out = dir / ("out" + tag);
  const auto err = dir / ("err" + tag);
  const std::string cmd = (env.empty() ? "" : env + " ") + std::string(AUGER_BINARY_DIR) + "/auger " + args + " >" +
                          out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

inline CliResult run_auger(const std::string& args) { return run_env_auger("", args); }

}  // namespace auger::test

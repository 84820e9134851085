#pragma once
// Running the LAMMPS executable on an input auger wrote: finding `lmp`, a private working directory, the run
// with its screen and log captured, and a failure turned into an error that names the case, the log's ERROR line
// and a fix. The input writers (impact_input.hpp, and the later `dem run --engine lammps`) build on it.
#include <filesystem>
#include <string>

namespace auger::lammps {

/// The LAMMPS executable: `name` as given when it contains a '/', else searched in PATH. Throws InputError
/// naming `where`, the name and the fix (`apt-get install lammps`) when it is not found.
std::filesystem::path find_lammps_executable(const std::string& name, const std::string& where);
/// True when `name` (default "lmp") is found (tests skip without it).
bool lammps_available(const std::string& name = "lmp");

/// A directory for one LAMMPS run: a fresh temporary directory removed on destruction, or, with `keep`, the
/// given directory (created; kept, for inspection and rerunning by hand).
class RunDirectory {
 public:
  explicit RunDirectory(const std::filesystem::path& keep = {});
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
  bool remove_ = false;
};

struct LammpsRun {
  std::string executable = "lmp";        ///< name or path of the LAMMPS executable
  std::string input_file = "in.lammps";  ///< in the run directory
  std::string where;                     ///< the case (and what is run) for messages
  double timeout_s = 600.0;              ///< the run is killed after this
};

/// Runs `executable -in input_file -log log.lammps -screen screen.txt -nocite` in `directory` and waits. Throws
/// ModelError naming run.where, the first ERROR line of the log (or of the screen output) and a fix when LAMMPS
/// fails, is killed or times out; InputError when the executable is missing.
void run_lammps(const std::filesystem::path& directory, const LammpsRun& run);

/// The first line that starts with "ERROR" in a LAMMPS log or screen text ("" when there is none).
std::string first_error_line(const std::string& text);

}  // namespace auger::lammps

// The auger command-line tool. Library code throws typed errors; this file alone maps them to exit codes:
// 0 success, 1 numerical/model failure, 2 bad input or usage, 3 file-system error, 70 internal error.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "auger/core/error.hpp"
#include "auger/dem/openmp_wait_policy.hpp"
#include "command.hpp"

namespace {

int run(int argc, char** argv) {
  CLI::App app{"auger: screw-conveyor DEM, reduced model, DOE/RSM calibration and discrepancy analysis.\n"
               "Main job: `auger study` (the reference study re-analysed into a report directory)."};
  app.set_version_flag("--version", std::string("auger ") + AUGER_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  auger::cli::setup_all_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end with 0; every other parse error (unknown option, value out of range, missing
    // argument) is bad usage: 2, as the typed InputError below, whatever CLI11's own code for it is.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const auger::InputError& e) {
    std::cerr << "auger: error: " << e.what() << "\n";
    return 2;
  } catch (const auger::IoError& e) {
    std::cerr << "auger: error: " << e.what() << "\n";
    return 3;
  } catch (const auger::Error& e) {
    std::cerr << "auger: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "auger: internal error: " << e.what() << " (please report this with the command line used)\n";
    return 70;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // OpenMP threads that wait sleep instead of spinning (unless OMP_WAIT_POLICY or GOMP_SPINCOUNT says otherwise):
  // on a shared machine spinning threads made 2 DEM threads slower than 1 (auger/dem/openmp_wait_policy.hpp).
  auger::dem::reexec_with_passive_openmp_wait(argv);
  try {
    return run(argc, argv);
  } catch (...) {  // setting up the commands threw before run's handlers (e.g. out of memory)
    std::fputs("auger: internal error while starting (please report this with the command line used)\n", stderr);
    return 70;
  }
}

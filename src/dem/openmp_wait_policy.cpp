// Re-execution of a program with OMP_WAIT_POLICY=passive (see openmp_wait_policy.hpp).
#include "auger/dem/openmp_wait_policy.hpp"

#include <unistd.h>

#include <cstdlib>

namespace auger::dem {

bool reexec_with_passive_openmp_wait(char** argv) {
  const char* const keep[] = {"OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "AUGER_OMP_WAIT_POLICY_SET", "OMPI_COMM_WORLD_SIZE",
                              "PMI_SIZE"};
  for (const char* name : keep) {
    if (std::getenv(name) != nullptr) return false;  // chosen by the user, done already, or an MPI rank
  }
  if (argv == nullptr || argv[0] == nullptr) return false;
  if (::setenv("OMP_WAIT_POLICY", "passive", 1) != 0 || ::setenv("AUGER_OMP_WAIT_POLICY_SET", "1", 1) != 0)
    return false;
  ::execv("/proc/self/exe", argv);
  // Not re-executed (no /proc, exec refused): go on with the library's default policy, and leave the environment
  // as it was for any child process.
  ::unsetenv("OMP_WAIT_POLICY");
  ::unsetenv("AUGER_OMP_WAIT_POLICY_SET");
  return false;
}

}  // namespace auger::dem

#pragma once
// The OpenMP wait policy of the DEM engine's threads. GNU libgomp's default lets a thread that waits at a barrier
// or for the next parallel region spin for ~300,000 iterations before it sleeps. The engine syncs its team two or
// three times per step (a step of the conveyor slice takes ~0.5 ms): on a machine where another process holds a
// core, the spinning threads take the processor from the thread they wait for, and 2 threads ran the slice 3-5x
// slower than 1 (docs/benchmarks.md "Threads on a shared machine"). Waiting passively (sleep at once) removes that.
// libgomp reads its policy from the environment once, when it is loaded, so a program sets it by re-executing
// itself with the variable set.

namespace auger::dem {

/// Re-executes the running program (/proc/self/exe, the same argv) with OMP_WAIT_POLICY=passive when neither
/// OMP_WAIT_POLICY nor GOMP_SPINCOUNT is set and AUGER_OMP_WAIT_POLICY_SET is not (it is set for the new process,
/// so this happens at most once). Under MPI (OMPI_COMM_WORLD_SIZE or PMI_SIZE set) and when the re-execution
/// fails it returns and the program goes on with the library's default. Call it first thing in main(). Returns
/// false when it did not re-execute (the only way it returns).
bool reexec_with_passive_openmp_wait(char** argv);

}  // namespace auger::dem

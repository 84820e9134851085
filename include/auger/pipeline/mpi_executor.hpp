#pragma once
// Campaigns under mpirun (OpenMPI): every rank runs the same campaign command; the Runner evaluates the design
// points i with i mod size == rank and all ranks exchange the finished records (MPI_Allgatherv of their JSON text),
// so every rank holds every result, takes the same next-stage design, and rank 0 writes the report — the same
// tables as a local run. Finished runs are written to the cache by the rank that ran them (and by rank 0 for all
// of them), so a job that loses a rank is resumed by starting it again: the runner lists the points missing from
// the cache and runs only those.
#include <string>
#include <vector>

#include "auger/pipeline/runner.hpp"

namespace auger::pipeline {

/// True when this process was started by mpirun/mpiexec (OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK is set).
bool launched_under_mpi();

/// MPI_Init on construction, MPI_Finalize on destruction (one per process). Throws ModelError when MPI cannot start.
class MpiSession : public Distribution {
 public:
  MpiSession();
  ~MpiSession() override;
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::vector<std::string> all_gather(const std::string& text) override;
  void barrier();
  /// Logical OR of a flag over the ranks (collective): e.g. "did any rank fail?".
  bool any(bool flag);

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace auger::pipeline

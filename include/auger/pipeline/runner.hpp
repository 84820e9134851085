#pragma once
// Executes the design points of a campaign: in parallel on the local cores, each result cached on disk by a hash
// of its full input, failed runs retried once and then marked, progress lines with an ETA.
//
// Cache: one file per run, <cache_dir>/<hh>/<sha256>.json, where the SHA-256 is of the canonical input text
// (canonical_input(): backend, evaluator version, auger version, case, speed, seed and every parameter, sorted by
// name, with doubles written as exact hexadecimal floating point). Entries are written atomically (temporary file
// + rename(2)); the same input always gives the same entry, so concurrent campaigns on one cache directory at
// worst write identical content twice (idempotent writes, no lock needed). An entry is used only when it parses,
// names the same key and canonical input, and its checksum (SHA-256 of the stored result text) matches; otherwise
// it is reported as corrupt and recomputed. Only successful results are cached: a failed point is retried when a
// campaign is run again.
//
// Interruption: each finished run is on disk before the next progress line, so a killed campaign started again
// reruns only the points it had not finished.
//
// Distribution: the runner hands index ranges to an Executor (LocalExecutor: a thread pool). Under MPI every rank
// runs the same campaign (the designs are deterministic from the card and the results so far); with a
// Distribution the runner evaluates only the points i with i mod size == rank, then exchanges the finished
// records with all_gather, so every rank holds every result in input order and the analysis (and its tables) is
// the same as the local run's (mpi_executor.hpp).
//
// Resume report: before a stage runs, the points already in the cache are counted and the missing ones listed
// ("screening: 7 of 13 runs in the cache; to run: points 2, 4, ..."), so an interrupted run (a killed rank)
// shows what is left.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "auger/core/progress.hpp"
#include "auger/pipeline/evaluator.hpp"

namespace auger::pipeline {

/// Runs body(i) for every i in [0, n), possibly concurrently. Exceptions escaping body are not allowed (the
/// runner catches everything inside).
class Executor {
 public:
  virtual ~Executor() = default;
  virtual void for_each(std::size_t n, const std::function<void(std::size_t)>& body) = 0;
  virtual int workers() const = 0;
};

/// A small thread pool: `workers` threads pull indices from a shared counter (workers <= 1: the calling thread).
class LocalExecutor : public Executor {
 public:
  explicit LocalExecutor(int workers);
  void for_each(std::size_t n, const std::function<void(std::size_t)>& body) override;
  int workers() const override { return workers_; }

 private:
  int workers_;
};

/// The ranks of a distributed campaign (implemented over MPI in mpi_executor.cpp; tests may fake it).
class Distribution {
 public:
  virtual ~Distribution() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Collective: every rank passes its text and receives all ranks' texts in rank order.
  virtual std::vector<std::string> all_gather(const std::string& text) = 0;
};

struct RunnerOptions {
  std::filesystem::path cache_dir;  ///< empty: no cache
  int jobs = 1;                     ///< concurrent evaluations (each may itself be multi-threaded)
  int max_attempts = 2;             ///< a failed run is retried once
  /// Messages (may be empty); without a progress_sink also one line per finished point with an ETA.
  std::function<void(const std::string&)> progress;
  /// One stage per run() call, named by its `stage`, in points (cached points skipped: they take no time).
  ProgressSink* progress_sink = nullptr;
  Distribution* distribution = nullptr;  ///< null: every point runs here
};

/// One run as executed.
struct RunRecord {
  EvaluationInput input;
  EvaluationResult result;
  std::string key;       ///< SHA-256 of the canonical input
  bool cached = false;   ///< taken from the cache
  int attempts = 0;      ///< evaluations performed for it in this session (0 when cached)
  std::vector<std::string> attempt_errors;  ///< reason of every failed attempt
  int rank = 0;          ///< the rank that produced it (0 without a distribution)
};

struct RunnerStatistics {
  long runs = 0, evaluations = 0, cache_hits = 0, retries = 0, failed = 0, corrupt_entries = 0;
  long missing_at_start = 0;  ///< points not in the cache when their stage started (with a cache directory)
};

/// The canonical text of an input (what the cache key hashes). Throws InputError for parameter names containing
/// '=' or control characters, and for non-finite values.
std::string canonical_input(const EvaluationInput& input, const std::string& backend, const std::string& version);

class Runner {
 public:
  Runner(Evaluator& evaluator, RunnerOptions options);
  /// Runs every input (in any order, results in input order). `stage` names them in progress lines.
  std::vector<RunRecord> run(const std::vector<EvaluationInput>& inputs, const std::string& stage);
  const RunnerStatistics& statistics() const { return stats_; }
  /// Cache file of a key (whether or not it exists); empty path without a cache directory.
  std::filesystem::path cache_path(const std::string& key) const;

 private:
  RunRecord execute(const EvaluationInput& input);
  std::vector<RunRecord> run_indices(const std::vector<EvaluationInput>& inputs, const std::vector<std::size_t>& indices,
                                     const std::string& stage);
  void report_missing(const std::vector<EvaluationInput>& inputs, const std::string& stage);
  bool load_cached(RunRecord& record);
  void store(const RunRecord& record);
  Evaluator& evaluator_;
  RunnerOptions options_;
  RunnerStatistics stats_;
};

}  // namespace auger::pipeline

#pragma once
// One model run of a calibration campaign. An Evaluator turns a named parameter set (factor values in actual units,
// fixed parameters, screw speed, seed) into the response (steady mass flow, with its standard error where the
// backend has one) and a status. It is called once per design point (seconds to hours each), never in a hot loop,
// so a virtual call is the right price. Backends: AnalyticEvaluator (a given function: tests and demos),
// DemEvaluator and ReducedEvaluator (model_evaluators.hpp).
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>

namespace auger::pipeline {

/// How long a DEM evaluation runs, in screw revolutions at the input's speed: run.duration_s =
/// (warmup_revolutions + steady_revolutions) · 60 / rpm. Zero steady revolutions: the case card's run.duration_s.
struct DemRunLength {
  double warmup_revolutions = 0.0;  ///< allowance for the start (pre-fill settling), cut by the MSER truncation
  double steady_revolutions = 0.0;  ///< revolutions wanted after the cut (the one-revolution batches)
  /// > 0: a full-conveyor run whose cut leaves fewer than steady_revolutions goes on, to at most this many in all
  /// (run.min_steady_revolutions and run.max_duration_s of the case); 0: it stops at warm-up + steady.
  double max_revolutions = 0.0;
  bool active() const { return steady_revolutions > 0.0; }
  double duration_s(double speed_rpm) const;
};


/// What one run is asked to compute. Every field enters the cache key (see runner.hpp).
struct EvaluationInput {
  std::string case_id;                      ///< material / geometry / run mode, free-form (e.g. "wheat_flour|study_conveyor|periodic")
  std::map<std::string, double> parameters; ///< factor values and fixed parameters, actual (SI or card) units, by name
  double speed_rpm = 100.0;                 ///< screw speed, r/min
  std::uint64_t seed = 0;                   ///< random seed of the run (DEM insertion, noise of test functions)

  /// The named parameter; throws InputError listing the names when absent.
  double parameter(const std::string& name) const;
};

enum class EvaluationStatus { ok, failed };
enum class FailureKind { none, solver_error, not_finite, no_steady_state, other };
std::string to_string(FailureKind kind);

struct EvaluationResult {
  EvaluationStatus status = EvaluationStatus::ok;
  FailureKind failure = FailureKind::none;
  std::string reason;                                               ///< why it failed, in words ("" when ok)
  double mass_flow_kg_s = std::numeric_limits<double>::quiet_NaN();  ///< steady mass flow (the default response)
  double std_error_kg_s = std::numeric_limits<double>::quiet_NaN();  ///< its standard error; NaN: backend has none
  /// The full run record as JSON text (DEM: run_record_json(); reduced: the steady state and the parameters
  /// used), "" when the backend has none. Stored in the cache entry with the result (and covered by its checksum).
  std::string record_json;

  bool ok() const { return status == EvaluationStatus::ok; }
  static EvaluationResult success(double mass_flow_kg_s, double std_error_kg_s = std::numeric_limits<double>::quiet_NaN());
  static EvaluationResult failure_of(FailureKind kind, std::string reason);
};

/// A model behind a campaign. evaluate() may run for a long time and may use several threads itself; it may be
/// called concurrently from several runner workers unless thread_safe() is false (the runner then serialises).
/// It reports failure through the returned status or by throwing auger::Error (NumericalError → solver error);
/// the runner converts either into a failed result, so one bad point never ends a campaign.
class Evaluator {
 public:
  virtual ~Evaluator() = default;
  /// "analytic", "dem" or "reduced": enters the cache key.
  virtual std::string backend() const = 0;
  /// Identifies the model and code version (and for analytic functions, the function): enters the cache key, so
  /// that a changed model never reuses stale results. Change it whenever the results would change.
  virtual std::string version() const = 0;
  virtual EvaluationResult evaluate(const EvaluationInput& input) = 0;
  virtual bool thread_safe() const { return true; }
};

/// A given function of the input plus optional Gaussian noise of standard deviation `noise_sd` drawn from the
/// run's seed (deterministic: the same input gives the same value). Counts its calls (for cache tests).
class AnalyticEvaluator : public Evaluator {
 public:
  using Function = std::function<double(const EvaluationInput&)>;
  /// `name` identifies the function in the cache key: two different functions must have different names.
  AnalyticEvaluator(std::string name, Function function, double noise_sd = 0.0);
  std::string backend() const override { return "analytic"; }
  std::string version() const override;
  EvaluationResult evaluate(const EvaluationInput& input) override;
  long calls() const { return calls_.load(); }

 private:
  std::string name_;
  Function function_;
  double noise_sd_;
  std::atomic<long> calls_{0};
};

/// Test double: wraps an evaluator and makes selected points fail their first `failures` attempts (a solver error),
/// then delegates. Attempts are counted per point (by the input's canonical text). Thread safe.
class FlakyEvaluator : public Evaluator {
 public:
  using Selector = std::function<bool(const EvaluationInput&)>;
  FlakyEvaluator(Evaluator& inner, Selector selects, int failures);
  std::string backend() const override { return inner_.backend(); }
  std::string version() const override { return inner_.version(); }
  EvaluationResult evaluate(const EvaluationInput& input) override;
  long calls() const { return calls_.load(); }
  long failures_injected() const { return injected_.load(); }

 private:
  Evaluator& inner_;
  Selector selects_;
  int failures_;
  std::atomic<long> calls_{0}, injected_{0};
  struct State;
  std::shared_ptr<State> state_;
};

/// Standard normal deviate number `index` of the stream seeded with `seed` (splitmix64 + Box–Muller; defined here,
/// not through std::normal_distribution, so that values are the same with every standard library).
double seeded_standard_normal(std::uint64_t seed, std::uint64_t index = 0);

/// splitmix64 finaliser (Steele, Lea & Flood, OOPSLA 2014): mixes a 64-bit value; used to derive run seeds.
std::uint64_t mix_seed(std::uint64_t x);

}  // namespace auger::pipeline

#pragma once
// Chooses, step by step, how many OpenMP threads the DEM engine uses: all of the team, or one. On a machine shared
// with other work a thread of the team is descheduled now and then, and every step's barriers wait for it (while
// the waiting threads spin on their cores); the team can then run several times slower than one thread. The
// governor times windows of steps, tries the other count for one window now and then, and keeps the faster; the
// interval between tries doubles while the choice holds (so an idle machine loses ~1 % to the tries). The engine
// gives the same bits for any thread count (simulation.hpp, ForceBlocks), so the choice changes no result.
#include <algorithm>
#include <cstddef>

namespace auger::dem {

class ThreadGovernor {
 public:
  /// `window_steps` steps per timed window (the first step after a change of count is not timed: it rebuilds
  /// the force blocks); a try of the other count after `min_interval_windows`, doubling to `max_interval_windows`
  /// while the current count stays faster. The other count wins when it is faster by more than `margin`
  /// (a fraction of the current count's time per step).
  explicit ThreadGovernor(std::size_t window_steps = 64, std::size_t min_interval_windows = 4,
                          std::size_t max_interval_windows = 64, double margin = 0.05);

  /// Threads for the next step when the team has `team_threads` (>= 1). A change of the team (e.g.
  /// omp_set_num_threads) starts over with the whole team.
  int threads(int team_threads);
  /// Wall-clock seconds of the step just made with the count threads() returned.
  void record(double step_seconds);

  /// The count chosen so far (threads() returns the other one during a try).
  int chosen_threads() const noexcept { return on_team_ || team_ <= 1 ? std::max(team_, 1) : 1; }
  /// Whole-team windows timed so far and those the governor spent on one thread (tests, reports).
  std::size_t windows() const noexcept { return windows_; }
  std::size_t single_thread_windows() const noexcept { return single_windows_; }
  /// Mean seconds per step of the last timed window of the team and of one thread (0: none yet).
  double team_step_s() const noexcept { return last_step_s_[1]; }
  double single_step_s() const noexcept { return last_step_s_[0]; }

 private:
  void end_window(double step_s);

  std::size_t window_steps_, min_interval_, max_interval_;
  double margin_;
  int team_ = 0;
  bool on_team_ = true;    // the chosen count: the team (true) or one thread
  bool trying_ = false;    // this window runs the other count
  bool skip_next_ = true;  // the next recorded step follows a change of count: not timed
  std::size_t interval_ = 0, since_try_ = 0;
  std::size_t steps_ = 0;
  double seconds_ = 0.0;
  double last_step_s_[2] = {0.0, 0.0};  // [0]: one thread, [1]: the team
  std::size_t windows_ = 0, single_windows_ = 0;
};

}  // namespace auger::dem

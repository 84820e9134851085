// The DEM engine's choice between the whole OpenMP team and one thread, from timed windows of steps.
#include "auger/dem/thread_governor.hpp"

#include <algorithm>

namespace auger::dem {

ThreadGovernor::ThreadGovernor(std::size_t window_steps, std::size_t min_interval_windows,
                               std::size_t max_interval_windows, double margin)
    : window_steps_(std::max<std::size_t>(1, window_steps)),
      min_interval_(std::max<std::size_t>(1, min_interval_windows)),
      max_interval_(std::max(min_interval_, max_interval_windows)),
      margin_(margin),
      interval_(min_interval_) {}

int ThreadGovernor::threads(int team_threads) {
  if (team_threads != team_) {  // a new team: start over with all of it
    team_ = team_threads;
    on_team_ = true;
    trying_ = false;
    skip_next_ = true;
    interval_ = min_interval_;
    since_try_ = steps_ = 0;
    seconds_ = 0.0;
    last_step_s_[0] = last_step_s_[1] = 0.0;
  }
  if (team_ <= 1) return 1;
  return on_team_ != trying_ ? team_ : 1;
}

void ThreadGovernor::record(double step_seconds) {
  if (team_ <= 1) return;
  if (skip_next_) {  // the step after a change of count rebuilt the force blocks: not representative
    skip_next_ = false;
    return;
  }
  seconds_ += step_seconds;
  if (++steps_ < window_steps_) return;
  end_window(seconds_ / static_cast<double>(steps_));
  steps_ = 0;
  seconds_ = 0.0;
}

void ThreadGovernor::end_window(double step_s) {
  const bool used_team = on_team_ != trying_;
  ++windows_;
  if (!used_team) ++single_windows_;
  last_step_s_[used_team ? 1 : 0] = step_s;
  if (!trying_) {
    if (++since_try_ >= interval_) {  // the next window tries the other count
      trying_ = true;
      skip_next_ = true;
    }
    return;
  }
  // The try's window against the window of the chosen count just before it.
  trying_ = false;
  since_try_ = 0;
  const double current_s = last_step_s_[on_team_ ? 1 : 0];
  if (step_s < current_s * (1.0 - margin_)) {
    on_team_ = !on_team_;  // the tried count stays: no change of count at the next step
    interval_ = min_interval_;
  } else {
    // A try much slower than the chosen count (e.g. the team beside a process that holds a core) waits the
    // longest interval before the next one: each try costs its window at the slow rate.
    interval_ = step_s > 1.5 * current_s ? max_interval_ : std::min(2 * interval_, max_interval_);
    skip_next_ = true;  // back to the chosen count
  }
}

}  // namespace auger::dem

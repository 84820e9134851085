#pragma once
// Progress of long stages (a DEM fill, a settle, a steady run, a campaign's points): a stage tracker that turns
// "done of total" into a rate and an ETA, and two renderers of its reports. Library code reports to a
// ProgressSink its caller hands it and never writes to the terminal itself; the command line picks the renderer:
// one bar per stage redrawn in place on a terminal, plain key=value lines otherwise.
//
// Rate and ETA: rate = (done − done at the start − skipped) / wall time since the stage began, in the stage's
// own unit per wall second (simulated seconds, spheres, points); ETA = (total − done) / rate. Units counted by
// skip() (campaign points found in the cache) are done but cost no time, so they do not raise the rate.
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace auger {

/// Monotonic wall clock in seconds (tests inject a fake one).
using ProgressClock = std::function<double()>;
/// std::chrono::steady_clock in seconds.
double steady_clock_seconds();

/// One report of a stage.
struct ProgressReport {
  std::string stage;  ///< "fill", "run", "screening points"
  std::string unit;   ///< unit of done and total: "s" (simulated seconds), "spheres", "points"
  double done = 0.0;
  double total = 0.0;
  double elapsed_s = 0.0;   ///< wall time since the stage began
  double rate_per_s = 0.0;  ///< units per wall second (see the header comment); 0: not known yet
  double eta_s = -1.0;      ///< wall seconds left; -1: not known yet
  bool finished = false;
  std::string detail;  ///< shown after the figures (e.g. the last mass flow)
};

/// Where reports go. Implementations are thread safe (a campaign's points finish on several threads).
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  virtual void report(const ProgressReport& r) = 0;
  /// A line of text (a warning, a stage's result) shown between the bars.
  virtual void message(const std::string& line) = 0;
};

/// Tracks one stage and reports it to a sink; with a null sink it does nothing. Not thread safe: callers that
/// update it from several threads hold their own lock.
class ProgressStage {
 public:
  ProgressStage(ProgressSink* sink, std::string stage, std::string unit, double total, double done = 0.0,
                ProgressClock clock = {});
  /// Sets the amount done (clamped to [0, total]) and reports it.
  void update(double done, const std::string& detail = {});
  /// Counts `units` as done without adding them to the rate.
  void skip(double units, const std::string& detail = {});
  /// Raises the total (a run extended past its planned length); the ETA follows.
  void extend_total(double total);
  /// Reports the stage finished at done = total.
  void finish(const std::string& detail = {});
  /// Reports the stage finished at `done` (a stage that stopped short, e.g. a fill that placed fewer spheres).
  void finish_at(double done, const std::string& detail = {});
  ProgressReport current() const;
  bool active() const { return sink_ != nullptr; }

 private:
  void send(const std::string& detail, bool finished);
  ProgressSink* sink_;
  ProgressClock clock_;
  ProgressReport report_;
  double start_s_ = 0.0, start_done_ = 0.0, skipped_ = 0.0;
};

/// Plain lines, one per stage start, every `step_percent` % of the total, every `interval_s` wall seconds of
/// the stage and at its end, e.g.
///   progress stage="run" done=0.25 total=1 unit=s percent=25.0 rate_per_s=0.0125 eta_s=60 elapsed_s=20
/// followed by detail="..." when the report has one. Messages are written as they come.
class PlainProgressRenderer : public ProgressSink {
 public:
  explicit PlainProgressRenderer(std::ostream& out, double step_percent = 10.0, double interval_s = 10.0);
  void report(const ProgressReport& r) override;
  void message(const std::string& line) override;
  /// The line written for a report.
  static std::string format(const ProgressReport& r);

 private:
  struct Printed {
    double percent = 0.0, elapsed_s = 0.0;
  };
  std::ostream& out_;
  double step_percent_, interval_s_;
  std::map<std::string, Printed> last_;
  std::mutex mutex_;
};

/// A bar redrawn in place ('\r', then erase to the end of the line), at most every `min_redraw_s` wall seconds
/// of `clock`; a finished stage's bar stays on its own line. Messages erase the bar, print, and redraw it.
class TerminalProgressRenderer : public ProgressSink {
 public:
  explicit TerminalProgressRenderer(std::ostream& out, double min_redraw_s = 0.2, int bar_width = 24,
                                    ProgressClock clock = {});
  void report(const ProgressReport& r) override;
  void message(const std::string& line) override;
  /// The bar drawn for a report (no '\r', no newline).
  static std::string format(const ProgressReport& r, int bar_width);

 private:
  std::ostream& out_;
  double min_redraw_s_;
  int bar_width_;
  ProgressClock clock_;
  double last_draw_s_ = -1e300;
  std::string drawn_;  ///< the bar on screen, empty when none
  std::mutex mutex_;
};

/// Forwards to `inner` with "prefix: " in front of every stage name and message (parallel runs of a sweep).
class PrefixedProgressSink : public ProgressSink {
 public:
  PrefixedProgressSink(ProgressSink* inner, std::string prefix) : inner_(inner), prefix_(std::move(prefix)) {}
  void report(const ProgressReport& r) override;
  void message(const std::string& line) override;

 private:
  ProgressSink* inner_;
  std::string prefix_;
};

/// A wall-clock span for people: "45 s", "3 min 05 s", "2 h 04 min".
std::string format_duration_s(double seconds);

}  // namespace auger

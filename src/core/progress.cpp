#include "auger/core/progress.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <utility>

namespace auger {

double steady_clock_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

ProgressStage::ProgressStage(ProgressSink* sink, std::string stage, std::string unit, double total, double done,
                             ProgressClock clock)
    : sink_(sink), clock_(clock ? std::move(clock) : ProgressClock(steady_clock_seconds)) {
  report_.stage = std::move(stage);
  report_.unit = std::move(unit);
  report_.total = std::max(0.0, total);
  report_.done = std::clamp(done, 0.0, report_.total);
  start_done_ = report_.done;
  if (sink_ == nullptr) return;
  start_s_ = clock_();
  send({}, false);
}

void ProgressStage::update(double done, const std::string& detail) {
  if (sink_ == nullptr) return;
  report_.done = std::clamp(done, 0.0, report_.total);
  send(detail, false);
}

void ProgressStage::skip(double units, const std::string& detail) {
  if (sink_ == nullptr) return;
  const double before = report_.done;
  report_.done = std::clamp(before + units, 0.0, report_.total);
  skipped_ += report_.done - before;
  send(detail, false);
}

void ProgressStage::extend_total(double total) { report_.total = std::max(report_.total, total); }

void ProgressStage::finish(const std::string& detail) { finish_at(report_.total, detail); }

void ProgressStage::finish_at(double done, const std::string& detail) {
  if (sink_ == nullptr || report_.finished) return;
  report_.done = std::clamp(done, 0.0, report_.total);
  send(detail, true);
}

ProgressReport ProgressStage::current() const { return report_; }

void ProgressStage::send(const std::string& detail, bool finished) {
  report_.elapsed_s = std::max(0.0, clock_() - start_s_);
  report_.detail = detail;
  report_.finished = finished;
  const double worked = report_.done - start_done_ - skipped_;
  if (report_.elapsed_s > 0.0 && worked > 0.0) {
    report_.rate_per_s = worked / report_.elapsed_s;
    report_.eta_s = (report_.total - report_.done) / report_.rate_per_s;
  } else {
    report_.rate_per_s = 0.0;
    report_.eta_s = report_.done >= report_.total ? 0.0 : -1.0;
  }
  if (finished) report_.eta_s = 0.0;
  sink_->report(report_);
}

namespace {

std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

double percent_of(const ProgressReport& r) { return r.total > 0.0 ? 100.0 * r.done / r.total : 100.0; }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += (ch == '\n' || ch == '\r') ? ' ' : ch;
  }
  return out + "\"";
}

}  // namespace

std::string format_duration_s(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "?";
  const auto s = static_cast<long long>(std::llround(seconds));
  char buffer[48];
  if (s < 60) {
    std::snprintf(buffer, sizeof buffer, "%lld s", s);
  } else if (s < 3600) {
    std::snprintf(buffer, sizeof buffer, "%lld min %02lld s", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%lld h %02lld min", s / 3600, (s % 3600) / 60);
  }
  return buffer;
}

PlainProgressRenderer::PlainProgressRenderer(std::ostream& out, double step_percent, double interval_s)
    : out_(out), step_percent_(step_percent), interval_s_(interval_s) {}

std::string PlainProgressRenderer::format(const ProgressReport& r) {
  char pct[16];
  std::snprintf(pct, sizeof pct, "%.1f", percent_of(r));
  std::string line = "progress stage=" + quoted(r.stage) + " done=" + number(r.done) + " total=" + number(r.total) +
                     " unit=" + r.unit + " percent=" + pct;
  line += " rate_per_s=" + (r.rate_per_s > 0.0 ? number(r.rate_per_s) : std::string("?"));
  line += " eta_s=" + (r.eta_s >= 0.0 ? number(std::round(r.eta_s)) : std::string("?"));
  line += " elapsed_s=" + number(std::round(r.elapsed_s));
  if (r.finished) line += " finished";
  if (!r.detail.empty()) line += " detail=" + quoted(r.detail);
  return line;
}

void PlainProgressRenderer::report(const ProgressReport& r) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const double pct = percent_of(r);
  const auto it = last_.find(r.stage);
  bool print = it == last_.end() || r.finished;
  if (!print && step_percent_ > 0.0) {
    print = std::floor(pct / step_percent_) > std::floor(it->second.percent / step_percent_);
  }
  if (!print && interval_s_ > 0.0) print = r.elapsed_s - it->second.elapsed_s >= interval_s_;
  if (!print) return;
  out_ << format(r) << '\n' << std::flush;
  if (r.finished) {
    last_.erase(r.stage);
  } else {
    last_[r.stage] = Printed{pct, r.elapsed_s};
  }
}

void PlainProgressRenderer::message(const std::string& line) {
  const std::lock_guard<std::mutex> lock(mutex_);
  out_ << line << '\n' << std::flush;
}

TerminalProgressRenderer::TerminalProgressRenderer(std::ostream& out, double min_redraw_s, int bar_width,
                                                   ProgressClock clock)
    : out_(out),
      min_redraw_s_(min_redraw_s),
      bar_width_(std::max(4, bar_width)),
      clock_(clock ? std::move(clock) : ProgressClock(steady_clock_seconds)) {}

std::string TerminalProgressRenderer::format(const ProgressReport& r, int bar_width) {
  const double fraction = r.total > 0.0 ? std::clamp(r.done / r.total, 0.0, 1.0) : 1.0;
  const auto full = static_cast<int>(std::floor(fraction * bar_width));
  char pct[16];
  std::snprintf(pct, sizeof pct, "%3.0f%%", 100.0 * fraction);
  std::string line = r.stage + " [" + std::string(static_cast<std::size_t>(full), '#') +
                     std::string(static_cast<std::size_t>(bar_width - full), '.') + "] " + pct + " " + number(r.done) +
                     "/" + number(r.total) + " " + r.unit;
  if (r.rate_per_s > 0.0) line += ", " + number(r.rate_per_s) + " " + r.unit + "/s";
  if (r.finished) {
    line += ", took " + format_duration_s(r.elapsed_s);
  } else {
    line += ", ETA " + (r.eta_s >= 0.0 ? format_duration_s(r.eta_s) : std::string("?"));
  }
  if (!r.detail.empty()) line += "  " + r.detail;
  return line;
}

void TerminalProgressRenderer::report(const ProgressReport& r) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const double now = clock_();
  if (!r.finished && now - last_draw_s_ < min_redraw_s_) return;
  last_draw_s_ = now;
  const std::string bar = format(r, bar_width_);
  out_ << '\r' << bar << "\x1b[K";
  if (r.finished) {
    out_ << '\n';
    drawn_.clear();
  } else {
    drawn_ = bar;
  }
  out_ << std::flush;
}

void TerminalProgressRenderer::message(const std::string& line) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!drawn_.empty()) out_ << "\r\x1b[K";
  out_ << line << '\n';
  if (!drawn_.empty()) out_ << drawn_ << "\x1b[K";
  out_ << std::flush;
}

void PrefixedProgressSink::report(const ProgressReport& r) {
  if (inner_ == nullptr) return;
  ProgressReport copy = r;
  copy.stage = prefix_ + ": " + r.stage;
  inner_->report(copy);
}

void PrefixedProgressSink::message(const std::string& line) {
  if (inner_ != nullptr) inner_->message(prefix_ + ": " + line);
}

}  // namespace auger

// Progress stages and renderers with an injected clock: rate and ETA against hand values, the plain renderer's
// lines for a scripted sequence, the terminal renderer's redraw and throttling.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "auger/core/progress.hpp"

namespace {

using auger::PlainProgressRenderer;
using auger::ProgressReport;
using auger::ProgressSink;
using auger::ProgressStage;
using auger::TerminalProgressRenderer;

struct FakeClock {
  double now = 0.0;
  auger::ProgressClock fn() {
    return [this] { return now; };
  }
};

struct Recorder : ProgressSink {
  std::vector<ProgressReport> reports;
  std::vector<std::string> messages;
  void report(const ProgressReport& r) override { reports.push_back(r); }
  void message(const std::string& line) override { messages.push_back(line); }
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(Progress, RateAndEtaAreTheHandValues) {
  FakeClock clock;
  clock.now = 100.0;  // the stage measures from its own start
  Recorder sink;
  ProgressStage stage(&sink, "fill", "spheres", 10.0, 0.0, clock.fn());
  ASSERT_EQ(sink.reports.size(), 1u);
  EXPECT_EQ(sink.reports[0].eta_s, -1.0);  // nothing done yet: unknown
  clock.now = 102.0;
  stage.update(1.0);
  // 1 sphere in 2 s: 0.5 /s; 9 left: 18 s
  EXPECT_DOUBLE_EQ(sink.reports.back().rate_per_s, 0.5);
  EXPECT_DOUBLE_EQ(sink.reports.back().eta_s, 18.0);
  EXPECT_DOUBLE_EQ(sink.reports.back().elapsed_s, 2.0);
  clock.now = 108.0;
  stage.update(4.0, "round 2");
  // 4 in 8 s: 0.5 /s; 6 left: 12 s
  EXPECT_DOUBLE_EQ(sink.reports.back().eta_s, 12.0);
  EXPECT_EQ(sink.reports.back().detail, "round 2");
  stage.update(25.0);  // clamped to the total
  EXPECT_DOUBLE_EQ(sink.reports.back().done, 10.0);
  EXPECT_DOUBLE_EQ(sink.reports.back().eta_s, 0.0);
}

TEST(Progress, SkippedUnitsAndAResumedStartDoNotRaiseTheRate) {
  FakeClock clock;
  Recorder sink;
  // resumed at 2 of 10 s simulated: only what this session does counts for the rate
  ProgressStage stage(&sink, "run", "s", 10.0, 2.0, clock.fn());
  clock.now = 4.0;
  stage.update(3.0);
  EXPECT_DOUBLE_EQ(sink.reports.back().rate_per_s, 0.25);  // 1 s simulated in 4 s of wall time
  EXPECT_DOUBLE_EQ(sink.reports.back().eta_s, 28.0);       // 7 s left at 0.25 /s
  ProgressStage points(&sink, "points", "points", 10.0, 0.0, clock.fn());
  points.skip(4.0);  // four from the cache, at once
  EXPECT_DOUBLE_EQ(sink.reports.back().done, 4.0);
  EXPECT_EQ(sink.reports.back().eta_s, -1.0);
  clock.now = 7.0;
  points.update(7.0);  // three computed in 3 s: 1 /s, three left: 3 s
  EXPECT_DOUBLE_EQ(sink.reports.back().rate_per_s, 1.0);
  EXPECT_DOUBLE_EQ(sink.reports.back().eta_s, 3.0);
  points.finish();
  EXPECT_TRUE(sink.reports.back().finished);
  EXPECT_DOUBLE_EQ(sink.reports.back().done, 10.0);
  const auto n = sink.reports.size();
  points.finish();  // once only
  EXPECT_EQ(sink.reports.size(), n);
}

TEST(Progress, NullSinkDoesNothing) {
  ProgressStage stage(nullptr, "run", "s", 1.0);
  stage.update(0.5);
  stage.finish();
  EXPECT_FALSE(stage.active());
}

TEST(Progress, PlainRendererPrintsEveryStepAndTheEnd) {
  FakeClock clock;
  std::ostringstream out;
  PlainProgressRenderer plain(out, 25.0, 100.0);
  ProgressStage stage(&plain, "run", "s", 8.0, 0.0, clock.fn());
  clock.now = 1.0;
  stage.update(1.0);  // 12.5 %: below the next step, no line
  clock.now = 2.0;
  stage.update(2.0);  // 25 %
  clock.now = 3.0;
  stage.update(2.5);  // 31 %: no line
  clock.now = 5.0;
  stage.update(4.0, "mass flow 0.1 kg/s");  // 50 %
  plain.message("a message");
  clock.now = 10.0;
  stage.finish();
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 5u) << out.str();
  EXPECT_EQ(lines[0], "progress stage=\"run\" done=0 total=8 unit=s percent=0.0 rate_per_s=? eta_s=? elapsed_s=0");
  // 2 s simulated in 2 s: rate 1, 6 s left
  EXPECT_EQ(lines[1], "progress stage=\"run\" done=2 total=8 unit=s percent=25.0 rate_per_s=1 eta_s=6 elapsed_s=2");
  // 4 in 5 s: rate 0.8, 4 left: 5 s
  EXPECT_EQ(lines[2],
            "progress stage=\"run\" done=4 total=8 unit=s percent=50.0 rate_per_s=0.8 eta_s=5 elapsed_s=5 "
            "detail=\"mass flow 0.1 kg/s\"");
  EXPECT_EQ(lines[3], "a message");
  EXPECT_EQ(lines[4],
            "progress stage=\"run\" done=8 total=8 unit=s percent=100.0 rate_per_s=0.8 eta_s=0 elapsed_s=10 finished");
  EXPECT_EQ(out.str().find('\r'), std::string::npos);
}

TEST(Progress, PlainRendererPrintsAfterTheInterval) {
  FakeClock clock;
  std::ostringstream out;
  PlainProgressRenderer plain(out, 0.0, 3.0);
  ProgressStage stage(&plain, "settle", "s", 100.0, 0.0, clock.fn());
  for (int t = 1; t <= 7; ++t) {
    clock.now = t;
    stage.update(t);
  }
  // lines at 0 (start), 3 and 6 s of wall time
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 3u) << out.str();
  EXPECT_NE(lines[1].find("elapsed_s=3"), std::string::npos);
  EXPECT_NE(lines[2].find("elapsed_s=6"), std::string::npos);
}

TEST(Progress, TerminalRendererRedrawsInPlaceAndThrottles) {
  FakeClock stage_clock, draw_clock;
  std::ostringstream out;
  TerminalProgressRenderer tty(out, 0.5, 10, draw_clock.fn());
  ProgressStage stage(&tty, "run", "s", 4.0, 0.0, stage_clock.fn());
  draw_clock.now = 0.1;
  stage_clock.now = 1.0;
  stage.update(1.0);  // within 0.5 s of the first draw: skipped
  draw_clock.now = 0.7;
  stage_clock.now = 2.0;
  stage.update(2.0);
  tty.message("note");
  draw_clock.now = 0.8;
  stage_clock.now = 4.0;
  stage.finish();  // a finished stage is always drawn
  const std::string text = out.str();
  const std::string second = TerminalProgressRenderer::format(stage.current(), 10);
  EXPECT_EQ(second, "run [##########] 100% 4/4 s, 1 s/s, took 4 s");
  EXPECT_EQ(text.find("25%"), std::string::npos) << "the throttled update must not be drawn";
  EXPECT_NE(text.find("\rrun [#####.....]  50% 2/4 s, 1 s/s, ETA 2 s\x1b[K"), std::string::npos) << text;
  EXPECT_NE(text.find("\r\x1b[Knote\nrun [#####"), std::string::npos) << "a message erases and redraws the bar";
  EXPECT_EQ(text.back(), '\n');
}

TEST(Progress, DurationsForPeople) {
  EXPECT_EQ(auger::format_duration_s(45.4), "45 s");
  EXPECT_EQ(auger::format_duration_s(185.0), "3 min 05 s");
  EXPECT_EQ(auger::format_duration_s(7440.0), "2 h 04 min");
  EXPECT_EQ(auger::format_duration_s(-1.0), "?");
}

}  // namespace

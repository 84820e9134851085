// Runner: cache hits, retries, failures, corrupt entries, concurrent campaigns on one cache directory.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/core/progress.hpp"
#include "auger/pipeline/runner.hpp"

namespace fs = std::filesystem;
using namespace auger::pipeline;

namespace {
fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("auger_runner_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<EvaluationInput> inputs(int n) {
  std::vector<EvaluationInput> v;
  for (int i = 0; i < n; ++i) {
    EvaluationInput in;
    in.case_id = "test";
    in.parameters = {{"a", 0.1 * i}, {"b", 1.0 / 3.0}};
    in.speed_rpm = 100;
    in.seed = static_cast<std::uint64_t>(i);
    v.push_back(in);
  }
  return v;
}

AnalyticEvaluator linear() {
  return AnalyticEvaluator("linear", [](const EvaluationInput& in) { return 1.0 + in.parameter("a") - in.parameter("b"); }, 1e-3);
}
}  // namespace

TEST(Runner, CanonicalInputIsExactAndOrderFree) {
  EvaluationInput a;
  a.parameters = {{"x", 0.1}, {"y", 0.2}};
  EvaluationInput b;
  b.parameters = {{"y", 0.2}, {"x", 0.1}};
  EXPECT_EQ(canonical_input(a, "analytic", "v"), canonical_input(b, "analytic", "v"));
  // one ulp changes the key: doubles are written exactly (hexadecimal floating point)
  b.parameters["x"] = std::nextafter(0.1, 1.0);
  EXPECT_NE(canonical_input(a, "analytic", "v"), canonical_input(b, "analytic", "v"));
  EXPECT_NE(canonical_input(a, "analytic", "v"), canonical_input(a, "analytic", "v2"));
  EXPECT_NE(canonical_input(a, "analytic", "v"), canonical_input(a, "dem", "v"));
  a.parameters["bad=name"] = 1;
  EXPECT_THROW(canonical_input(a, "analytic", "v"), auger::InputError);
}

TEST(Runner, SecondRunIsServedFromTheCache) {
  const auto dir = scratch("cache");
  auto ev = linear();
  const auto in = inputs(7);
  Runner r1(ev, {dir, 2, 2, {}});
  const auto first = r1.run(in, "t");
  EXPECT_EQ(ev.calls(), 7);
  Runner r2(ev, {dir, 2, 2, {}});
  const auto second = r2.run(in, "t");
  EXPECT_EQ(ev.calls(), 7) << "a repeated run must perform zero evaluations";
  EXPECT_EQ(r2.statistics().cache_hits, 7);
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_TRUE(second[i].cached);
    // bit-identical: the cache stores the exact double
    EXPECT_EQ(first[i].result.mass_flow_kg_s, second[i].result.mass_flow_kg_s);
    EXPECT_EQ(first[i].result.std_error_kg_s, second[i].result.std_error_kg_s);
  }
}

TEST(Runner, FlakyOnceIsRetriedAndSucceeds) {
  auto inner = linear();
  FlakyEvaluator flaky(inner, [](const EvaluationInput& in) { return in.seed == 2; }, 1);
  std::vector<std::string> lines;
  Runner r(flaky, {{}, 1, 2, [&](const std::string& s) { lines.push_back(s); }});
  const auto out = r.run(inputs(4), "t");
  EXPECT_TRUE(out[2].result.ok());
  EXPECT_EQ(out[2].attempts, 2);
  EXPECT_EQ(r.statistics().retries, 1);
  EXPECT_EQ(r.statistics().failed, 0);
  EXPECT_EQ(flaky.failures_injected(), 1);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_NE(lines[2].find("after a retry"), std::string::npos) << lines[2];
  EXPECT_NE(lines[0].find("run 1/4"), std::string::npos) << lines[0];
}

TEST(Runner, FailingTwiceIsMarkedFailedAndNotCached) {
  const auto dir = scratch("fail");
  auto inner = linear();
  FlakyEvaluator flaky(inner, [](const EvaluationInput& in) { return in.seed == 1; }, 5);
  Runner r(flaky, {dir, 1, 2, {}});
  const auto out = r.run(inputs(3), "t");
  EXPECT_FALSE(out[1].result.ok());
  EXPECT_EQ(out[1].result.failure, FailureKind::solver_error);
  EXPECT_EQ(out[1].attempts, 2);
  EXPECT_EQ(out[1].attempt_errors.size(), 2u);
  EXPECT_TRUE(out[0].result.ok());
  EXPECT_TRUE(out[2].result.ok());
  EXPECT_EQ(r.statistics().failed, 1);
  EXPECT_FALSE(fs::exists(r.cache_path(out[1].key))) << "failed runs are retried next time, not cached";
  EXPECT_TRUE(fs::exists(r.cache_path(out[0].key)));
}

TEST(Runner, NonFiniteResponseIsAFailure) {
  AnalyticEvaluator nan_ev("nan", [](const EvaluationInput&) { return std::nan(""); });
  Runner r(nan_ev, {{}, 1, 2, {}});
  const auto out = r.run(inputs(1), "t");
  EXPECT_FALSE(out[0].result.ok());
  EXPECT_EQ(out[0].result.failure, FailureKind::not_finite);
  EXPECT_EQ(nan_ev.calls(), 2);
}

TEST(Runner, CorruptEntryIsDetectedAndRecomputed) {
  const auto dir = scratch("corrupt");
  auto ev = linear();
  const auto in = inputs(3);
  Runner r1(ev, {dir, 1, 2, {}});
  const auto first = r1.run(in, "t");
  // truncate one entry, flip a digit of the stored result in another (checksum must catch it)
  const auto p0 = r1.cache_path(first[0].key);
  const auto size = fs::file_size(p0);
  fs::resize_file(p0, size / 2);
  const auto p1 = r1.cache_path(first[1].key);
  std::string text;
  {
    std::ifstream f(p1);
    text.assign(std::istreambuf_iterator<char>(f), {});
  }
  const auto pos = text.find("0x1.");
  ASSERT_NE(pos, std::string::npos);
  text[pos + 4] = text[pos + 4] == '0' ? '1' : '0';
  std::ofstream(p1) << text;
  const long before = ev.calls();
  Runner r2(ev, {dir, 1, 2, {}});
  const auto second = r2.run(in, "t");
  EXPECT_EQ(ev.calls() - before, 2) << "the two damaged entries are recomputed, the intact one is not";
  EXPECT_EQ(r2.statistics().corrupt_entries, 2);
  for (std::size_t i = 0; i < in.size(); ++i) EXPECT_EQ(first[i].result.mass_flow_kg_s, second[i].result.mass_flow_kg_s);
  // and rewritten: a third run is all cache hits
  Runner r3(ev, {dir, 1, 2, {}});
  r3.run(in, "t");
  EXPECT_EQ(r3.statistics().cache_hits, 3);
}

TEST(Runner, TwoCampaignsOnOneCacheDirectory) {
  const auto dir = scratch("shared");
  auto ev1 = linear();
  auto ev2 = linear();
  const auto in = inputs(40);
  std::thread t1([&] { Runner(ev1, {dir, 2, 2, {}}).run(in, "a"); });
  std::thread t2([&] { Runner(ev2, {dir, 2, 2, {}}).run(in, "b"); });
  t1.join();
  t2.join();
  auto ev3 = linear();
  Runner r3(ev3, {dir, 2, 2, {}});
  r3.run(in, "c");
  EXPECT_EQ(ev3.calls(), 0);
  EXPECT_EQ(r3.statistics().corrupt_entries, 0);
  // no temporary files left behind
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) {
      EXPECT_EQ(e.path().extension(), ".json") << e.path();
    }
}

TEST(Runner, ParallelResultsEqualSerial) {
  auto ev = linear();
  const auto in = inputs(9);
  const auto a = Runner(ev, {{}, 1, 2, {}}).run(in, "s");
  const auto b = Runner(ev, {{}, 3, 2, {}}).run(in, "p");
  for (std::size_t i = 0; i < in.size(); ++i) EXPECT_EQ(a[i].result.mass_flow_kg_s, b[i].result.mass_flow_kg_s);
}

// The runner reports each run() call as one stage in points: total = the points, finished at the end; on a second
// run every point comes from the cache, counts as done but not towards the rate (no rate, no ETA from it).
TEST(Runner, ReportsPointsAsAStageAndSkipsCachedOnes) {
  struct Stages : auger::ProgressSink {
    std::vector<auger::ProgressReport> reports;
    void report(const auger::ProgressReport& r) override { reports.push_back(r); }
    void message(const std::string&) override {}
  };
  const auto dir = scratch("stages");
  auto ev = linear();
  const auto in = inputs(5);
  Stages first, second;
  RunnerOptions o{dir, 2, 2, {}};
  o.progress_sink = &first;
  Runner(ev, o).run(in, "screening");
  ASSERT_EQ(first.reports.size(), 7u);  // the start, one per point, the end
  EXPECT_EQ(first.reports.front().stage, "screening");
  EXPECT_EQ(first.reports.front().unit, "points");
  EXPECT_DOUBLE_EQ(first.reports.front().total, 5.0);
  EXPECT_DOUBLE_EQ(first.reports.front().done, 0.0);
  for (std::size_t k = 1; k <= 5; ++k) EXPECT_DOUBLE_EQ(first.reports[k].done, static_cast<double>(k));
  EXPECT_TRUE(first.reports.back().finished);
  o.progress_sink = &second;
  Runner(ev, o).run(in, "screening");
  ASSERT_EQ(second.reports.size(), 7u);
  for (std::size_t k = 1; k <= 5; ++k) {
    EXPECT_NE(second.reports[k].detail.find("cached"), std::string::npos) << second.reports[k].detail;
    EXPECT_EQ(second.reports[k].rate_per_s, 0.0) << "cached points take no time: no rate from them";
  }
  EXPECT_DOUBLE_EQ(second.reports.back().done, 5.0);
}

// The runner's distributed mode with an in-process stand-in for MPI: two "ranks" on two threads exchange their
// records through a shared board (the same contract as MpiSession::all_gather). Checks that the points are split
// by index, that every rank ends with every result (the same as a local run), and that a campaign run this way
// writes the same campaign.json as a local one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>

#include <barrier>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "auger/pipeline/campaign.hpp"
#include "auger/pipeline/runner.hpp"

namespace fs = std::filesystem;
using namespace auger::pipeline;

namespace {

struct Board {
  explicit Board(int n) : size(n), sync(n), texts(static_cast<std::size_t>(n)) {}
  int size;
  std::barrier<> sync;
  std::vector<std::string> texts;
};

class ThreadRank : public Distribution {
 public:
  ThreadRank(Board& b, int r) : board_(b), rank_(r) {}
  int rank() const override { return rank_; }
  int size() const override { return board_.size; }
  std::vector<std::string> all_gather(const std::string& text) override {
    board_.texts[static_cast<std::size_t>(rank_)] = text;
    board_.sync.arrive_and_wait();
    auto out = board_.texts;
    board_.sync.arrive_and_wait();  // nobody overwrites before everyone has read
    return out;
  }

 private:
  Board& board_;
  int rank_;
};

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("auger_distributed_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double square(const EvaluationInput& in) { return in.parameter("x") * in.parameter("x"); }

TEST(RunnerDistributed, PointsAreSplitByIndexAndEveryRankGetsEveryResult) {
  std::vector<EvaluationInput> inputs;
  for (int i = 0; i < 7; ++i) {
    EvaluationInput in;
    in.parameters = {{"x", 0.5 * i}};
    in.seed = static_cast<std::uint64_t>(i);
    inputs.push_back(in);
  }
  Board board(2);
  AnalyticEvaluator ev0("square", square), ev1("square", square);
  std::vector<RunRecord> r0, r1;
  std::thread t0([&] {
    ThreadRank rank(board, 0);
    RunnerOptions o;
    o.distribution = &rank;
    r0 = Runner(ev0, o).run(inputs, "t");
  });
  std::thread t1([&] {
    ThreadRank rank(board, 1);
    RunnerOptions o;
    o.distribution = &rank;
    r1 = Runner(ev1, o).run(inputs, "t");
  });
  t0.join();
  t1.join();
  EXPECT_EQ(ev0.calls(), 4);  // points 0, 2, 4, 6
  EXPECT_EQ(ev1.calls(), 3);  // points 1, 3, 5
  ASSERT_EQ(r0.size(), inputs.size());
  ASSERT_EQ(r1.size(), inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    EXPECT_EQ(r0[i].result.mass_flow_kg_s, 0.25 * static_cast<double>(i * i));  // exact: x = i/2 is a binary fraction
    EXPECT_EQ(r1[i].result.mass_flow_kg_s, r0[i].result.mass_flow_kg_s);
    EXPECT_EQ(r0[i].rank, static_cast<int>(i % 2));
  }
}

TEST(RunnerDistributed, FailuresAreMarkedOnEveryRank) {
  std::vector<EvaluationInput> inputs(4);
  for (int i = 0; i < 4; ++i) inputs[static_cast<std::size_t>(i)].parameters = {{"x", i}};
  Board board(2);
  auto f = [](const EvaluationInput& in) { return in.parameter("x") == 3 ? std::nan("") : 1.0; };
  AnalyticEvaluator ev0("nan-at-3", f), ev1("nan-at-3", f);
  std::vector<RunRecord> r0, r1;
  std::thread t0([&] {
    ThreadRank rank(board, 0);
    RunnerOptions o;
    o.distribution = &rank;
    r0 = Runner(ev0, o).run(inputs, "t");
  });
  std::thread t1([&] {
    ThreadRank rank(board, 1);
    RunnerOptions o;
    o.distribution = &rank;
    r1 = Runner(ev1, o).run(inputs, "t");
  });
  t0.join();
  t1.join();
  EXPECT_FALSE(r0[3].result.ok());
  EXPECT_FALSE(r1[3].result.ok());
  EXPECT_EQ(r0[3].result.failure, FailureKind::not_finite);
  EXPECT_EQ(r0[3].attempts, 2);  // retried once on rank 1, reported to rank 0
}

TEST(RunnerDistributed, CampaignOnTwoRanksWritesTheLocalCampaignJson) {
  const auto card = load_campaign_card(fs::path(AUGER_SOURCE_DIR) / "models" / "campaigns" / "analytic_demo.toml");
  const auto dir = scratch("campaign");
  {
    CampaignOptions o;
    o.out_dir = dir / "local";
    o.charts = false;
    run_campaign(card, o);
  }
  Board board(2);
  auto rank_run = [&](int r) {
    ThreadRank rank(board, r);
    CampaignOptions o;
    o.out_dir = dir / ("rank" + std::to_string(r));
    o.cache_dir = dir / "shared_cache";
    o.charts = false;
    o.distribution = &rank;
    run_campaign(card, o);
  };
  std::thread t0(rank_run, 0), t1(rank_run, 1);
  t0.join();
  t1.join();
  const std::string local = slurp(dir / "local" / "campaign.json");
  ASSERT_FALSE(local.empty());
  EXPECT_EQ(slurp(dir / "rank0" / "campaign.json"), local);
  EXPECT_EQ(slurp(dir / "rank1" / "campaign.json"), local);
}

}  // namespace

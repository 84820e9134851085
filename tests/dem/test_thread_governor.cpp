// The thread governor on scripted step times: it keeps the team where the team is faster, drops to one thread
// where one thread is faster (a shared machine), comes back when the team pays again, and spends few windows
// trying the count it does not use.
#include <gtest/gtest.h>

#include <cstddef>

#include "auger/dem/thread_governor.hpp"

namespace auger::dem {
namespace {

// Runs `steps` steps of a machine on which a step takes team_s on the team and single_s on one thread;
// returns how many of them ran on one thread.
std::size_t run(ThreadGovernor& g, int team, double team_s, double single_s, std::size_t steps) {
  std::size_t single = 0;
  for (std::size_t s = 0; s < steps; ++s) {
    const int t = g.threads(team);
    EXPECT_TRUE(t == 1 || t == team) << t;
    single += t == 1 ? 1 : 0;
    g.record(t == 1 ? single_s : team_s);
  }
  return single;
}

TEST(ThreadGovernor, KeepsTheTeamWhereItIsFaster) {
  // Idle machine: 2 threads at 1.85x one thread. The tries of one thread back off to one window in 64 (64 steps
  // each): after the first tries, under 2 % of the steps run on one thread.
  ThreadGovernor g(64, 4, 64);
  run(g, 2, 1.0e-3, 1.85e-3, 64 * 200);  // the back-off settles
  const std::size_t single = run(g, 2, 1.0e-3, 1.85e-3, 64 * 650);
  EXPECT_GT(single, 0u);  // it keeps trying (a load may go away or come)
  EXPECT_LT(static_cast<double>(single) / (64.0 * 650.0), 0.02);
  EXPECT_EQ(g.chosen_threads(), 2);
  EXPECT_NEAR(g.team_step_s(), 1.0e-3, 1e-15);  // window means of equal steps
  EXPECT_NEAR(g.single_step_s(), 1.85e-3, 1e-15);
}

TEST(ThreadGovernor, DropsToOneThreadWhereTheTeamIsSlower) {
  // Another process holds a core: the team's step 3x one thread's. After the first try (4 windows on the
  // team, one on one thread) nearly every step runs on one thread: the team is tried one window in 65 at the
  // longest interval, less often than that before the back-off settles.
  ThreadGovernor g(64, 4, 64);
  const std::size_t first = run(g, 2, 3.0e-3, 1.0e-3, 64 * 6);
  EXPECT_GT(first, 64u);
  const std::size_t single = run(g, 2, 3.0e-3, 1.0e-3, 64 * 650);
  EXPECT_GT(static_cast<double>(single) / (64.0 * 650.0), 0.97);
  EXPECT_EQ(g.chosen_threads(), 1);
}

TEST(ThreadGovernor, ComesBackToTheTeamWhenTheLoadGoes) {
  ThreadGovernor g(64, 4, 64);
  run(g, 2, 3.0e-3, 1.0e-3, 64 * 400);  // loaded: one thread
  EXPECT_EQ(g.chosen_threads(), 1);
  // The load goes: within the longest interval (64 windows) and one try the team is back.
  run(g, 2, 0.55e-3, 1.0e-3, 64 * 66);
  EXPECT_EQ(g.chosen_threads(), 2);
}

TEST(ThreadGovernor, ANearTieChangesNothing) {
  // The other count must win by more than the margin (5 %): a 2 % difference keeps the team.
  ThreadGovernor g(64, 4, 64);
  EXPECT_EQ(run(g, 2, 1.0e-3, 0.98e-3, 64 * 300) < 64 * 30, true);
  EXPECT_EQ(g.chosen_threads(), 2);
}

TEST(ThreadGovernor, OneThreadTeamsAndNewTeams) {
  ThreadGovernor g(8, 1, 4);
  EXPECT_EQ(run(g, 1, 1.0, 1.0, 100), 100u);  // a team of one: nothing to choose
  EXPECT_EQ(g.windows(), 0u);
  run(g, 4, 3.0e-3, 1.0e-3, 8 * 20);
  EXPECT_EQ(g.chosen_threads(), 1);
  EXPECT_EQ(g.threads(3), 3);  // a new team starts over with all of it
}

}  // namespace
}  // namespace auger::dem

// Neighbour list against brute force on random configurations, open and periodic boxes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>

#include "auger/core/error.hpp"
#include "auger/dem/neighbor_list.hpp"

using namespace auger::dem;

namespace {

std::set<std::pair<std::uint32_t, std::uint32_t>> brute_force(const std::vector<Vec3>& x, const std::vector<double>& r,
                                                              const Box& box, double reach_extra) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t i = 0; i < x.size(); ++i) {
    for (std::uint32_t j = i + 1; j < x.size(); ++j) {
      const double reach = r[i] + r[j] + reach_extra;
      if (norm2(box.minimum_image(x[i] - x[j])) < reach * reach) pairs.emplace(i, j);
    }
  }
  return pairs;
}

void check_random(std::array<bool, 3> periodic, Vec3 hi, std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  Box box{{0, 0, 0}, hi, periodic};
  std::uniform_real_distribution<double> ux(0.0, hi.x), uy(0.0, hi.y), uz(0.0, hi.z), ur(0.5e-3, 1e-3);
  std::vector<Vec3> x(n);
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = {ux(rng), uy(rng), uz(rng)};
    r[i] = ur(rng);
  }
  const double extra = 0.1e-3, skin = 0.3e-3;
  NeighborList list;
  list.build(x, r, box, extra, skin);
  std::set<std::pair<std::uint32_t, std::uint32_t>> found;
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const auto a = list.first()[k], b = list.second()[k];
    EXPECT_LT(a, b);
    // Sorted by the first particle: the force pass splits the pairs into blocks by their first particle.
    if (k > 0) {
      EXPECT_LE(list.first()[k - 1], a) << "pair " << k;
    }
    EXPECT_TRUE(found.emplace(a, b).second) << "duplicate pair " << a << "," << b;
  }
  const auto expected = brute_force(x, r, box, extra + skin);
  EXPECT_EQ(found, expected);
  EXPECT_GT(expected.size(), n / 4);  // the configuration is dense enough to exercise the cells
}

}  // namespace

TEST(NeighborList, MatchesBruteForceOpenBox) { check_random({false, false, false}, {0.02, 0.015, 0.01}, 600, 1); }

TEST(NeighborList, MatchesBruteForcePeriodicAllAxes) { check_random({true, true, true}, {0.02, 0.015, 0.01}, 600, 2); }

TEST(NeighborList, MatchesBruteForceMixedPeriodicAndFewCells) {
  // 0.0065 m along y holds only 2 cells (cutoff 2.4 mm): the deduplicated periodic offsets are exercised.
  check_random({true, true, false}, {0.012, 0.0065, 0.02}, 400, 3);
  check_random({false, true, true}, {0.03, 0.0049, 0.0049}, 300, 4);
}

TEST(NeighborList, RejectsTooShortPeriodicBox) {
  std::vector<Vec3> x{{0.001, 0.001, 0.001}};
  std::vector<double> r{1e-3};
  NeighborList list;
  Box box{{0, 0, 0}, {0.003, 0.1, 0.1}, {true, false, false}};
  EXPECT_THROW(list.build(x, r, box, 0.0, 1e-4), auger::InputError);
}

TEST(NeighborList, RebuildCriterionIsHalfTheSkin) {
  std::vector<Vec3> x{{0.01, 0.01, 0.01}, {0.02, 0.01, 0.01}};
  std::vector<double> r{1e-3, 1e-3};
  NeighborList list;
  list.build(x, r, Box{{0, 0, 0}, {0.05, 0.05, 0.05}, {false, false, false}}, 0.0, 2e-4);
  x[0].x += 0.99e-4;
  EXPECT_FALSE(list.needs_rebuild(x));
  x[0].x += 0.02e-4;
  EXPECT_TRUE(list.needs_rebuild(x));
}

TEST(Box, MinimumImageAndWrap) {
  Box box{{0, 0, 0}, {1, 2, 3}, {true, false, true}};
  const Vec3 d = box.minimum_image({0.9, 1.9, -2.9});
  EXPECT_NEAR(d.x, -0.1, 1e-15);
  EXPECT_NEAR(d.y, 1.9, 1e-15);
  EXPECT_NEAR(d.z, 0.1, 1e-15);
  const Vec3 p = box.wrap({-0.25, 5.0, 3.5});
  EXPECT_NEAR(p.x, 0.75, 1e-15);
  EXPECT_NEAR(p.y, 5.0, 1e-15);
  EXPECT_NEAR(p.z, 0.5, 1e-15);
}

TEST(NeighborList, ThreadedBuildGivesTheSerialListInOrder) {
  std::mt19937_64 rng(9);
  Box box{{0, 0, 0}, {0.03, 0.02, 0.02}, {true, false, true}};
  std::uniform_real_distribution<double> ux(0.0, 0.03), uy(0.0, 0.02), ur(0.5e-3, 1e-3);
  std::vector<Vec3> x(3000);
  std::vector<double> r(3000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = {ux(rng), uy(rng), uy(rng)};
    r[i] = ur(rng);
  }
  NeighborList serial, threaded;
  serial.build(x, r, box, 0.1e-3, 0.3e-3);
  threaded.build(x, r, box, 0.1e-3, 0.3e-3, 0);
  EXPECT_EQ(serial.first(), threaded.first());
  EXPECT_EQ(serial.second(), threaded.second());
  EXPECT_GT(serial.pair_count(), 1000u);
}

TEST(Box, MinimumImageIsTheNearestIntegerShiftExactly) {
  // minimum_image skips the rounding for |d| <= L/2; the result must be that of d - L·nearbyint(d/L) for every
  // separation, the boundary ±L/2 and multiples of L included (unwrapped positions give |d| > L). Exact equality
  // (==: the formula turns −0 into +0, the shortcut keeps −0; both are the same separation).
  Box box{{-0.5, 0, 0}, {0.7, 2.5, 3}, {true, true, false}};
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<double> separations{0.0, -0.0, 0.6, -0.6, 1.25, -1.25, 1.2, -1.2, 2.4, 3.6, std::nextafter(0.6, 1.0),
                                  std::nextafter(-0.6, -1.0)};
  for (int s = 0; s < 20000; ++s) separations.push_back(u(rng));
  const double lx = box.hi.x - box.lo.x, ly = box.hi.y - box.lo.y;
  for (double s : separations) {
    const Vec3 d = box.minimum_image({s, s, s});
    const double ex = s - lx * std::nearbyint(s / lx), ey = s - ly * std::nearbyint(s / ly);
    EXPECT_TRUE(d.x == ex) << "d = " << s << ": " << d.x << " against " << ex;
    EXPECT_TRUE(d.y == ey) << "d = " << s << ": " << d.y << " against " << ey;
    EXPECT_TRUE(d.z == s) << "d = " << s << ": " << d.z;  // not periodic
  }
}

TEST(NeighborList, ReusedListEqualsAFreshOneAfterThreadedSerialAndSmallerBuilds) {
  // build() keeps its scratch (cells, the pairs of each thread) from build to build: nothing of an earlier
  // build, threaded or larger, may leak into a later one.
  std::mt19937_64 rng(17);
  Box box{{0, 0, 0}, {0.03, 0.02, 0.02}, {true, false, true}};
  std::uniform_real_distribution<double> ux(0.0, 0.03), uy(0.0, 0.02), ur(0.5e-3, 1e-3);
  auto random_set = [&](std::size_t n) {
    std::pair<std::vector<Vec3>, std::vector<double>> set;
    for (std::size_t i = 0; i < n; ++i) {
      set.first.push_back({ux(rng), uy(rng), uy(rng)});
      set.second.push_back(ur(rng));
    }
    return set;
  };
  const auto large = random_set(3000), small = random_set(800), other = random_set(3000);
  NeighborList reused;
  auto expect_fresh = [&](const std::pair<std::vector<Vec3>, std::vector<double>>& set, std::size_t threshold,
                          const char* what) {
    reused.build(set.first, set.second, box, 0.1e-3, 0.3e-3, threshold);
    NeighborList fresh;
    fresh.build(set.first, set.second, box, 0.1e-3, 0.3e-3);
    EXPECT_EQ(reused.first(), fresh.first()) << what;
    EXPECT_EQ(reused.second(), fresh.second()) << what;
    EXPECT_EQ(reused.cell_order(), fresh.cell_order()) << what;
    EXPECT_GT(fresh.pair_count(), set.first.size() / 4) << what;
  };
  expect_fresh(large, 0, "threaded build of 3000");
  expect_fresh(small, static_cast<std::size_t>(-1), "serial build of 800 after it");
  expect_fresh(other, 0, "threaded build of another 3000");
  expect_fresh(small, 0, "threaded build of 800 after it");
}

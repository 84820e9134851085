// The pair histories' hot/cold store: every field of a ContactHistory survives a store and a load where the
// cold part exists, the hot fields where it does not, and emptiness is judged on what is stored.
#include "auger/dem/pair_history.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace auger::dem {
namespace {

ContactHistory full_history(double scale) {
  ContactHistory h;
  h.tangential_spring_m = Vec3{1.0, -2.0, 3.0} * scale;
  h.rolling_spring_torque_nm = Vec3{4.0, 5.0, -6.0} * scale;
  h.touching = 1;
  h.tangential_stage = 2;
  h.contact_radius_m = 7.0 * scale;
  h.turning_load_n = Vec3{-8.0, 9.0, 10.0} * scale;
  h.second_turning_load_n = Vec3{11.0, -12.0, 13.0} * scale;
  return h;
}

// Every field, bit for bit (112 bytes without padding: the assertion fails when a field is added).
void expect_same(const ContactHistory& a, const ContactHistory& b) {
  static_assert(sizeof(ContactHistory) == 112, "a field was added: compare it too");
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
}

TEST(PairHistories, WithTheColdPartEveryFieldIsKept) {
  PairHistories store;
  store.set_cold(true);
  store.resize(3);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_TRUE(store.empty_at(k));
  store.set(1, full_history(0.5));
  expect_same(store.get(1), full_history(0.5));
  EXPECT_FALSE(store.empty_at(1));
  EXPECT_TRUE(store.empty_at(0));
  EXPECT_TRUE(store.empty_at(2));
  // A history whose only state is a cold field is not empty.
  ContactHistory cold_only;
  cold_only.second_turning_load_n = Vec3{0.0, 0.0, 1e-9};
  store.set(2, cold_only);
  EXPECT_FALSE(store.empty_at(2));
  store.reset(1);
  EXPECT_TRUE(store.empty_at(1));
  expect_same(store.get(1), ContactHistory{});
}

TEST(PairHistories, WithoutTheColdPartTheHotFieldsAreKeptAndTheColdReadZero) {
  PairHistories store;
  store.resize(2);
  EXPECT_FALSE(store.has_cold());
  store.set(0, full_history(1.0));
  ContactHistory expected = full_history(1.0);
  expected.rolling_spring_torque_nm = Vec3{};
  expected.turning_load_n = Vec3{};
  expected.second_turning_load_n = Vec3{};
  expect_same(store.get(0), expected);
  // Each hot field alone makes a history non-empty.
  for (int field = 0; field < 3; ++field) {
    ContactHistory h;
    if (field == 0) h.tangential_spring_m = Vec3{0.0, 1e-9, 0.0};
    if (field == 1) h.touching = 1;
    if (field == 2) h.tangential_stage = 1;
    store.set(1, h);
    EXPECT_FALSE(store.empty_at(1)) << "field " << field;
    EXPECT_EQ(store.empty_at(1), history_is_empty(store.get(1)));
  }
}

TEST(PairHistories, ColdPartAddedLaterReadsZeroAndKeepsTheHotFields) {
  PairHistories store;
  store.resize(2);
  store.set(0, full_history(2.0));
  store.set_cold(true);
  ContactHistory expected = full_history(2.0);
  expected.rolling_spring_torque_nm = Vec3{};
  expected.turning_load_n = Vec3{};
  expected.second_turning_load_n = Vec3{};
  expect_same(store.get(0), expected);
  store.set(1, full_history(3.0));
  store.resize(4);  // grows both parts; the new entries are empty
  expect_same(store.get(1), full_history(3.0));
  EXPECT_TRUE(store.empty_at(3));

  // Copy between stores with and without the cold part.
  PairHistories hot_only;
  hot_only.resize(2);
  hot_only.set(0, full_history(4.0));
  store.copy(2, hot_only, 0);
  ContactHistory copied = full_history(4.0);
  copied.rolling_spring_torque_nm = Vec3{};
  copied.turning_load_n = Vec3{};
  copied.second_turning_load_n = Vec3{};
  expect_same(store.get(2), copied);
  PairHistories other;
  other.set_cold(true);
  other.resize(1);
  other.copy(0, store, 1);
  expect_same(other.get(0), full_history(3.0));
  hot_only.copy(1, store, 1);
  EXPECT_EQ(hot_only.get(1).tangential_spring_m, full_history(3.0).tangential_spring_m);

  store.reset_all();
  for (std::size_t k = 0; k < store.size(); ++k) EXPECT_TRUE(store.empty_at(k)) << k;
}

}  // namespace
}  // namespace auger::dem

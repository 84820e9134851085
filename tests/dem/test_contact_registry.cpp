// The contact-law registry (contact/registry.hpp): names round-trip to their laws, an unknown name is an
// InputError with a did-you-mean, and every enum value a model can hold has a row (so a card can select it).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "auger/core/error.hpp"
#include "auger/dem/contact/registry.hpp"

using namespace auger::dem;

namespace {

template <class Law>
void expect_round_trip(std::size_t values) {
  std::set<std::string> names;
  std::set<int> laws;
  for (const contact::LawEntry<Law>& entry : contact::law_table<Law>()) {
    EXPECT_TRUE(names.insert(std::string(entry.name)).second) << "duplicate name " << entry.name;
    EXPECT_TRUE(laws.insert(static_cast<int>(entry.law)).second) << "duplicate law " << entry.name;
    EXPECT_EQ(contact::law_from_name<Law>(entry.name, "test"), entry.law);
    EXPECT_EQ(contact::law_name(entry.law), entry.name);
    EXPECT_FALSE(entry.description.empty());
  }
  // Every enum value 0 .. values-1 has a row: no slot option that no card can select.
  for (std::size_t v = 0; v < values; ++v) EXPECT_EQ(laws.count(static_cast<int>(v)), 1u) << "value " << v;
}

}  // namespace

TEST(ContactRegistry, EveryLawHasOneRowAndItsNameRoundTrips) {
  expect_round_trip<NormalLaw>(2);
  expect_round_trip<TangentialLaw>(3);
  expect_round_trip<RollingLaw>(4);
  expect_round_trip<DampingLaw>(3);
  expect_round_trip<FrictionCap>(2);
  expect_round_trip<JkrBreakOff>(3);
}

TEST(ContactRegistry, DefaultsAreTheFirstRows) {
  const ContactModelChoice defaults;
  EXPECT_EQ(contact::law_table<NormalLaw>().front().law, defaults.normal);
  EXPECT_EQ(contact::law_table<TangentialLaw>().front().law, defaults.tangential);
  EXPECT_EQ(contact::law_table<RollingLaw>().front().law, defaults.rolling);
  EXPECT_EQ(contact::law_table<DampingLaw>().front().law, defaults.damping);
  EXPECT_EQ(contact::law_table<FrictionCap>().front().law, defaults.friction_cap);
  EXPECT_EQ(contact::law_table<JkrBreakOff>().front().law, defaults.break_off);
}

TEST(ContactRegistry, UnknownNameIsAnInputErrorWithASuggestion) {
  try {
    (void)contact::law_from_name<RollingLaw>("constant_torqe", "card: model.rolling");
    FAIL() << "no InputError";
  } catch (const auger::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("card: model.rolling"), std::string::npos) << message;
    EXPECT_NE(message.find("did you mean 'constant_torque'"), std::string::npos) << message;
    EXPECT_NE(message.find("epsd"), std::string::npos) << message;  // the choices are listed
  }
  EXPECT_THROW((void)contact::law_from_name<NormalLaw>("", "x"), auger::InputError);
  EXPECT_THROW((void)contact::law_from_name<NormalLaw>("Hertz", "x"), auger::InputError);  // names are exact
}

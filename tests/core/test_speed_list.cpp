// The command line's one grammar of screw speeds (speed_list.hpp): lists, inclusive ranges, both, and the errors.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/core/speed_list.hpp"

using auger::parse_speed_list_rpm;

namespace {

std::string error_of(const std::string& spec) {
  try {
    parse_speed_list_rpm(spec, "--rpm");
  } catch (const auger::InputError& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST(SpeedList, CommaList) {
  EXPECT_EQ(parse_speed_list_rpm("60,80,100"), (std::vector<double>{60, 80, 100}));
  EXPECT_EQ(parse_speed_list_rpm(" 60, 100 "), (std::vector<double>{60, 100}));
  EXPECT_EQ(parse_speed_list_rpm("100"), (std::vector<double>{100}));
  EXPECT_EQ(parse_speed_list_rpm("95.5"), (std::vector<double>{95.5}));
}

TEST(SpeedList, InclusiveRange) {
  EXPECT_EQ(parse_speed_list_rpm("60:140:20"), (std::vector<double>{60, 80, 100, 120, 140}));
  EXPECT_EQ(parse_speed_list_rpm("60:130:20"), (std::vector<double>{60, 80, 100, 120}));  // 130 is not on the grid
  EXPECT_EQ(parse_speed_list_rpm("100:100:5"), (std::vector<double>{100}));
  // 0.1 is not exact in binary: STOP is still reached (the 1e-9-step allowance), and not overshot.
  const auto v = parse_speed_list_rpm("0.1:0.3:0.1");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NEAR(v.back(), 0.3, 1e-12);
}

TEST(SpeedList, ListAndRangeTogetherKeepTheWrittenOrder) {
  EXPECT_EQ(parse_speed_list_rpm("40,60:100:20,30"), (std::vector<double>{40, 60, 80, 100, 30}));
}

TEST(SpeedList, ErrorsNameTheOptionAndTheFix) {
  for (const char* bad : {"", " , ", "60,x", "60:140", "60:140:20:5", "140:60:20", "60:140:0", "60:140:-20", "0,60",
                          "-60", "60:140:1e-6", "nan", "60;80"}) {
    const std::string m = error_of(bad);
    EXPECT_FALSE(m.empty()) << "'" << bad << "' was accepted";
    EXPECT_NE(m.find("--rpm"), std::string::npos) << m;
  }
  EXPECT_NE(error_of("60,x").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(error_of("140:60:20").find("STOP >= START"), std::string::npos);
  EXPECT_NE(error_of("60:140:1e-6").find("more than 10000 speeds"), std::string::npos);
  EXPECT_NE(error_of("0,60").find("not above 0"), std::string::npos);
  try {
    parse_speed_list_rpm("x", "--dem-rpm");
    FAIL() << "accepted 'x'";
  } catch (const auger::InputError& e) {
    EXPECT_EQ(e.where(), "--dem-rpm x");
  }
}

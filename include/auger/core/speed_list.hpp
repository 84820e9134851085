#pragma once
// The one grammar of screw speeds on the command line (--rpm, --dem-rpm): a comma-separated list whose items are
// speeds or inclusive ranges START:STOP:STEP, e.g. "60,80,100", "60:140:20", "40,60:140:20".
#include <string>
#include <string_view>
#include <vector>

namespace auger {

/// Most speeds one list may expand to (a typo such as 60:140:0.0001 is an error, not a million runs).
inline constexpr long kMaxSpeedListSize = 10000;

/// The speeds of `spec` in r/min, in the order written (a range ascends from START and includes STOP when STOP -
/// START is a whole number of steps, to 1e-9 steps). An InputError named after `option` when an item is not a
/// number, a range is not START:STOP:STEP with STEP > 0 and STOP >= START, a speed is not above 0, the list is
/// empty or expands to more than kMaxSpeedListSize speeds.
std::vector<double> parse_speed_list_rpm(std::string_view spec, std::string_view option = "--rpm");

}  // namespace auger

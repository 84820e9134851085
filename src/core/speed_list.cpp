// The command line's list of screw speeds (speed_list.hpp).
#include "auger/core/speed_list.hpp"

#include <cmath>

#include "auger/core/error.hpp"
#include "auger/core/text.hpp"

namespace auger {

namespace {

constexpr const char* kGrammar =
    "write speeds in r/min as 60,80,100 or START:STOP:STEP such as 60:140:20 (or both: 40,60:140:20)";

}  // namespace

std::vector<double> parse_speed_list_rpm(std::string_view spec, std::string_view option) {
  const std::string where = std::string(option) + " " + std::string(spec);
  auto number = [&](const std::string& text) {
    double v = 0;
    if (!parse_finite_double(text, v)) throw InputError(where, "'" + text + "' is not a number", kGrammar);
    return v;
  };
  std::vector<double> out;
  for (const auto& item : split(spec, ',')) {
    const auto parts = split(item, ':', false);
    if (parts.size() == 1) {
      out.push_back(number(parts[0]));
    } else if (parts.size() == 3) {
      const double start = number(parts[0]), stop = number(parts[1]), step = number(parts[2]);
      if (!(step > 0) || stop < start)
        throw InputError(where, "the range '" + item + "' needs STEP > 0 and STOP >= START", "e.g. 60:140:20");
      const double steps = std::floor((stop - start) / step + 1e-9);
      if (steps + 1 + static_cast<double>(out.size()) > static_cast<double>(kMaxSpeedListSize))
        throw InputError(where, "more than " + std::to_string(kMaxSpeedListSize) + " speeds", "use a larger STEP");
      for (long k = 0; k <= static_cast<long>(steps); ++k) out.push_back(start + static_cast<double>(k) * step);
    } else {
      throw InputError(where, "'" + item + "' is neither a speed nor a range START:STOP:STEP", kGrammar);
    }
    if (static_cast<long>(out.size()) > kMaxSpeedListSize)
      throw InputError(where, "more than " + std::to_string(kMaxSpeedListSize) + " speeds", "give fewer speeds");
  }
  if (out.empty()) throw InputError(where, "no speed given", kGrammar);
  for (double v : out)
    if (!(v > 0))
      throw InputError(where, "speed " + format_value(v) + " r/min is not above 0", "give speeds above 0 r/min");
  return out;
}

}  // namespace auger

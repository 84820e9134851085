#pragma once
// Small text helpers shared by the card, CSV and command-line readers.
#include <string>
#include <string_view>
#include <vector>

namespace auger {

/// Splits at `separator`. With `trim_and_drop_empty` (for lists such as "A, B,C") each piece is trimmed of blanks
/// and empty pieces are dropped; without it every piece is kept as written (for fields such as "NAME:LOW:HIGH").
std::vector<std::string> split(std::string_view text, char separator, bool trim_and_drop_empty = true);

/// Parses a whole string as a finite double; false when it is not a number, has trailing text or is NaN/inf.
bool parse_finite_double(std::string_view text, double& value);

/// `value` with `significant` significant digits (default stream notation), for reports.
std::string format_significant(double value, int significant = 3);
/// A p-value for reports: "< 0.0001" below 1e-4, else two significant digits.
std::string format_p_value(double p);

}  // namespace auger

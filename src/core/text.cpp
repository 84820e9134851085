#include "auger/core/text.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

namespace auger {

std::vector<std::string> split(std::string_view text, char separator, bool trim_and_drop_empty) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    std::string_view piece = text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    if (trim_and_drop_empty) {
      const auto b = piece.find_first_not_of(" \t");
      const auto e = piece.find_last_not_of(" \t");
      piece = b == std::string_view::npos ? std::string_view{} : piece.substr(b, e - b + 1);
      if (!piece.empty()) out.emplace_back(piece);
    } else {
      out.emplace_back(piece);
    }
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return out;
}

bool parse_finite_double(std::string_view text, double& value) {
  const char* b = text.data();
  const char* e = text.data() + text.size();
  if (b != e && *b == '+') ++b;
  double v = 0;
  const auto res = std::from_chars(b, e, v);
  if (text.empty() || res.ec != std::errc() || res.ptr != e || !std::isfinite(v)) return false;
  value = v;
  return true;
}

std::string format_significant(double value, int significant) {
  std::ostringstream s;
  s.precision(significant);
  s << value;
  return s.str();
}

std::string format_p_value(double p) { return p < 1e-4 ? "< 0.0001" : format_significant(p, 2); }

}  // namespace auger

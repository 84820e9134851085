#pragma once
// Verdict rates of the discrepancy analysis over seeds of the independent generators
// (discrepancy_independent_effects.hpp): for each case the count of each verdict and of right answers (found: explained
// as the hidden mechanism or ambiguous including it; not_confident: unexplained or ambiguous; none: none). Seeds are
// case_index x 1'000'000 + base + i.
#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "auger/calib/discrepancy.hpp"
#include "discrepancy_independent_effects.hpp"

namespace auger::test::independent {

struct CaseTally {
  Case c;
  int seeds = 0, right = 0;
  std::map<std::string, int> verdicts;  ///< "none", "explained:<family>[/<shaped member>]", "ambiguous", "unexplained"
  std::vector<std::uint64_t> wrong_seeds;
};

inline bool is_right(const Case& c, const calib::DiscrepancyReport& r) {
  switch (c.expect) {
    case Expect::found: {
      if (r.verdict == calib::Verdict::explained) return r.selected == c.mechanism;
      if (r.verdict != calib::Verdict::ambiguous) return false;
      for (const auto& n : r.ambiguous_with)
        if (n == c.mechanism) return true;
      return false;
    }
    case Expect::not_confident:
      return r.verdict == calib::Verdict::unexplained || r.verdict == calib::Verdict::ambiguous;
    case Expect::none:
      return r.verdict == calib::Verdict::none;
  }
  return false;
}

inline std::string verdict_key(const calib::DiscrepancyReport& r) {
  if (r.verdict != calib::Verdict::explained) return calib::to_string(r.verdict);
  return "explained:" + r.selected + (r.selected_member == r.selected ? "" : "/" + r.selected_member);
}

inline CaseTally scan_case(std::size_t case_index, int seeds, std::uint64_t base, std::ostream* log = nullptr,
                           bool log_parameters = false) {
  CaseTally t;
  t.c = verdict_cases().at(case_index);
  for (int i = 0; i < seeds; ++i) {
    const std::uint64_t seed =
        static_cast<std::uint64_t>(case_index) * 1'000'000u + base + static_cast<std::uint64_t>(i);
    const auto r = calib::analyse_discrepancy(generated_data(t.c.name, seed));
    ++t.seeds;
    ++t.verdicts[verdict_key(r)];
    if (is_right(t.c, r)) {
      ++t.right;
    } else {
      t.wrong_seeds.push_back(seed);
      if (log) {
        *log << t.c.name << " seed " << seed << ": " << verdict_key(r) << " | baseline fails "
             << r.baseline.checks.failed_text();
        for (const auto& c : r.candidates)
          if (c.applicable && c.name != "none")
            *log << " | " << c.name << (c.passes_threshold ? " thr" : "") << (c.unidentified.empty() ? "" : " unid")
                 << (c.checks.all_pass ? "" : " fails " + c.checks.failed_text()) << " dAICc " << c.delta_aicc
                 << (c.superseded ? " superseded" : "");
        if (log_parameters)
          for (const auto& c : r.candidates)
            if (c.applicable && c.family != c.name)
              for (const auto& p : c.parameters)
                *log << " | " << c.name << "." << p.name << " " << p.estimate << " [" << p.ci_low << ", " << p.ci_high << "]";
        *log << "\n";
      }
    }
  }
  return t;
}

inline std::ostream& operator<<(std::ostream& o, const CaseTally& t) {
  o << t.c.name << ": right " << t.right << "/" << t.seeds << " (";
  bool first = true;
  for (const auto& [k, v] : t.verdicts) {
    o << (first ? "" : ", ") << k << " " << v;
    first = false;
  }
  return o << ")";
}

}  // namespace auger::test::independent

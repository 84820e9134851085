#include "auger/stats/design.hpp"

#include <algorithm>
#include <cctype>
#include <iterator>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "auger/core/error.hpp"
#include "auger/core/math.hpp"

namespace auger::stats {

namespace {

std::string join_names(const std::vector<Factor>& factors) {
  std::string s;
  for (const auto& f : factors) s += (s.empty() ? "" : ", ") + f.name;
  return s;
}

Design make_design(DesignKind kind, const std::vector<Factor>& factors, const Eigen::MatrixXd& coded) {
  Design d;
  d.kind = kind;
  d.factors = factors;
  d.is_dummy.assign(factors.size(), false);
  d.coded = coded;
  d.standard_order.resize(static_cast<std::size_t>(coded.rows()));
  d.run_order.resize(static_cast<std::size_t>(coded.rows()));
  for (Eigen::Index r = 0; r < coded.rows(); ++r) {
    d.standard_order[static_cast<std::size_t>(r)] = static_cast<int>(r + 1);
    d.run_order[static_cast<std::size_t>(r)] = static_cast<int>(r + 1);
  }
  return d;
}

void append_centre_runs(Design& d, int n_centre, const std::string& where) {
  if (n_centre < 0)
    throw InputError(where, "number of centre points is " + std::to_string(n_centre), "give 0 or more centre points");
  const Eigen::Index old_rows = d.coded.rows();
  d.coded.conservativeResize(old_rows + n_centre, Eigen::NoChange);
  for (Eigen::Index r = old_rows; r < d.coded.rows(); ++r) {
    d.coded.row(r).setZero();
    d.standard_order.push_back(static_cast<int>(r + 1));
    d.run_order.push_back(static_cast<int>(r + 1));
  }
}

/// 2^m two-level rows in standard (Yates) order: column 0 alternates fastest.
Eigen::MatrixXd two_level_full(int m) {
  const Eigen::Index n = Eigen::Index{1} << m;
  Eigen::MatrixXd x(n, m);
  for (Eigen::Index r = 0; r < n; ++r)
    for (int c = 0; c < m; ++c) x(r, c) = ((r >> c) & 1) ? 1.0 : -1.0;
  return x;
}

int letter_index(char letter) {
  // A..H → 0..7, J..Z → 8.. (I is skipped so it is never confused with the identity).
  if (letter < 'A' || letter > 'Z' || letter == 'I') return -1;
  return letter < 'I' ? letter - 'A' : letter - 'A' - 1;
}

struct Word {
  int sign = 1;
  std::set<int> letters;
};

std::string word_text(const Word& w) {
  std::string s = w.sign < 0 ? "-" : "";
  for (int i : w.letters) s += factor_letter(i);
  return s;
}

}  // namespace

bool Design::is_centre_run(Eigen::Index r) const { return (coded.row(r).array() == 0.0).all(); }

Eigen::Index Design::n_centre_runs() const {
  Eigen::Index n = 0;
  for (Eigen::Index r = 0; r < coded.rows(); ++r) n += is_centre_run(r) ? 1 : 0;
  return n;
}

Eigen::Index Design::column_index(const std::string& name) const {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < factors.size(); ++i) {
    if (factors[i].name == name) return static_cast<Eigen::Index>(i);
    names.push_back(factors[i].name);
  }
  const std::string guess = closest_match(name, names);
  throw InputError("design", "no factor named '" + name + "' (factors: " + join_names(factors) + ")",
                   guess.empty() ? "use one of the listed names" : "did you mean '" + guess + "'?");
}

Eigen::MatrixXd Design::actual() const {
  Eigen::MatrixXd a = coded;
  for (Eigen::Index c = 0; c < coded.cols(); ++c) {
    const auto& f = factors[static_cast<std::size_t>(c)];
    if (!is_dummy.empty() && is_dummy[static_cast<std::size_t>(c)]) continue;
    for (Eigen::Index r = 0; r < coded.rows(); ++r) a(r, c) = f.to_actual(coded(r, c));
  }
  return a;
}

void validate_factors(const std::vector<Factor>& factors, const std::string& where) {
  if (factors.empty()) throw InputError(where, "no factors given", "give at least one factor");
  std::map<std::string, std::size_t> seen;
  for (std::size_t i = 0; i < factors.size(); ++i) {
    const auto& f = factors[i];
    const std::string at = where + ": factor " + std::to_string(i + 1) + " '" + f.name + "'";
    if (f.name.empty()) throw InputError(at, "the factor has no name", "give every factor a unique name");
    if (auto it = seen.find(f.name); it != seen.end())
      throw InputError(at, "duplicate factor name (also factor " + std::to_string(it->second + 1) + ")",
                       "rename one of the two factors");
    seen[f.name] = i;
    if (!std::isfinite(f.low) || !std::isfinite(f.high))
      throw InputError(at, "levels must be finite, got low = " + format_value(f.low) +
                               ", high = " + format_value(f.high), "give numeric low and high levels");
    if (!(f.low < f.high))
      throw InputError(at, "low level " + format_value(f.low) + " is not below high level " + format_value(f.high),
                       "swap or correct the levels (low < high)");
  }
}

char factor_letter(int index) {
  if (index < 0 || index > 24) throw InputError("factor letters", "index " + std::to_string(index) + " out of A..Z");
  return static_cast<char>(index < 8 ? 'A' + index : 'A' + index + 1);
}

// ------------------------------------------------------------------------------------------------- Plackett–Burman
std::vector<int> plackett_burman_generator(int n_runs) {
  // First rows from Plackett & Burman (1946), as tabulated e.g. in Montgomery, 8th ed., Table 8.23.
  std::string g;
  switch (n_runs) {
    case 12: g = "++-+++---+-"; break;
    case 20: g = "++--++++-+-+----++-"; break;
    case 24: g = "+++++-+-++--++--+-+----"; break;
    default:
      throw InputError("Plackett-Burman design", "n_runs = " + std::to_string(n_runs) + " is not supported",
                       "use 12, 20 or 24 runs");
  }
  std::vector<int> row;
  for (char c : g) row.push_back(c == '+' ? 1 : -1);
  return row;
}

Eigen::MatrixXd plackett_burman_matrix(int n_runs) {
  const auto g = plackett_burman_generator(n_runs);
  const int m = n_runs - 1;
  Eigen::MatrixXd x(n_runs, m);
  for (int s = 0; s < m; ++s)
    for (int j = 0; j < m; ++j) x(s, j) = g[static_cast<std::size_t>(((j - s) % m + m) % m)];
  x.row(m).setConstant(-1.0);
  return x;
}

Design plackett_burman(const std::vector<Factor>& factors, int n_runs, int n_centre, bool foldover_runs,
                       const std::string& dummy_prefix) {
  validate_factors(factors, "Plackett-Burman design");
  const Eigen::MatrixXd base = plackett_burman_matrix(n_runs);
  const auto k = static_cast<Eigen::Index>(factors.size());
  if (k > base.cols())
    throw InputError("Plackett-Burman design",
                     std::to_string(k) + " factors do not fit in " + std::to_string(n_runs) + " runs (at most " +
                         std::to_string(base.cols()) + ")",
                     "use a larger Plackett-Burman design (20 or 24 runs)");
  std::vector<Factor> columns = factors;
  for (Eigen::Index c = k; c < base.cols(); ++c)
    columns.push_back(Factor{dummy_prefix + std::to_string(c - k + 1), -1.0, 1.0, "-"});
  validate_factors(columns, "Plackett-Burman design (with dummy columns)");
  Design d = make_design(DesignKind::plackett_burman, columns, base);
  for (Eigen::Index c = k; c < base.cols(); ++c) d.is_dummy[static_cast<std::size_t>(c)] = true;
  if (foldover_runs) d = foldover(d);
  append_centre_runs(d, n_centre, "Plackett-Burman design");
  return d;
}

PlackettBurmanCheck check_plackett_burman(const Eigen::MatrixXd& coded) {
  PlackettBurmanCheck out;
  const Eigen::Index m = coded.cols();
  const int n_runs = static_cast<int>(m + 1);
  const Eigen::MatrixXd reference = plackett_burman_matrix(n_runs);  // throws for unsupported sizes
  std::vector<int> used(static_cast<std::size_t>(n_runs), 0);
  out.matches = true;
  Eigen::Index checked = 0;
  for (Eigen::Index r = 0; r < coded.rows(); ++r) {
    if ((coded.row(r).array() == 0.0).all()) continue;
    ++checked;
    Eigen::Index best = 0, best_diff = m + 1;
    for (Eigen::Index s = 0; s < reference.rows(); ++s) {
      const Eigen::Index diff = (coded.row(r).array() != reference.row(s).array()).count();
      if (diff < best_diff) best_diff = diff, best = s;
    }
    out.shift_of_row.push_back(best == m ? -1 : static_cast<int>(best));
    ++used[static_cast<std::size_t>(best)];
    for (Eigen::Index c = 0; c < m; ++c)
      if (coded(r, c) != reference(best, c)) out.deviations.push_back({r, c, coded(r, c), reference(best, c)});
    if (best_diff != 0) out.matches = false;
  }
  if (checked != n_runs) out.matches = false;
  for (int u : used)
    if (u != 1) out.matches = false;
  return out;
}

OrthogonalityReport check_orthogonality(const Eigen::MatrixXd& coded) {
  OrthogonalityReport rep;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index r = 0; r < coded.rows(); ++r)
    if (!(coded.row(r).array() == 0.0).all()) rows.push_back(r);
  Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), coded.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) x.row(static_cast<Eigen::Index>(i)) = coded.row(rows[i]);
  rep.cross_products = x.transpose() * x;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    rep.column_sums.push_back(x.col(c).sum());
    if (std::abs(rep.column_sums.back()) > 1e-9) rep.balanced = false;
    for (Eigen::Index c2 = 0; c2 < c; ++c2)
      if (std::abs(rep.cross_products(c, c2)) > 1e-9) rep.orthogonal = false;
  }
  return rep;
}

// ------------------------------------------------------------------------------------------------ two-level factorials
Design full_factorial(const std::vector<Factor>& factors, int n_centre) {
  validate_factors(factors, "full factorial design");
  if (factors.size() > 20)
    throw InputError("full factorial design", std::to_string(factors.size()) + " factors give too many runs",
                     "use a fractional factorial or Plackett-Burman design");
  Design d = make_design(DesignKind::full_factorial, factors, two_level_full(static_cast<int>(factors.size())));
  append_centre_runs(d, n_centre, "full factorial design");
  return d;
}

std::vector<std::string> standard_generators(int k, int p) {
  // Montgomery, Design and Analysis of Experiments, 8th ed., Table 8.14 (selected 2^(k-p) designs).
  static const std::map<std::pair<int, int>, std::vector<std::string>> table = {
      {{3, 1}, {"C=AB"}},
      {{4, 1}, {"D=ABC"}},
      {{5, 1}, {"E=ABCD"}},
      {{5, 2}, {"D=AB", "E=AC"}},
      {{6, 1}, {"F=ABCDE"}},
      {{6, 2}, {"E=ABC", "F=BCD"}},
      {{6, 3}, {"D=AB", "E=AC", "F=BC"}},
      {{7, 1}, {"G=ABCDEF"}},
      {{7, 2}, {"F=ABCD", "G=ABDE"}},
      {{7, 3}, {"E=ABC", "F=BCD", "G=ACD"}},
      {{7, 4}, {"D=AB", "E=AC", "F=BC", "G=ABC"}},
      {{8, 1}, {"H=ABCDEFG"}},
      {{8, 2}, {"G=ABCD", "H=ABEF"}},
      {{8, 3}, {"F=ABC", "G=ABD", "H=BCDE"}},
      {{8, 4}, {"E=BCD", "F=ACD", "G=ABC", "H=ABD"}},
  };
  const auto it = table.find({k, p});
  if (it == table.end())
    throw InputError("fractional factorial design",
                     "no standard generators tabulated for 2^(" + std::to_string(k) + "-" + std::to_string(p) + ")",
                     "give the generators explicitly, e.g. {\"D=ABC\"}");
  return it->second;
}

Design fractional_factorial(const std::vector<Factor>& factors, int p, std::vector<std::string> generators,
                            int n_centre) {
  const std::string where = "fractional factorial design";
  validate_factors(factors, where);
  const int k = static_cast<int>(factors.size());
  if (p < 1 || p >= k)
    throw InputError(where, "p = " + std::to_string(p) + " for k = " + std::to_string(k) + " factors",
                     "choose 1 <= p < k (p = 0 is a full factorial)");
  if (generators.empty()) generators = standard_generators(k, p);
  if (static_cast<int>(generators.size()) != p)
    throw InputError(where, std::to_string(generators.size()) + " generators for p = " + std::to_string(p),
                     "give exactly p generators");
  const int base = k - p;
  Design d = make_design(DesignKind::fractional_factorial, factors, Eigen::MatrixXd::Zero(Eigen::Index{1} << base, k));
  d.coded.leftCols(base) = two_level_full(base);
  std::vector<Word> words;
  for (int g = 0; g < p; ++g) {
    std::string text;
    for (char ch : generators[static_cast<std::size_t>(g)])
      if (ch != ' ') text += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    const std::string at = where + ": generator '" + generators[static_cast<std::size_t>(g)] + "'";
    const auto eq = text.find('=');
    if (eq != 1 || text.size() < 3) throw InputError(at, "cannot parse the generator", "write it as e.g. D=ABC or D=-ABC");
    const int target = letter_index(text[0]);
    if (target != base + g)
      throw InputError(at, "defines factor " + std::string(1, text[0]) + ", expected " + factor_letter(base + g),
                       "list the generators in factor order for the last p factors");
    std::size_t pos = 2;
    int sign = 1;
    if (text[pos] == '-' || text[pos] == '+') sign = text[pos++] == '-' ? -1 : 1;
    Word w;
    w.sign = sign;
    w.letters.insert(target);
    Eigen::VectorXd column = Eigen::VectorXd::Constant(d.coded.rows(), sign);
    if (pos >= text.size()) throw InputError(at, "empty generator word", "write it as e.g. D=ABC");
    for (; pos < text.size(); ++pos) {
      const int li = letter_index(text[pos]);
      if (li < 0 || li >= base)
        throw InputError(at, std::string("letter '") + text[pos] + "' is not a base factor (A.." +
                                 factor_letter(base - 1) + ")", "build generators from the first k-p factors only");
      if (!w.letters.insert(li).second) throw InputError(at, "letter repeated", "use each letter at most once");
      column = column.cwiseProduct(d.coded.col(li));
    }
    d.coded.col(base + g) = column;
    words.push_back(w);
  }
  // Defining relation: every product of a non-empty subset of generator words.
  d.resolution = 1000;
  for (unsigned mask = 1; mask < (1u << p); ++mask) {
    Word prod;
    for (int g = 0; g < p; ++g) {
      if (!(mask & (1u << g))) continue;
      prod.sign *= words[static_cast<std::size_t>(g)].sign;
      std::set<int> sym;
      std::set_symmetric_difference(prod.letters.begin(), prod.letters.end(),
                                    words[static_cast<std::size_t>(g)].letters.begin(),
                                    words[static_cast<std::size_t>(g)].letters.end(),
                                    std::inserter(sym, sym.begin()));
      prod.letters = sym;
    }
    d.defining_relation.push_back(word_text(prod));
    d.resolution = std::min(d.resolution, static_cast<int>(prod.letters.size()));
  }
  append_centre_runs(d, n_centre, where);
  return d;
}

// ------------------------------------------------------------------------------------------------- Box–Behnken
Design box_behnken(const std::vector<Factor>& factors, int n_centre) {
  const std::string where = "Box-Behnken design";
  validate_factors(factors, where);
  const int k = static_cast<int>(factors.size());
  std::vector<std::vector<int>> blocks;
  if (k >= 3 && k <= 5) {
    for (int i = 0; i < k; ++i)
      for (int j = i + 1; j < k; ++j) blocks.push_back({i, j});
  } else if (k == 6) {
    // Box & Behnken (1960), six factors: 6 blocks of 3 factors, partially balanced (each factor in exactly 3 blocks;
    // the pattern ±1 ±1 0 ±1 0 0 cycled). Note: R package rsm 2.x lists block (1,5,6) for (2,5,6), which would put
    // factor 1 in 4 blocks and factor 2 in 2; the equal-replication version is the published one.
    blocks = {{0, 1, 3}, {1, 2, 4}, {2, 3, 5}, {0, 3, 4}, {1, 4, 5}, {0, 2, 5}};
  } else if (k == 7) {
    // Box & Behnken (1960), seven factors: balanced incomplete block design, 7 blocks of 3 (every pair once).
    blocks = {{3, 4, 5}, {0, 5, 6}, {1, 4, 6}, {0, 1, 3}, {2, 3, 6}, {0, 2, 4}, {1, 2, 5}};
  } else {
    throw InputError(where, std::to_string(k) + " factors", "Box-Behnken designs are provided for 3 to 7 factors");
  }
  Eigen::Index n = 0;
  for (const auto& b : blocks) n += Eigen::Index{1} << b.size();
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, k);
  Eigen::Index r = 0;
  for (const auto& b : blocks) {
    const Eigen::MatrixXd sub = two_level_full(static_cast<int>(b.size()));
    for (Eigen::Index s = 0; s < sub.rows(); ++s, ++r)
      for (std::size_t c = 0; c < b.size(); ++c) x(r, b[c]) = sub(s, static_cast<Eigen::Index>(c));
  }
  Design d = make_design(DesignKind::box_behnken, factors, x);
  append_centre_runs(d, n_centre, where);
  return d;
}

// ---------------------------------------------------------------------------------------------- central composite
Design central_composite(const std::vector<Factor>& factors, CcdAlpha alpha_kind, int n_centre) {
  const std::string where = "central composite design";
  validate_factors(factors, where);
  const int k = static_cast<int>(factors.size());
  if (k < 2 || k > 10) throw InputError(where, std::to_string(k) + " factors", "use 2 to 10 factors");
  const Eigen::MatrixXd cube = two_level_full(k);
  // Rotatability: α = F^{1/4} with F the number of factorial points (Box & Hunter 1957; Montgomery §11.4.2).
  const double alpha = alpha_kind == CcdAlpha::face_centred ? 1.0 : std::pow(static_cast<double>(cube.rows()), 0.25);
  const Eigen::Index kk = k;
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(cube.rows() + 2 * kk, kk);
  x.topRows(cube.rows()) = cube;
  for (Eigen::Index i = 0; i < kk; ++i) {
    x(cube.rows() + 2 * i, i) = -alpha;
    x(cube.rows() + 2 * i + 1, i) = alpha;
  }
  Design d = make_design(DesignKind::central_composite, factors, x);
  d.axial_distance = alpha;
  append_centre_runs(d, n_centre, where);
  return d;
}

// --------------------------------------------------------------------------------------------- foldover, order
Design foldover(const Design& design) {
  Design d = design;
  int next = 0;
  for (int s : d.standard_order) next = std::max(next, s);
  std::vector<Eigen::Index> rows;
  for (Eigen::Index r = 0; r < design.n_runs(); ++r)
    if (!design.is_centre_run(r)) rows.push_back(r);
  const Eigen::Index old_rows = d.coded.rows();
  d.coded.conservativeResize(old_rows + static_cast<Eigen::Index>(rows.size()), Eigen::NoChange);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    d.coded.row(old_rows + static_cast<Eigen::Index>(i)) = -design.coded.row(rows[i]);
    d.standard_order.push_back(++next);
    d.run_order.push_back(static_cast<int>(old_rows + static_cast<Eigen::Index>(i) + 1));
  }
  return d;
}

Design randomise_run_order(const Design& design, std::uint64_t seed) {
  const auto n = static_cast<std::size_t>(design.n_runs());
  std::vector<std::size_t> perm(n);
  for (std::size_t i = 0; i < n; ++i) perm[i] = i;
  std::mt19937_64 engine(seed);
  for (std::size_t i = n; i-- > 1;) {
    const auto j = static_cast<std::size_t>(engine() % static_cast<std::uint64_t>(i + 1));
    std::swap(perm[i], perm[j]);
  }
  Design d = design;
  for (std::size_t i = 0; i < n; ++i) {
    d.coded.row(static_cast<Eigen::Index>(i)) = design.coded.row(static_cast<Eigen::Index>(perm[i]));
    d.standard_order[i] = design.standard_order[perm[i]];
    d.run_order[i] = static_cast<int>(i + 1);
  }
  return d;
}

Design custom_design(const std::vector<Factor>& factors, const std::vector<std::vector<double>>& coded_rows,
                     const std::vector<bool>& is_dummy, const std::string& where) {
  validate_factors(factors, where);
  if (coded_rows.empty()) throw InputError(where, "the design has no runs", "give at least one run");
  if (!is_dummy.empty() && is_dummy.size() != factors.size())
    throw InputError(where, "dummy flags for " + std::to_string(is_dummy.size()) + " columns, but " +
                                std::to_string(factors.size()) + " factors", "give one flag per factor");
  Eigen::MatrixXd x(static_cast<Eigen::Index>(coded_rows.size()), static_cast<Eigen::Index>(factors.size()));
  for (std::size_t r = 0; r < coded_rows.size(); ++r) {
    const auto& row = coded_rows[r];
    if (row.size() != factors.size())
      throw InputError(where + ": row " + std::to_string(r + 1),
                       "has " + std::to_string(row.size()) + " values, expected " + std::to_string(factors.size()) +
                           " (one per factor: " + join_names(factors) + ")",
                       "make every row the same length as the factor list");
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (!std::isfinite(row[c]))
        throw InputError(where + ": row " + std::to_string(r + 1) + ", column '" + factors[c].name + "'",
                         "value is " + format_value(row[c]), "give a finite coded level");
      x(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row[c];
    }
  }
  Design d = make_design(DesignKind::custom, factors, x);
  if (!is_dummy.empty()) d.is_dummy = is_dummy;
  return d;
}

}  // namespace auger::stats

// Validation of the screening and steepest-ascent code against the reference study (wheat-flour screw conveyor,
// "Calibration of Discrete Element Simulation Parameters for Powder Screw Conveying", Tables 2-5; the text is in
// the shared reference material beside the repository (../shared/seeds/000_be65edce305e772e.txt), the transcriptions in
// plackett_burman.csv / steepest_ascent.csv, see README.md). Every discrepancy asserted here is listed in
// docs/errata-screening.md.
//
// Tolerances: a printed value with d decimals is "consistent" when |recomputed − printed| <= 0.5·10^−d (its rounding);
// a discrepancy is asserted as |recomputed − printed| > 0.5·10^−d.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "auger/stats/design.hpp"
#include "auger/stats/screening.hpp"
#include "auger/stats/steepest_path.hpp"

using namespace auger::stats;

namespace {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  Eigen::Index col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<Eigen::Index>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Table read_csv(const std::string& file) {
  std::ifstream in(std::string(AUGER_SOURCE_DIR) + "/models/studies/wheat_flour_reference/" + file);
  EXPECT_TRUE(in.good()) << file;
  Table t;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (first) {
      t.header = cells;
      first = false;
      continue;
    }
    std::vector<double> row;
    for (const auto& c : cells) row.push_back(std::stod(c));
    EXPECT_EQ(row.size(), t.header.size()) << file << ": " << line;
    t.rows.push_back(row);
  }
  return t;
}

const std::vector<std::string> kColumns{"A", "B", "C", "D", "E", "F", "G", "V1", "V2", "V3", "V4"};
const std::vector<bool> kDummy{false, false, false, false, false, false, false, true, true, true, true};

struct Printed {  // Table 4 as printed
  double effect, ss, contribution;
  int rank;
};
const std::map<std::string, Printed> kTable4{
    {"A", {0.064, 0.012, 7.896, 4}},   {"B", {-0.100, 0.031, 19.454, 3}}, {"C", {0.013, 0.001, 0.307, 7}},
    {"D", {0.032, 0.003, 1.975, 6}},   {"E", {-0.146, 0.036, 40.874, 1}}, {"F", {0.043, 0.006, 3.637, 5}},
    {"G", {-0.111, 0.037, 23.833, 2}}};

struct Pb {
  Eigen::MatrixXd coded;
  Eigen::VectorXd y;
};

Pb load_table3() {
  const Table t = read_csv("plackett_burman.csv");
  Pb pb;
  pb.coded.resize(static_cast<Eigen::Index>(t.rows.size()), 11);
  pb.y.resize(static_cast<Eigen::Index>(t.rows.size()));
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    for (Eigen::Index c = 0; c < 11; ++c)
      pb.coded(static_cast<Eigen::Index>(r), c) = t.rows[r][static_cast<std::size_t>(t.col(kColumns[static_cast<std::size_t>(c)]))];
    pb.y(static_cast<Eigen::Index>(r)) = t.rows[r][static_cast<std::size_t>(t.col("mass_flow_kg_s"))];
  }
  return pb;
}

// The corrected design: run 4, column V4 is +1 (see SignTypoInTable3).
Pb corrected_table3() {
  Pb pb = load_table3();
  pb.coded(3, 10) = 1.0;
  return pb;
}

bool consistent(double recomputed, double printed, int decimals) {
  return std::abs(recomputed - printed) <= 0.5 * std::pow(10.0, -decimals) + 1e-12;
}

}  // namespace

TEST(ReferenceStudyScreening, Table3Transcription) {
  const Pb pb = load_table3();
  ASSERT_EQ(pb.coded.rows(), 13);
  Eigen::Index centres = 0;
  for (Eigen::Index r = 0; r < 13; ++r) centres += (pb.coded.row(r).array() == 0.0).all() ? 1 : 0;
  EXPECT_EQ(centres, 1);
  EXPECT_TRUE((pb.coded.row(7).array() == 0.0).all());  // run 8 is the centre point
  EXPECT_DOUBLE_EQ(pb.y(7), 1.0242);
}

// The printed design has exactly one cell that breaks the cyclic Plackett-Burman construction from the standard
// 12-run generator (Plackett & Burman 1946): run 4, column V4 is printed -1 where the generator gives +1. It is
// also the only unbalanced column (5 runs at +1, 7 at -1) and the only column not orthogonal to the others.
TEST(ReferenceStudyScreening, SignTypoInTable3) {
  const Pb pb = load_table3();
  const auto chk = check_plackett_burman(pb.coded);
  EXPECT_FALSE(chk.matches);
  ASSERT_EQ(chk.deviations.size(), 1u);
  EXPECT_EQ(chk.deviations[0].row, 3);     // run 4 (0-based row 3; the centre run is row 7)
  EXPECT_EQ(chk.deviations[0].column, 10);  // V4
  EXPECT_EQ(chk.deviations[0].found, -1.0);
  EXPECT_EQ(chk.deviations[0].expected, 1.0);
  const auto orth = check_orthogonality(pb.coded);
  for (Eigen::Index c = 0; c < 11; ++c) EXPECT_EQ(orth.column_sums[static_cast<std::size_t>(c)], c == 10 ? -2.0 : 0.0);
  for (Eigen::Index a = 0; a < 11; ++a)
    for (Eigen::Index b = 0; b < 11; ++b)
      if (a != b) {
        EXPECT_EQ(std::abs(orth.cross_products(a, b)), (a == 10 || b == 10) ? 2.0 : 0.0) << a << "," << b;
      }
  // Corrected: every run is a distinct cyclic shift of the generator (run 7 is the generator itself) + the -1 row.
  const auto fixed = check_plackett_burman(corrected_table3().coded);
  EXPECT_TRUE(fixed.matches);
  EXPECT_EQ(fixed.shift_of_row[6], 0);
  const auto orth_fixed = check_orthogonality(corrected_table3().coded);
  EXPECT_TRUE(orth_fixed.balanced && orth_fixed.orthogonal);
}

// Table 4 recomputed from Table 3 as printed. The A-G columns are untouched by the V4 typo, so their effects, SS and
// contributions are the same for the printed and the corrected design.
TEST(ReferenceStudyScreening, Table4EffectsContributionsAndRanks) {
  for (const Pb& pb : {load_table3(), corrected_table3()}) {
    const auto res = analyse_screening(kColumns, kDummy, pb.coded, pb.y);
    EXPECT_EQ(res.n_factorial, 12);
    EXPECT_EQ(res.n_centre, 1);
    for (const auto& [name, printed] : kTable4) {
      const auto& t = res.term(name);
      EXPECT_TRUE(consistent(t.effect, printed.effect, 3)) << name << ": effect " << t.effect;
      EXPECT_EQ(t.rank, printed.rank) << name;
      if (name != "F" && name != "G") {
        EXPECT_TRUE(consistent(t.contribution_percent, printed.contribution, 3)) << name;
      }
    }
    // Contributions of F and G miss the half-unit rounding tolerance by a hair, in opposite directions:
    // F = 3.637554 (printed 3.637, correct rounding 3.638), G = 23.8324995 (printed 23.833, correct 23.832).
    // Both agree to one unit of the last printed digit: last-digit rounding slips, not data errors.
    for (const char* name : {"F", "G"}) {
      const double pct = res.term(name).contribution_percent;
      EXPECT_FALSE(consistent(pct, kTable4.at(name).contribution, 3)) << name << " " << pct;
      EXPECT_NEAR(pct, kTable4.at(name).contribution, 1e-3) << name << " " << pct;
    }
    // Contribution uses the corrected total SS of all 13 runs (centre included); with the 12 factorial runs only,
    // E would be 40.90 %, not the printed 40.874 %.
    EXPECT_FALSE(consistent(100.0 * res.term("E").sum_of_squares / res.factorial_total_ss, 40.874, 3));
  }
}

// Sums of squares: SS = N·effect²/4 with N = 12 reproduces the printed A, D, F, G; the printed B, C and E do not
// follow from the data (as printed or corrected). The printed contributions are consistent with the recomputed SS,
// so the SS column itself carries the errors.
TEST(ReferenceStudyScreening, Table4SumsOfSquares) {
  const Pb pb = load_table3();
  const auto res = analyse_screening(kColumns, kDummy, pb.coded, pb.y);
  for (const char* name : {"A", "D", "F", "G"})
    EXPECT_TRUE(consistent(res.term(name).sum_of_squares, kTable4.at(name).ss, 3)) << name;
  // Documented discrepancies (docs/errata-screening.md):
  EXPECT_NEAR(res.term("B").sum_of_squares, 0.03029, 0.5e-5);  // printed 0.031
  EXPECT_FALSE(consistent(res.term("B").sum_of_squares, 0.031, 3));
  EXPECT_NEAR(res.term("C").sum_of_squares, 0.000478, 0.5e-6);  // printed 0.001
  EXPECT_FALSE(consistent(res.term("C").sum_of_squares, 0.001, 3));
  EXPECT_NEAR(res.term("E").sum_of_squares, 0.06364, 0.5e-5);  // printed 0.036
  EXPECT_FALSE(consistent(res.term("E").sum_of_squares, 0.036, 3));
  // With the printed contribution 40.874 % and SST = 0.15570, SS_E must be 0.0636, not 0.036.
  EXPECT_TRUE(consistent(0.40874 * res.total_ss, 0.064, 3));
  EXPECT_NEAR(res.total_ss, 0.155701, 0.5e-6);
  // As printed, the design is not orthogonal: the column SS add up to more than the factorial total SS; after the
  // V4 correction they partition it exactly (11 columns, 11 df).
  EXPECT_GT(res.sum_of_effect_ss, res.factorial_total_ss + 1e-3);
  const Pb fixed = corrected_table3();
  const auto res_fixed = analyse_screening(kColumns, kDummy, fixed.coded, fixed.y);
  EXPECT_NEAR(res_fixed.sum_of_effect_ss, res_fixed.factorial_total_ss, 1e-12);
  EXPECT_NEAR(res_fixed.term("V4").effect, -0.006917, 0.5e-6);
  EXPECT_NEAR(res.term("V4").effect, -0.046729, 0.5e-6);  // printed design: V4 = mean of 5 runs - mean of 7 runs
}

// Significance with the dummy columns V1-V4 as error (4 df). The paper: B, E, G have p < 0.01, the others p > 0.05.
// With the corrected design B, E, G have p < 0.01 (this follows), but A has p = 0.016 < 0.05 (the "others p > 0.05"
// claim does not follow). With the design as printed the V4 typo inflates the dummy error and only E has p < 0.01.
TEST(ReferenceStudyScreening, SignificanceWithDummyError) {
  const Pb fixed = corrected_table3();
  const auto res = analyse_screening(kColumns, kDummy, fixed.coded, fixed.y);
  EXPECT_EQ(res.error_df, 4);
  for (const char* name : {"B", "E", "G"}) EXPECT_LT(res.term(name).p_value, 0.01) << name;
  EXPECT_LT(res.term("A").p_value, 0.05);
  EXPECT_GT(res.term("A").p_value, 0.01);
  for (const char* name : {"C", "D", "F"}) EXPECT_GT(res.term(name).p_value, 0.05) << name;
  const Pb printed = load_table3();
  const auto res_printed = analyse_screening(kColumns, kDummy, printed.coded, printed.y);
  EXPECT_LT(res_printed.term("E").p_value, 0.01);
  for (const char* name : {"B", "G"}) {
    EXPECT_GT(res_printed.term(name).p_value, 0.01) << name;
    EXPECT_LT(res_printed.term(name).p_value, 0.05) << name;
  }
  EXPECT_FALSE(res_printed.warnings.empty());
  // Pooling alternative (dummies + every factor with p > 0.05 against the dummy error): B, E, G stay p < 0.01.
  ScreeningOptions pooled;
  pooled.error = ScreeningErrorEstimate::pool_nonsignificant;
  const auto res_pooled = analyse_screening(kColumns, kDummy, fixed.coded, fixed.y, pooled);
  for (const char* name : {"B", "E", "G"}) EXPECT_LT(res_pooled.term(name).p_value, 0.01) << name;
  // Curvature from the single centre point (error: dummy columns): ȳ_F = 1.01356, ȳ_C = 1.0242, not significant.
  ASSERT_TRUE(res.curvature.available);
  EXPECT_NEAR(res.curvature.factorial_mean, 1.0135583, 1e-6);
  EXPECT_NEAR(res.curvature.sum_of_squares, 12.0 * (1.0135583333 - 1.0242) * (1.0135583333 - 1.0242) / 13.0, 1e-9);
  EXPECT_GT(res.curvature.p_value, 0.05);
  for (const auto& t : res.terms)
    std::cout << t.name << ": effect " << t.effect << " SS " << t.sum_of_squares << " contrib% "
              << t.contribution_percent << " F " << t.f_value << " p " << t.p_value << " | as printed: F "
              << res_printed.term(t.name).f_value << " p " << res_printed.term(t.name).p_value << " | pooled p "
              << res_pooled.term(t.name).p_value << "\n";
  std::cout << "MS_E corrected " << res.error_mean_square << ", as printed " << res_printed.error_mean_square
            << ", pooled " << res_pooled.error_mean_square << " (" << res_pooled.error_df << " df)\n"
            << "curvature SS " << res.curvature.sum_of_squares << " F " << res.curvature.f_value << " p "
            << res.curvature.p_value << "\n";
}

// Table 5 (steepest ascent): relative errors |Q − 0.805|/0.805 reproduce the printed ones (2 decimals); the path
// starts at the PB low levels (not the PB centre as the text says), its second column starts at B's low level 0.2
// (static friction; the rolling friction C starts at 0.05), and its steps are not proportional to the PB coefficients.
TEST(ReferenceStudySteepestAscent, Table5) {
  const Table t = read_csv("steepest_ascent.csv");
  ASSERT_EQ(t.rows.size(), 5u);
  for (const auto& row : t.rows) {
    const double q = row[static_cast<std::size_t>(t.col("mass_flow_kg_s"))];
    const double printed = row[static_cast<std::size_t>(t.col("relative_error_percent"))];
    EXPECT_TRUE(consistent(100.0 * std::abs(q - 0.805) / 0.805, printed, 2)) << q;
  }
  // Table 2 levels of the three screened factors (coding: low -> -1, high -> +1).
  const Factor jkr{"G", 0.1, 0.5, "J/m^2"}, ff_static{"B", 0.2, 0.4, "-"}, fs_static{"E", 0.2, 0.4, "-"};
  const Factor ff_rolling{"C", 0.05, 0.1, "-"};
  const auto& first = t.rows.front();
  EXPECT_NEAR(jkr.to_coded(first[1]), -1.0, 1e-12);
  EXPECT_NEAR(ff_static.to_coded(first[2]), -1.0, 1e-12);
  EXPECT_NEAR(fs_static.to_coded(first[3]), -1.0, 1e-12);
  EXPECT_GT(std::abs(ff_rolling.to_coded(first[2])), 1.0);  // 0.2 is far outside the rolling-friction levels
  // Coded steps of the table: G 0.1/0.2 = 0.5, B 0.2/0.1 = 2, E 0.2/0.1 = 2 per level.
  const double step_g = jkr.to_coded(t.rows[1][1]) - jkr.to_coded(first[1]);
  const double step_b = ff_static.to_coded(t.rows[1][2]) - ff_static.to_coded(first[2]);
  const double step_e = fs_static.to_coded(t.rows[1][3]) - fs_static.to_coded(first[3]);
  EXPECT_NEAR(step_g, 0.5, 1e-12);
  EXPECT_NEAR(step_b, 2.0, 1e-12);
  EXPECT_NEAR(step_e, 2.0, 1e-12);
  // Path from the PB coefficients (effect/2), descending because Q must fall from ~1.01 to 0.805 kg/s.
  const Pb pb = corrected_table3();
  const auto res = analyse_screening(kColumns, kDummy, pb.coded, pb.y);
  const Eigen::VectorXd b = screening_coefficients(res, {"G", "B", "E"});
  SteepestPathOptions opt;
  opt.base_factor = "E";
  opt.base_step_actual = 0.2;
  opt.direction = PathDirection::descent;
  opt.n_steps = 4;
  const SteepestPath path = steepest_path({jkr, ff_static, fs_static}, b, opt);
  EXPECT_TRUE((path.step_coded.array() > 0).all());  // the table's direction (all three increase) is right
  const Eigen::VectorXd ratio = path_step_ratios(b, 2);  // relative to E
  EXPECT_NEAR(ratio(1), 0.690, 0.5e-3);  // B: 0.0502/0.0728
  EXPECT_NEAR(ratio(0), 0.764, 0.5e-3);  // G: 0.0556/0.0728
  EXPECT_GT(std::abs(step_b / step_e - ratio(1)), 0.2);  // table: 1.0
  EXPECT_GT(std::abs(step_g / step_e - ratio(0)), 0.2);  // table: 0.25
  for (const auto& p : path.points)
    std::cout << "proportional path step " << p.step << ": JKR " << p.actual(0) << ", B " << p.actual(1) << ", E "
              << p.actual(2) << "\n";
}

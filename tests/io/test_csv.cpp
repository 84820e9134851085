#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/csv.hpp"
#include "auger/io/json.hpp"

using namespace auger;
using namespace auger::io;

TEST(Csv, ParsesHeaderRowsCommentsAndQuotes) {
  const auto t = parse_csv("# measured 2026-12-01\nrpm,mass_flow_kg_s,note\n60,0.48,\"a, b\"\n\n100,0.805,x\n", "m.csv");
  ASSERT_EQ(t.header.size(), 3u);
  ASSERT_EQ(t.n_rows(), 2u);
  EXPECT_EQ(t.rows[0][2], "a, b");
  EXPECT_EQ(t.line_of_row[1], 5u);
  const auto q = t.numeric_column("mass_flow_kg_s");
  EXPECT_DOUBLE_EQ(q[1], 0.805);
}

TEST(Csv, StripsByteOrderMarkAndCarriageReturns) {
  const auto t = parse_csv("\xEF\xBB\xBFrpm,q\r\n60,1\r\n", "bom.csv");
  EXPECT_EQ(t.header[0], "rpm");
  EXPECT_DOUBLE_EQ(t.numeric_column("q")[0], 1.0);
}

TEST(Csv, RaggedRowNamesTheLine) {
  try {
    parse_csv("a,b\n1,2\n3\n", "r.csv");
    FAIL() << "ragged CSV accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

TEST(Csv, NonNumericCellNamesRowColumnAndValue) {
  const auto t = parse_csv("a,b\n1,2\n3,abc\n", "n.csv");
  try {
    t.numeric_column("b");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("line 3"), std::string::npos) << m;
    EXPECT_NE(m.find("'b'"), std::string::npos) << m;
    EXPECT_NE(m.find("abc"), std::string::npos) << m;
  }
}

TEST(Csv, NanAndInfAreRejected) {
  const auto t = parse_csv("a\nnan\n", "x.csv");
  EXPECT_THROW(t.numeric_column("a"), InputError);
  const auto u = parse_csv("a\ninf\n", "x.csv");
  EXPECT_THROW(u.numeric_column("a"), InputError);
}

TEST(Csv, MissingColumnSuggestsNearestName) {
  const auto t = parse_csv("rpm,mass_flow_kg_s\n1,2\n", "x.csv");
  try {
    t.column_index("mass_flow");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mass_flow_kg_s"), std::string::npos) << e.what();
  }
}

TEST(Csv, DuplicateAndEmptyHeaderNamesAreErrors) {
  EXPECT_THROW(parse_csv("a,a\n1,2\n", "d.csv"), InputError);
  EXPECT_THROW(parse_csv("a,\n1,2\n", "d.csv"), InputError);
  EXPECT_THROW(parse_csv("# only a comment\n", "d.csv"), InputError);
}

TEST(Csv, LimitsAreEnforced) {
  CsvLimits lim;
  lim.max_rows = 2;
  EXPECT_THROW(parse_csv("a\n1\n2\n3\n4\n", "l.csv", lim), InputError);
  lim = CsvLimits{};
  lim.max_cell_chars = 4;
  EXPECT_THROW(parse_csv("a\n12345\n", "l.csv", lim), InputError);
}

// Found by tests/fuzz/fuzz_csv: the last record of a text without a final newline reached the table without its
// limits checked (an over-long last cell was dropped, leaving a header with no columns or a short row).
TEST(Csv, LimitsAreEnforcedOnTheLastLineWithoutNewline) {
  CsvLimits lim;
  lim.max_cell_chars = 4;
  EXPECT_THROW(parse_csv("abcdefgh", "l.csv", lim), InputError);
  EXPECT_THROW(parse_csv("a,b\n1,12345", "l.csv", lim), InputError);
  lim = CsvLimits{};
  lim.max_rows = 2;
  EXPECT_THROW(parse_csv("a\n1\n2\n3", "l.csv", lim), InputError);
  EXPECT_EQ(parse_csv("a\n1\n2", "l.csv", lim).n_rows(), 2u);
}

// Found by tests/fuzz/fuzz_csv: a lone CR ends a line (classic Mac line endings), so comments after it are skipped
// and rows get their own line numbers.
TEST(Csv, LoneCarriageReturnEndsALine) {
  const CsvTable t = parse_csv("a,b\r# comment\r1,2\r3,4\r\n5,6\n", "mac.csv");
  ASSERT_EQ(t.n_rows(), 3u);
  EXPECT_EQ(t.line_of_row, (std::vector<std::size_t>{3, 4, 5}));
  EXPECT_EQ(t.rows[2][1], "6");
  const CsvTable q = parse_csv("a,b\r\"x\ry\",2\r", "quoted.csv");  // a quoted CR stays in the cell
  ASSERT_EQ(q.n_rows(), 1u);
  EXPECT_EQ(q.rows[0][0], "x\ry");
}

// max_columns is the largest accepted row width (it used to let max_columns + 1 through).
TEST(Csv, ColumnLimitIsExact) {
  CsvLimits lim;
  lim.max_columns = 3;
  EXPECT_EQ(parse_csv("a,b,c\n1,2,3\n", "l.csv", lim).header.size(), 3u);
  EXPECT_THROW(parse_csv("a,b,c,d\n1,2,3,4\n", "l.csv", lim), InputError);
  EXPECT_THROW(parse_csv("a,b,c\n1,2,3,4", "l.csv", lim), InputError);
}

TEST(Csv, WriterRoundTripsFullPrecision) {
  CsvWriter w({"x", "label"});
  w.row(std::vector<std::string>{format_double(0.1 + 0.2), "a,\"b\""});
  const auto t = parse_csv(w.str(), "w.csv");
  EXPECT_EQ(t.numeric_column("x")[0], 0.1 + 0.2);
  EXPECT_EQ(t.rows[0][1], "a,\"b\"");
}

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemporaries) {
  const auto dir = std::filesystem::temp_directory_path() / ("auger_atomic_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  write_file_atomic(dir / "sub" / "f.txt", "hello");
  EXPECT_EQ(read_file(dir / "sub" / "f.txt"), "hello");
  int n = 0;
  for (auto& e : std::filesystem::directory_iterator(dir / "sub")) { (void)e; ++n; }
  EXPECT_EQ(n, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, MissingFileIsIoError) { EXPECT_THROW(read_file("/nonexistent/auger/file.csv"), IoError); }

TEST(Json, FullPrecisionAndNullForNonFinite) {
  Json j;
  j["x"] = 0.1 + 0.2;
  j["bad"] = json_number(std::numeric_limits<double>::quiet_NaN());
  const auto back = Json::parse(to_json_text(j));
  EXPECT_EQ(back["x"].get<double>(), 0.1 + 0.2);
  EXPECT_TRUE(back["bad"].is_null());
}

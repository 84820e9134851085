// `auger campaign run` under faults (issue #8, docs/reliability.md "Faults"): two campaign PROCESSES sharing one
// cache directory, an output directory that cannot be created, and a file-size limit (disk full) hit mid-run.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "cli_runner.hpp"

using auger::test::run_auger;
using auger::test::slurp;
namespace fs = std::filesystem;

namespace {

const std::string demo = std::string(AUGER_SOURCE_DIR) + "/models/campaigns/analytic_demo.toml";
const std::string auger_exe = std::string(AUGER_BINARY_DIR) + "/auger";

/// Every file under `dir` is a whole JSON document or a known table/picture; no temporary or staging file is left.
void expect_no_half_written_file(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "temporary file left: " << e.path();
    if (e.path().extension() == ".json") {
      EXPECT_TRUE(nlohmann::json::accept(slurp(e.path()))) << "not whole JSON: " << e.path();
    }
  }
}

}  // namespace

// Two processes at once on the same design points and one cache: both finish with the same optimum, every cache
// entry parses, and a third run is served entirely from the cache.
TEST(CampaignFaults, TwoProcessesShareOneCacheDirectory) {
  const auto dir = auger::test::scratch_dir("campaign_two_processes");
  const fs::path cache = dir / "cache";
  auto command = [&](int k) {
    return "( " + auger_exe + " campaign run " + demo + " --out " + (dir / ("report" + std::to_string(k))).string() +
           " --cache " + cache.string() + " --no-charts --format json >" + (dir / ("out" + std::to_string(k))).string() +
           " 2>" + (dir / ("err" + std::to_string(k))).string() + "; echo $? >" +
           (dir / ("rc" + std::to_string(k))).string() + " )";
  };
  const std::string both = "sh -c '" + command(1) + " & " + command(2) + " & wait'";
  ASSERT_EQ(std::system(both.c_str()), 0);
  nlohmann::json optimum[2];
  for (int k = 1; k <= 2; ++k) {
    ASSERT_EQ(std::stoi(slurp(dir / ("rc" + std::to_string(k)))), 0) << slurp(dir / ("err" + std::to_string(k)));
    optimum[k - 1] = nlohmann::json::parse(slurp(dir / ("out" + std::to_string(k)))).at("optimum");
  }
  EXPECT_EQ(optimum[0], optimum[1]);
  std::size_t entries = 0;
  for (const auto& e : fs::recursive_directory_iterator(cache)) {  // entries sit in two-hex-digit folders
    if (e.is_regular_file() && e.path().extension() == ".json") ++entries;
  }
  EXPECT_GT(entries, 20u);
  expect_no_half_written_file(cache);
  const auto third = run_auger("campaign run " + demo + " --out " + (dir / "report3").string() + " --cache " +
                               cache.string() + " --no-charts --format json");
  ASSERT_EQ(third.exit_code, 0) << third.err;
  const auto j = nlohmann::json::parse(third.out);
  EXPECT_EQ(j.at("runs").at("evaluations").get<int>(), 0) << "the shared cache should hold every point";
  EXPECT_EQ(j.at("optimum"), optimum[0]);
}

// An output directory that cannot be created (its parent is a file): a file-system error (exit code 3) naming the
// path, before any design point is evaluated.
TEST(CampaignFaults, OutputDirectoryThatCannotBeCreatedIsRefusedBeforeWork) {
  const auto dir = auger::test::scratch_dir("campaign_bad_out");
  auger::test::write_text(dir / "a_file", "x");
  const fs::path out = dir / "a_file" / "report";
  const auto r = run_auger("campaign run " + demo + " --out " + out.string() + " --no-charts");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("a_file"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("stage=\"screening\""), std::string::npos) << "no work may start: " << r.err;
}

// Disk full, simulated by a file-size limit of 64 blocks (`ulimit -f 64`, RLIMIT_FSIZE; SIGXFSZ ignored so that
// write() fails with EFBIG): the campaign stops with a file-system error, and nothing it leaves is half-written.
TEST(CampaignFaults, DiskFullStopsCleanlyWithoutHalfWrittenFiles) {
  const auto dir = auger::test::scratch_dir("campaign_disk_full");
  const std::string cmd = "sh -c 'trap \"\" XFSZ; ulimit -f 64; " + auger_exe + " campaign run " + demo + " --out " +
                          (dir / "report").string() + " --cache " + (dir / "cache").string() + " >" +
                          (dir / "out").string() + " 2>" + (dir / "err").string() + "; echo $? >" +
                          (dir / "rc").string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const int rc = std::stoi(slurp(dir / "rc"));
  const std::string err = slurp(dir / "err");
  // RLIMIT_FSIZE caps each file: the response-surface chart's grid data exceeds 64 blocks (measured: it is the
  // write that fails), so the run must stop with a file-system error; a run that succeeded tested no fault.
  EXPECT_EQ(rc, 3) << err;
  EXPECT_NE(err.find("cannot write"), std::string::npos) << err;
  EXPECT_NE(err.find("'/"), std::string::npos) << "the message names the file: " << err;
  expect_no_half_written_file(dir / "report");
  expect_no_half_written_file(dir / "cache");
}

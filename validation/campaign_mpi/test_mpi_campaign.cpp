// `auger campaign run` under `mpirun -np 2` against the local run (same card, same seeds): the design points are
// split over the ranks and gathered, so campaign.json (every table, fit and optimum, no timings) must be byte for
// byte the local one. Then a rank killed mid-campaign: mpirun fails, the cache keeps the finished runs, and a
// resumed run lists the missing points, runs only those and again writes the local campaign.json.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string err;
};

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("auger_mpi_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Result sh(const std::string& cmd, const fs::path& err_file) {
  const int st = std::system((cmd + " >/dev/null 2>" + err_file.string()).c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(err_file)};
}

const std::string auger = std::string(AUGER_BINARY_DIR) + "/auger";
const std::string card = std::string(AUGER_SOURCE_DIR) + "/models/campaigns/analytic_demo.toml";
const std::string mpirun = "mpirun --allow-run-as-root --oversubscribe -np 2 ";

TEST(MpiCampaign, TwoRanksWriteTheLocalCampaignJson) {
  const auto d = scratch("same");
  auto local = sh(auger + " campaign run " + card + " --no-charts --out " + (d / "local").string(), d / "local.err");
  ASSERT_EQ(local.code, 0) << local.err;
  auto mpi = sh(mpirun + auger + " campaign run " + card + " --no-charts --out " + (d / "mpi").string(), d / "mpi.err");
  ASSERT_EQ(mpi.code, 0) << mpi.err;
  EXPECT_NE(mpi.err.find("[rank 1/2]"), std::string::npos) << mpi.err;  // both ranks worked
  EXPECT_NE(mpi.err.find("[rank 0/2]"), std::string::npos) << mpi.err;
  const std::string a = slurp(d / "local" / "campaign.json");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(slurp(d / "mpi" / "campaign.json"), a);
  EXPECT_TRUE(fs::exists(d / "mpi" / "summary.md"));
}

TEST(MpiCampaign, DeadRankIsResumedFromTheCache) {
  const auto d = scratch("dead");
  auto local = sh(auger + " campaign run " + card + " --no-charts --out " + (d / "local").string(), d / "local.err");
  ASSERT_EQ(local.code, 0) << local.err;
  // rank 1 exits abruptly at its 4th evaluation (screening: it owns the odd-numbered points 2, 4, 6, ...)
  auto dead = sh("AUGER_FAULT_EXIT_RANK=1 AUGER_FAULT_EXIT_AFTER=3 " + mpirun + auger + " campaign run " + card + " --no-charts --out " +
                     (d / "mpi").string(),
                 d / "dead.err");
  EXPECT_NE(dead.code, 0) << dead.err;
  EXPECT_FALSE(fs::exists(d / "mpi" / "campaign.json"));
  // resumed (here without mpirun: the cache is the same): the missing points are listed, the finished ones reused
  auto again = sh(auger + " campaign run " + card + " --no-charts --format json --out " + (d / "mpi").string(), d / "again.err");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("runs in the cache; to run: point"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("cached"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(d / "mpi" / "campaign.json"), slurp(d / "local" / "campaign.json"));
}

}  // namespace

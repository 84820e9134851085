// Every command that takes screw speeds reads them with the one grammar (auger/core/speed_list.hpp): a range is
// accepted where a list is, and a bad range gets the same message everywhere.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "auger/io/json.hpp"
#include "cli_runner.hpp"

using namespace auger::test;

TEST(SpeedGrammarCli, EveryCommandGivesTheSharedMessageForABadRange) {
  const auto d = scratch_dir("speed_grammar");
  const std::string models = std::string(AUGER_SOURCE_DIR) + "/models/";
  const std::string commands[] = {
      "reduced predict " + models + "reduced/wheat_flour_default.toml --rpm 100:60:10",
      "dem sweep " + models + "cases/tiny_periodic.toml --rpm 100:60:10 --out " + (d / "sweep").string(),
      "study --dem-rpm 100:60:10 --out " + (d / "study").string(),
      "discrepancy synth --effect none --rpm 100:60:10 --out " + (d / "synth.csv").string(),
  };
  for (const auto& c : commands) {
    const auto r = run_auger(c);
    EXPECT_EQ(r.exit_code, 2) << c << "\n" << r.err;
    EXPECT_NE(r.err.find("'100:60:10' needs STEP > 0 and STOP >= START"), std::string::npos) << c << "\n" << r.err;
  }
}

TEST(SpeedGrammarCli, ListsAndRangesMayBeMixed) {
  const std::string card = std::string(AUGER_SOURCE_DIR) + "/models/reduced/wheat_flour_default.toml";
  const auto r = run_auger("reduced predict " + card + " --rpm 40,60:140:40 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<double> speeds;
  const auto j = auger::io::Json::parse(r.out);
  for (const auto& p : j["predictions"]) speeds.push_back(p["rpm"].get<double>());
  EXPECT_EQ(speeds, (std::vector<double>{40, 60, 100, 140}));
}

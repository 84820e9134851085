// Run-time lookup of the model cards (models_dir.hpp): the override, the installed layout beside the executable,
// the build tree's source models/, and the error that names every place searched.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "auger/core/error.hpp"
#include "auger/pipeline/models_dir.hpp"

namespace fs = std::filesystem;
using auger::pipeline::ModelsDirSearch;
using auger::pipeline::resolve_models_dir;

namespace {

/// A scratch tree: <root>/prefix/bin/auger (an empty file), and on request <root>/prefix/share/auger/models,
/// <root>/build/bin/auger and <root>/src/models.
struct Tree {
  fs::path root = fs::temp_directory_path() / ("auger_models_dir_" + std::to_string(::getpid()) + "_" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  Tree() {
    fs::remove_all(root);
    fs::create_directories(root / "prefix" / "bin");
    std::ofstream(root / "prefix" / "bin" / "auger") << "";
    fs::create_directories(root / "build" / "bin");
    std::ofstream(root / "build" / "bin" / "auger") << "";
  }
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;
  ~Tree() { fs::remove_all(root); }
  ModelsDirSearch search(const fs::path& exe) const {
    ModelsDirSearch s;
    s.executable = exe;
    s.installed_relative = "../share/auger/models";
    s.build_dir = root / "build";
    s.source_models = root / "src" / "models";
    return s;
  }
};

std::string message_of(const ModelsDirSearch& s) {
  try {
    resolve_models_dir(s);
  } catch (const auger::InputError& e) {
    return std::string(e.what()) + " | fix: " + e.fix();
  }
  return {};
}

}  // namespace

TEST(ModelsDir, InstalledPrefixIsFoundRelativeToTheExecutable) {
  const Tree t;
  fs::create_directories(t.root / "prefix" / "share" / "auger" / "models");
  fs::create_directories(t.root / "src" / "models");
  EXPECT_EQ(resolve_models_dir(t.search(t.root / "prefix" / "bin" / "auger")),
            (t.root / "prefix" / "share" / "auger" / "models").lexically_normal());
  // Moving the prefix moves the cards with it: nothing of the old location is remembered.
  fs::rename(t.root / "prefix", t.root / "moved");
  EXPECT_EQ(resolve_models_dir(t.search(t.root / "moved" / "bin" / "auger")),
            (t.root / "moved" / "share" / "auger" / "models").lexically_normal());
}

TEST(ModelsDir, BuildTreeExecutablesUseTheSourceTree) {
  const Tree t;
  fs::create_directories(t.root / "src" / "models");
  EXPECT_EQ(resolve_models_dir(t.search(t.root / "build" / "bin" / "auger")), t.root / "src" / "models");
}

TEST(ModelsDir, ACopyOutsideTheBuildTreeDoesNotFallBackOnTheSourceTree) {
  const Tree t;
  fs::create_directories(t.root / "src" / "models");
  const std::string m = message_of(t.search(t.root / "prefix" / "bin" / "auger"));
  ASSERT_FALSE(m.empty()) << "a copy of the executable outside the build tree found the source tree's cards";
  EXPECT_NE(m.find("AUGER_MODELS_DIR (unset)"), std::string::npos) << m;
  EXPECT_NE(m.find((t.root / "prefix" / "share" / "auger" / "models").string()), std::string::npos) << m;
  EXPECT_NE(m.find((t.root / "src" / "models").string()), std::string::npos) << m;
  EXPECT_NE(m.find("which this one is not"), std::string::npos) << m;
  EXPECT_NE(m.find("cmake --install"), std::string::npos) << m;
}

TEST(ModelsDir, OverrideWinsAndMustBeADirectory) {
  const Tree t;
  fs::create_directories(t.root / "prefix" / "share" / "auger" / "models");
  fs::create_directories(t.root / "mine");
  ModelsDirSearch s = t.search(t.root / "prefix" / "bin" / "auger");
  s.override_dir = (t.root / "mine").string();
  EXPECT_EQ(resolve_models_dir(s), t.root / "mine");
  s.override_dir = (t.root / "absent").string();
  const std::string m = message_of(s);
  EXPECT_NE(m.find("AUGER_MODELS_DIR"), std::string::npos) << m;
  EXPECT_NE(m.find("is not a directory"), std::string::npos) << m;
}

TEST(ModelsDir, ThisTestBinaryFindsTheSourceTreeOrTheOverride) {
  const char* old = std::getenv("AUGER_MODELS_DIR");
  const std::optional<std::string> saved = old ? std::optional<std::string>(old) : std::nullopt;
  ::unsetenv("AUGER_MODELS_DIR");
  EXPECT_EQ(fs::weakly_canonical(auger::pipeline::models_dir()),
            fs::weakly_canonical(fs::path(AUGER_SOURCE_DIR) / "models"));
  const Tree t;
  ::setenv("AUGER_MODELS_DIR", t.root.c_str(), 1);
  EXPECT_EQ(auger::pipeline::models_dir(), t.root);
  if (saved)
    ::setenv("AUGER_MODELS_DIR", saved->c_str(), 1);
  else
    ::unsetenv("AUGER_MODELS_DIR");
}

// Run-time lookup of the model-card directory (models_dir.hpp).
#include "auger/pipeline/models_dir.hpp"

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <system_error>

#include "auger/core/error.hpp"

namespace auger::pipeline {

namespace fs = std::filesystem;

namespace {

bool is_existing_directory(const fs::path& p) {
  std::error_code ec;
  return !p.empty() && fs::is_directory(p, ec);
}

/// True when `path` lies inside `dir` (both resolved through symbolic links as far as they exist).
bool lies_within(const fs::path& path, const fs::path& dir) {
  if (path.empty() || dir.empty()) return false;
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec);
  if (ec) return false;
  const fs::path d = fs::weakly_canonical(dir, ec);
  if (ec) return false;
  const auto [d_end, p_end] = std::mismatch(d.begin(), d.end(), p.begin(), p.end());
  // A trailing separator of d yields an empty last component; everything else of d must match.
  return d_end == d.end() || (std::next(d_end) == d.end() && d_end->empty());
}

}  // namespace

fs::path resolve_models_dir(const ModelsDirSearch& search) {
  if (!search.override_dir.empty()) {
    if (is_existing_directory(search.override_dir)) return fs::path(search.override_dir);
    throw InputError("AUGER_MODELS_DIR", "'" + search.override_dir + "' is not a directory",
                     "point AUGER_MODELS_DIR at a directory of model cards (an installation's share/auger/models or a "
                     "source tree's models/), or unset it");
  }
  fs::path installed;  // not const, so that returning it moves
  if (!search.executable.empty())
    installed = (search.executable.parent_path() / search.installed_relative).lexically_normal();
  if (is_existing_directory(installed)) return installed;
  const bool in_build_tree = lies_within(search.executable, search.build_dir);
  if (in_build_tree && is_existing_directory(search.source_models)) return search.source_models;

  std::string searched = "AUGER_MODELS_DIR (unset); ";
  searched += search.executable.empty()
                  ? "beside the executable (its path is unknown)"
                  : "'" + installed.string() + "' (beside the executable '" + search.executable.string() + "')";
  searched += "; '" + search.source_models.string() + "' (the source tree's, for executables of the build tree '" +
              search.build_dir.string() + "' only" + (in_build_tree ? ")" : ", which this one is not)");
  throw InputError(
      "model cards", "no directory of model cards found; searched " + searched,
      "install auger (cmake --install BUILD_DIR --prefix PREFIX puts the cards in PREFIX/share/auger/models "
      "beside PREFIX/bin/auger), or set AUGER_MODELS_DIR to a directory of model cards");
}

ModelsDirSearch this_process_models_search() {
  ModelsDirSearch s;
  if (const char* env = std::getenv("AUGER_MODELS_DIR")) s.override_dir = env;
  std::error_code ec;
  s.executable = fs::read_symlink("/proc/self/exe", ec);
  if (ec) s.executable.clear();
  s.installed_relative = AUGER_INSTALLED_MODELS_RELATIVE;
  s.build_dir = AUGER_BUILD_TREE_DIR;
  s.source_models = AUGER_SOURCE_MODELS_DIR;
  return s;
}

fs::path models_dir() { return resolve_models_dir(this_process_models_search()); }

}  // namespace auger::pipeline

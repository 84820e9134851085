#pragma once
// Where the model cards (models/: materials, geometries, cases, campaigns, studies, reduced cards) are found at run
// time, so that the executable works from an installed or copied prefix as well as from its build tree.
#include <filesystem>
#include <string>

namespace auger::pipeline {

/// The places searched for the model cards, in order.
struct ModelsDirSearch {
  std::string override_dir;                  ///< value of AUGER_MODELS_DIR ("" when unset): used if set
  std::filesystem::path executable;          ///< this process's executable ("" when unknown)
  std::filesystem::path installed_relative;  ///< from the executable's directory to the installed cards
  std::filesystem::path build_dir;           ///< executables under it are the build tree's ...
  std::filesystem::path source_models;       ///< ... and use the source tree's models/
};

/// The model-card directory: override_dir when set (an InputError if it is no directory), else
/// executable's directory / installed_relative when it exists, else source_models when the executable lies in
/// build_dir. An InputError naming every place searched, and how to fix it, when none exists.
std::filesystem::path resolve_models_dir(const ModelsDirSearch& search);

/// The search of this process: AUGER_MODELS_DIR, /proc/self/exe with <prefix>/bin -> <prefix>/share/auger/models,
/// and the build and source trees this library was compiled in.
ModelsDirSearch this_process_models_search();

/// resolve_models_dir(this_process_models_search()).
std::filesystem::path models_dir();

}  // namespace auger::pipeline

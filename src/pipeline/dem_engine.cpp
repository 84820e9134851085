#include "auger/pipeline/dem_engine.hpp"

#include <array>
#include <string>

#include "auger/core/error.hpp"

namespace auger::pipeline {

namespace {
constexpr std::array<DemEngineEntry, 2> engines = {{
    {"auger", DemEngine::auger, "auger's own engine (OpenMP, this machine)"},
    {"lammps", DemEngine::lammps,
     "LAMMPS (the lmp executable; contact coefficients from the parameter map, docs/lammps.md)"},
}};
}  // namespace

std::span<const DemEngineEntry> dem_engines() noexcept { return engines; }

std::vector<std::string> dem_engine_names() {
  std::vector<std::string> names;
  names.reserve(engines.size());
  for (const DemEngineEntry& e : engines) names.emplace_back(e.name);
  return names;
}

std::string_view dem_engine_name(DemEngine engine) noexcept {
  for (const DemEngineEntry& e : engines) {
    if (e.engine == engine) return e.name;
  }
  return {};
}

DemEngine dem_engine_from_name(std::string_view name, std::string_view where) {
  for (const DemEngineEntry& e : engines) {
    if (e.name == name) return e.engine;
  }
  std::string choices;
  for (const DemEngineEntry& e : engines) choices += (choices.empty() ? "" : ", ") + std::string(e.name);
  throw InputError(std::string(where), "unknown DEM engine '" + std::string(name) + "'", "choose one of: " + choices);
}

}  // namespace auger::pipeline

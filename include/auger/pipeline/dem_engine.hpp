#pragma once
// Which DEM engine runs a case: auger's own (OpenMP) or LAMMPS (MPI, through the input writers of auger::lammps).
// One table of names, so that every command taking `--engine` (dem impact now; dem run / sweep later) offers the
// same choices.
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace auger::pipeline {

enum class DemEngine { auger, lammps };

struct DemEngineEntry {
  std::string_view name;
  DemEngine engine;
  std::string_view description;
};
/// The engines, the default first.
std::span<const DemEngineEntry> dem_engines() noexcept;
std::vector<std::string> dem_engine_names();
std::string_view dem_engine_name(DemEngine engine) noexcept;
/// The engine called `name`; InputError naming `where` with the choices otherwise.
DemEngine dem_engine_from_name(std::string_view name, std::string_view where);

}  // namespace auger::pipeline

# lammps: the LAMMPS backend's building blocks: the parameter map (auger's contact laws as LAMMPS granular
# coefficients), input writers and the runner of the `lmp` executable (docs/lammps.md).
auger_glob_sources(lammps_sources ${CMAKE_CURRENT_SOURCE_DIR})
auger_add_module(lammps SOURCES ${lammps_sources} DEPS auger::dem auger::core)

# dem: particles, contact laws, walls, neighbour search, integrator, sensors.
auger_glob_sources(dem_sources ${CMAKE_CURRENT_SOURCE_DIR})
auger_glob_sources(dem_contact_sources ${CMAKE_CURRENT_SOURCE_DIR}/contact)
auger_add_module(dem SOURCES ${dem_sources} ${dem_contact_sources} DEPS auger::core OpenMP::OpenMP_CXX)
# The batch kernel vectorises only without errno and with speculation of FP operations allowed (IEEE results
# unchanged: no fast-math, no contraction; see pair_batch.cpp).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/pair_batch.cpp PROPERTIES COMPILE_OPTIONS
                            "$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno;-fno-trapping-math>")

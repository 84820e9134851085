# pipeline: Evaluator interface (DEM and reduced), campaigns, sweeps, the study report.
auger_glob_sources(pipeline_sources ${CMAKE_CURRENT_SOURCE_DIR})
auger_add_module(pipeline SOURCES ${pipeline_sources}
  DEPS auger::calib auger::lammps auger::stats auger::dem auger::reduced auger::io auger::core)
if(TARGET auger_pipeline)
  get_target_property(_auger_pipeline_type auger_pipeline TYPE)
  if(NOT _auger_pipeline_type STREQUAL "INTERFACE_LIBRARY")
    target_compile_definitions(auger_pipeline PRIVATE AUGER_VERSION_STRING="${PROJECT_VERSION}")
    # Where models_dir() looks (models_dir.hpp): beside the executable (bin -> share/auger/models, relative, so an
    # installed prefix can be moved), and the source tree's models/ for executables of this build tree only.
    file(RELATIVE_PATH _auger_installed_models "${CMAKE_INSTALL_FULL_BINDIR}" "${AUGER_INSTALL_FULL_MODELSDIR}")
    set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/models_dir.cpp APPEND PROPERTY COMPILE_DEFINITIONS
                 AUGER_INSTALLED_MODELS_RELATIVE="${_auger_installed_models}"
                 AUGER_BUILD_TREE_DIR="${PROJECT_BINARY_DIR}" AUGER_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  endif()
endif()
# The MPI executor (src/pipeline/mpi_executor.cpp is the only file including mpi.h).
if(TARGET auger_pipeline AND TARGET MPI::MPI_CXX)
  target_link_libraries(auger_pipeline PRIVATE MPI::MPI_CXX)
endif()

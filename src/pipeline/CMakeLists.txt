# pipeline: Evaluator interface (DEM and reduced), campaigns, sweeps, the study report.
auger_glob_sources(pipeline_sources ${CMAKE_CURRENT_SOURCE_DIR})
auger_add_module(pipeline SOURCES ${pipeline_sources}
  DEPS auger::calib auger::stats auger::dem auger::reduced auger::io auger::core)
if(TARGET auger_pipeline)
  get_target_property(_auger_pipeline_type auger_pipeline TYPE)
  if(NOT _auger_pipeline_type STREQUAL "INTERFACE_LIBRARY")
    target_compile_definitions(auger_pipeline PRIVATE AUGER_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
                                                  AUGER_VERSION_STRING="${PROJECT_VERSION}")
  endif()
endif()
# The MPI executor (src/pipeline/mpi_executor.cpp is the only file including mpi.h).
if(TARGET auger_pipeline AND TARGET MPI::MPI_CXX)
  target_link_libraries(auger_pipeline PRIVATE MPI::MPI_CXX)
endif()

# calib: fitting models to data, discrepancy analysis.
auger_glob_sources(calib_sources ${CMAKE_CURRENT_SOURCE_DIR})
auger_add_module(calib SOURCES ${calib_sources} DEPS auger::stats auger::reduced auger::io auger::core
  PRIVATE_DEPS tomlplusplus::tomlplusplus)

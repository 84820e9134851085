# cli: the `auger` executable. Only this target decides exit codes.
auger_glob_sources(cli_sources ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(auger ${cli_sources})
target_link_libraries(auger PRIVATE auger::pipeline auger::io auger::stats auger::core CLI11::CLI11 auger_project_options)
target_compile_definitions(auger PRIVATE AUGER_VERSION="${PROJECT_VERSION}")
set_target_properties(auger PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

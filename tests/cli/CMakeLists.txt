# End-to-end tests of the `auger` executable: exit codes and messages on bad input, JSON keys, the study report.
auger_add_test_dir(cli DEPS auger::calib auger::dem auger::io auger::core)
file(GLOB _cli_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
foreach(t IN LISTS _cli_tests)
  get_filename_component(stem ${t} NAME_WE)
  add_dependencies(cli_${stem} auger)
endforeach()

# Reduced screw-throughput model: the reference study's conveyor figures and the continuum limit of the
# compartment chain. Sources are cited in each test.
auger_add_test_dir(redval DEPS auger::reduced auger::calib LABELS validation)

# Benchmark of the predictor against the issue's budgets (built with the tests, not run by CTest).
if(AUGER_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(bench_reduced bench_reduced.cpp)
  target_link_libraries(bench_reduced PRIVATE auger::calib auger::reduced auger::stats benchmark::benchmark
                        auger_project_options)
  target_compile_definitions(bench_reduced PRIVATE AUGER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

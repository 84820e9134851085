# Benchmarks (not tests): executables only, run by hand or by the side-by-side scripts.
if(AUGER_BUILD_BENCH)
  add_subdirectory(helicoid)
  add_subdirectory(packed_bed)
endif()

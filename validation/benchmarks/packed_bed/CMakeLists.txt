# bench_packed_bed: the packed bed of `auger bench packed-bed` linked against auger::dem only (builds in
# seconds, for profiling the engine); run_vs_lammps.sh uses the auger executable.
add_executable(bench_packed_bed bench_packed_bed.cpp)
target_link_libraries(bench_packed_bed PRIVATE auger::dem auger_project_options)

# bench_packed_bed: the packed bed of `auger bench packed-bed` linked against auger::dem only (builds in
# seconds, for profiling the engine); run_vs_lammps.sh uses the auger executable.
add_executable(bench_packed_bed bench_packed_bed.cpp)
target_link_libraries(bench_packed_bed PRIVATE auger::dem auger_project_options)

# host_probe: the core-to-core round trip and the two-core slowdown of the machine, printed by run_vs_lammps.sh
# beside each configuration (a virtual machine's processors change their sharing over time).
add_executable(host_probe host_probe.cpp)
target_link_libraries(host_probe PRIVATE Threads::Threads auger_project_options)

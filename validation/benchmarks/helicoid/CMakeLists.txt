# bench_helicoid: Google Benchmark of HelicoidScrew::find_contacts, its rejection bound and the exact closest point
# on a conveyor-like point cloud (docs/screw-geometry.md "Helicoid contact").
find_package(benchmark REQUIRED)
add_executable(bench_helicoid bench_helicoid.cpp)
target_link_libraries(bench_helicoid PRIVATE auger::dem benchmark::benchmark auger_project_options)

# A downstream project of an installed auger (tests/install): find_package, one library, one call.
cmake_minimum_required(VERSION 3.25)
project(auger_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(auger 0.1 REQUIRED)  # every module, so that every find_dependency of augerConfig.cmake runs
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE auger::stats)

cmake_minimum_required(VERSION 3.25)
project(auger VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Screw-conveyor DEM, reduced model, DOE/RSM calibration and discrepancy analysis")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(AUGER_BUILD_TESTS "Build unit tests and validations" ON)
option(AUGER_BUILD_BENCH "Build benchmarks" ON)
option(AUGER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AUGER_WERROR "Treat warnings as errors" OFF)
option(AUGER_FUZZ "Build libFuzzer targets (clang)" OFF)
option(AUGER_BUILD_PYTHON "Build the Python module (pybind11; skipped with a note when pybind11 or Python is missing)" ON)

# --- Required dependencies (all Debian packages; see docs/dependencies.md) ---------------------------
# The component lists are reused by the installed augerConfig.cmake (cmake/augerConfig.cmake.in).
set(AUGER_SUNDIALS_COMPONENTS cvodes nvecserial sunlinsoldense sunlinsolband sunmatrixdense sunmatrixband)
set(AUGER_VTK_COMPONENTS CommonCore CommonDataModel IOXML  # XML output (src/io/vtk_writer.cpp)
    RenderingCore RenderingOpenGL2 RenderingAnnotation RenderingFreeType IOImage FiltersSources FiltersCore)  # PNG snapshots (src/io/vtk_render.cpp)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED COMPONENTS ${AUGER_SUNDIALS_COMPONENTS})
find_package(GSL REQUIRED)
find_package(VTK 9 REQUIRED COMPONENTS ${AUGER_VTK_COMPONENTS})
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(LibCSV REQUIRED)
find_package(Threads REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)  # campaigns under mpirun (src/pipeline/mpi_executor.cpp only)

include(GNUInstallDirs)
# Installed layout (docs/install.md): cards in share/auger/models, found at run time relative to bin/auger.
set(AUGER_INSTALL_MODELSDIR "${CMAKE_INSTALL_DATADIR}/auger/models")
set(AUGER_INSTALL_FULL_MODELSDIR "${CMAKE_INSTALL_FULL_DATADIR}/auger/models")
include(AugerHelpers)

add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/stats)
add_subdirectory(src/dem)
add_subdirectory(src/reduced)
add_subdirectory(src/calib)
add_subdirectory(src/pipeline)
add_subdirectory(src/cli)
if(AUGER_BUILD_PYTHON)
  add_subdirectory(src/python)  # the `auger` Python package (docs/python.md)
else()
  message(STATUS "auger: Python module not built (AUGER_BUILD_PYTHON is OFF)")
endif()

include(AugerInstall)  # cmake --install and the exported CMake package (docs/install.md)
include(AugerPackage)  # cpack -G DEB

if(AUGER_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  add_subdirectory(validation)
endif()

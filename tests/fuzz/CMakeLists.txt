# libFuzzer targets for every reader of user input (see docs/reliability.md). Built only with -DAUGER_FUZZ=ON and
# clang (preset `fuzz`); run them with .ci/fuzz-smoke.
#
# The targets do not link the auger::* libraries: those pull in VTK, OpenMP, SUNDIALS and GSL, which would make the
# sanitizer build too slow for CI. Instead each target compiles exactly the reader sources it exercises, with
# toml++ header-only so that the TOML parser is instrumented too. When a reader starts to need another source file,
# add it to the lists below.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "AUGER_FUZZ needs clang (libFuzzer); configure with the `fuzz` preset or CXX=clang++")
endif()

set(_src ${PROJECT_SOURCE_DIR}/src)
# -fno-sanitize=unreachable: toml++ 3.3.0's is_non_ascii_horizontal_whitespace() reaches TOML_UNREACHABLE for code
# points such as U+00E9 or U+FEFE after a value (found by fuzz_card, see docs/reliability.md); the release library
# normal builds link returns "not whitespace" there. auger's own code has no __builtin_unreachable.
set(auger_fuzz_flags -fsanitize=address,undefined -fno-sanitize=unreachable -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)

# Reader code shared by the targets, instrumented for coverage (fuzzer-no-link) and sanitizers.
add_library(auger_fuzz_readers STATIC
  ${_src}/core/error.cpp ${_src}/core/math.cpp ${_src}/core/atomic_file.cpp
  ${_src}/io/csv.cpp ${_src}/io/schema.cpp ${_src}/io/atomic_file.cpp)
target_include_directories(auger_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_definitions(auger_fuzz_readers PUBLIC TOML_HEADER_ONLY=1 TOML_EXCEPTIONS=1)
# toml++ assertions as in the release library that normal builds link (see toml_fuzz_config.hpp).
target_compile_options(auger_fuzz_readers PUBLIC -include ${CMAKE_CURRENT_SOURCE_DIR}/toml_fuzz_config.hpp)
target_compile_options(auger_fuzz_readers PUBLIC ${auger_fuzz_flags} PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(auger_fuzz_readers PUBLIC Eigen3::Eigen LibCSV::LibCSV)
target_link_options(auger_fuzz_readers PUBLIC -fsanitize=address,undefined)

# auger_add_fuzzer(NAME SOURCES ...): fuzz_<name>.cpp plus the given reader sources.
function(auger_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE auger_fuzz_readers)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer -Wall -Wextra -Wpedantic -Wshadow)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

auger_add_fuzzer(fuzz_csv)
auger_add_fuzzer(fuzz_card)
# The card loaders find the built-in cards through pipeline::models_dir() (models_dir.cpp, defined as for the
# pipeline library: the source tree's models/ for executables of this build tree).
set(_models_dir_definitions AUGER_INSTALLED_MODELS_RELATIVE="../share/auger/models"
    AUGER_BUILD_TREE_DIR="${PROJECT_BINARY_DIR}" AUGER_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
auger_add_fuzzer(fuzz_study_card SOURCES ${_src}/pipeline/study_card.cpp ${_src}/pipeline/models_dir.cpp)
target_compile_definitions(fuzz_study_card PRIVATE AUGER_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
                           ${_models_dir_definitions})
auger_add_fuzzer(fuzz_model_card SOURCES ${_src}/calib/model_card.cpp ${_src}/reduced/compartment_model.cpp
                 ${_src}/reduced/ode.cpp)
auger_add_fuzzer(fuzz_discrepancy_data SOURCES ${_src}/calib/discrepancy_data.cpp)

# The DEM engine with what the conveyor case and its checkpoint need (OpenMP: clang's libomp), instrumented like
# the readers; shared by fuzz_checkpoint and fuzz_dem_case.
add_library(auger_fuzz_dem STATIC
  ${_src}/dem/checkpoint.cpp ${_src}/dem/simulation.cpp ${_src}/dem/pair_batch.cpp ${_src}/dem/neighbor_list.cpp
  ${_src}/dem/contact_model.cpp ${_src}/dem/contact_laws.cpp ${_src}/dem/contact/registry.cpp
  ${_src}/dem/particles.cpp ${_src}/dem/walls.cpp ${_src}/dem/thread_governor.cpp)
target_compile_options(auger_fuzz_dem PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(auger_fuzz_dem PUBLIC auger_fuzz_readers OpenMP::OpenMP_CXX)

# Card loaders whose source files also hold functions that need much more (campaign_card.cpp: make_evaluator and
# the whole pipeline behind it; dem_case.cpp: the run, sweep and density drivers). The targets compile the file
# with -ffunction-sections and link with lld --gc-sections so that unreached functions can be dropped
# (campaign_card.cpp links this way without the evaluators). For dem_case.cpp that is not enough (lld 14 keeps the
# run drivers), so the conveyor sources are compiled in and the three VTK writers, which need VTK, are stubs that
# abort (fuzz_vtk_stubs.cpp: the loader never writes a frame). When a loader starts to call into another source
# file the link fails: add that file here.
function(auger_add_gc_fuzzer name)
  auger_add_fuzzer(${name} ${ARGN})
  target_compile_options(${name} PRIVATE -ffunction-sections -fdata-sections)
  target_link_options(${name} PRIVATE -fuse-ld=lld -Wl,--gc-sections)
endfunction()
auger_add_gc_fuzzer(fuzz_campaign_card SOURCES ${_src}/pipeline/campaign_card.cpp ${_src}/pipeline/models_dir.cpp)
target_compile_definitions(fuzz_campaign_card PRIVATE AUGER_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
                           ${_models_dir_definitions})
auger_add_gc_fuzzer(fuzz_dem_case SOURCES ${_src}/pipeline/dem_case.cpp ${_src}/dem/conveyor.cpp
                    ${_src}/dem/conveyor_walls.cpp ${_src}/dem/conveyor_sensors.cpp ${_src}/dem/conveyor_statistics.cpp
                    ${_src}/dem/sensors.cpp ${_src}/dem/insertion.cpp ${_src}/dem/helicoid.cpp ${_src}/dem/run_record.cpp
                    ${_src}/dem/size_distribution.cpp ${_src}/io/json.cpp ${_src}/core/text.cpp ${_src}/core/quantiles.cpp
                    ${_src}/core/progress.cpp ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_vtk_stubs.cpp)
target_link_libraries(fuzz_dem_case PRIVATE auger_fuzz_dem)

# The DEM engine's checkpoint reader.
auger_add_fuzzer(fuzz_checkpoint)
target_link_libraries(fuzz_checkpoint PRIVATE auger_fuzz_dem)

add_custom_target(auger_fuzzers DEPENDS fuzz_csv fuzz_card fuzz_study_card fuzz_model_card fuzz_discrepancy_data
                  fuzz_checkpoint fuzz_campaign_card fuzz_dem_case)

# Common compile settings for every auger target.
add_library(auger_project_options INTERFACE)
target_compile_options(auger_project_options INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>
  $<$<BOOL:${AUGER_WERROR}>:-Werror>)
if(AUGER_SANITIZE)
  target_compile_options(auger_project_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(auger_project_options INTERFACE -fsanitize=address,undefined)
endif()

# auger_add_module(NAME SOURCES ... DEPS ... [PRIVATE_DEPS ...])
# Creates library auger_<NAME> with ALIAS auger::<NAME>; public headers live in include/auger/<NAME>/.
# The library is installed and exported as auger::<NAME> too (cmake/AugerInstall.cmake, global property
# AUGER_MODULES); the project's warning options stay in the build tree.
function(auger_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  set_property(GLOBAL APPEND PROPERTY AUGER_MODULES auger_${name})
  if(NOT ARG_SOURCES)
    # A module whose sources have not landed yet: header-only interface so dependants still configure.
    add_library(auger_${name} INTERFACE)
    add_library(auger::${name} ALIAS auger_${name})
    target_include_directories(auger_${name} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                       $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(auger_${name} INTERFACE ${ARG_DEPS})
    set_target_properties(auger_${name} PROPERTIES EXPORT_NAME ${name})
    return()
  endif()
  add_library(auger_${name} STATIC ${ARG_SOURCES})
  add_library(auger::${name} ALIAS auger_${name})
  target_include_directories(auger_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(auger_${name} PUBLIC ${ARG_DEPS}
                        PRIVATE $<BUILD_INTERFACE:auger_project_options> ${ARG_PRIVATE_DEPS})
  if(AUGER_SANITIZE)  # an installed sanitized library needs the sanitizer runtimes wherever it is linked
    target_link_options(auger_${name} INTERFACE $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
  endif()
  set_target_properties(auger_${name} PROPERTIES OUTPUT_NAME auger_${name} EXPORT_NAME ${name}
                                                 POSITION_INDEPENDENT_CODE ON)
endfunction()

# auger_add_test(NAME SOURCES ... DEPS ... [LABELS ...])
# A GoogleTest executable; every TEST becomes its own CTest test carrying the given labels
# (default label: unit).
function(auger_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main auger_project_options)
  target_compile_definitions(${name} PRIVATE
    AUGER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AUGER_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT})
endfunction()

# auger_glob_sources(VAR DIR): every *.cpp directly in DIR (re-globbed at build time).
function(auger_glob_sources var dir)
  file(GLOB srcs CONFIGURE_DEPENDS "${dir}/*.cpp")
  list(SORT srcs)
  set(${var} ${srcs} PARENT_SCOPE)
endfunction()

# auger_add_test_dir(PREFIX DEPS ... [LABELS ...]): one GoogleTest executable per test_*.cpp in the
# current directory, named PREFIX_<stem>.
function(auger_add_test_dir prefix)
  cmake_parse_arguments(ARG "" "TIMEOUT" "DEPS;LABELS" ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
  list(SORT tests)
  foreach(t IN LISTS tests)
    get_filename_component(stem ${t} NAME_WE)
    auger_add_test(${prefix}_${stem} SOURCES ${t} DEPS ${ARG_DEPS} LABELS ${ARG_LABELS} TIMEOUT ${ARG_TIMEOUT})
  endforeach()
endfunction()

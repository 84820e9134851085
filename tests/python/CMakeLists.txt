# Tests of the Python module (pytest), one CTest test per test_*.py, label unit: they run from the build tree
# (PYTHONPATH = build/<preset>/python) against the auger executable of the same tree (AUGER_EXE).
if(NOT TARGET auger_python)
  return()  # src/python/CMakeLists.txt said why the module is not built
endif()
execute_process(COMMAND "${AUGER_PYTHON_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE _pytest_rc OUTPUT_QUIET ERROR_QUIET)
if(NOT _pytest_rc EQUAL 0)
  message(STATUS "auger: Python module tests not registered: no pytest for ${AUGER_PYTHON_EXECUTABLE} (apt-get install python3-pytest)")
  return()
endif()
file(GLOB _tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.py")
list(SORT _tests)
foreach(t IN LISTS _tests)
  get_filename_component(stem "${t}" NAME_WE)
  string(REGEX REPLACE "^test_" "" name "${stem}")
  add_test(NAME Python.${name}
           COMMAND "${AUGER_PYTHON_EXECUTABLE}" -m pytest -q -p no:cacheprovider --rootdir "${CMAKE_CURRENT_SOURCE_DIR}" "${t}"
           WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}")
  set_tests_properties(Python.${name} PROPERTIES LABELS unit TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${AUGER_PYTHON_BUILD_DIR};AUGER_EXE=$<TARGET_FILE:auger>;AUGER_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
# The installed package (fixture of tests/install: cmake --install into build/<preset>/install-test/prefix).
if(EXISTS "${PROJECT_SOURCE_DIR}/tests/install/CMakeLists.txt")
  add_test(NAME Install.PythonModuleFromThePrefix
           COMMAND "${AUGER_PYTHON_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/installed_import.py"
                   "${PROJECT_BINARY_DIR}/install-test/prefix"
           WORKING_DIRECTORY "${PROJECT_BINARY_DIR}/install-test")
  set_tests_properties(Install.PythonModuleFromThePrefix PROPERTIES FIXTURES_REQUIRED auger_installed LABELS validation
                       TIMEOUT 120 ENVIRONMENT "PYTHONPATH=;PYTHONDONTWRITEBYTECODE=1")
endif()

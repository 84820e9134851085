# python: the `auger` Python package (docs/python.md): the pybind11 extension `auger._auger` (a file per area) and the
# pure-Python wrapper in auger/ that converts pandas DataFrames and NumPy arrays. Built into
# ${PROJECT_BINARY_DIR}/python/auger, so that PYTHONPATH=build/<preset>/python imports it from the build tree.
#
# The interpreter: the first python3 on PATH that imports numpy and pandas (a pyenv or virtualenv python3 without them
# is passed over); -DAUGER_PYTHON_EXECUTABLE=... chooses another.
if(AUGER_SANITIZE)
  message(STATUS "auger: Python module not built with AUGER_SANITIZE (python would need the ASan runtime preloaded)")
  return()
endif()
function(auger_python_has_numpy_pandas result candidate)
  execute_process(COMMAND "${candidate}" -c "import numpy, pandas" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    set(${result} FALSE PARENT_SCOPE)
  endif()
endfunction()
find_program(AUGER_PYTHON_EXECUTABLE NAMES python3 NAMES_PER_DIR VALIDATOR auger_python_has_numpy_pandas
             DOC "Python interpreter the module is built for (needs numpy and pandas)")
set(_usable TRUE)
if(AUGER_PYTHON_EXECUTABLE)  # also when given on the command line, which find_program does not validate
  auger_python_has_numpy_pandas(_usable "${AUGER_PYTHON_EXECUTABLE}")
endif()
if(NOT AUGER_PYTHON_EXECUTABLE OR NOT _usable)
  message(STATUS "auger: Python module not built: no python3 with numpy and pandas (apt-get install python3-numpy python3-pandas)")
  return()
endif()
set(Python3_EXECUTABLE "${AUGER_PYTHON_EXECUTABLE}")
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_Development.Module_FOUND OR NOT pybind11_FOUND)
  message(STATUS "auger: Python module not built: needs pybind11 and the headers of ${AUGER_PYTHON_EXECUTABLE} "
                 "(apt-get install pybind11-dev python3-dev)")
  return()
endif()
message(STATUS "auger: Python module for ${AUGER_PYTHON_EXECUTABLE} (Python ${Python3_VERSION}, pybind11 ${pybind11_VERSION})")

set(AUGER_PYTHON_BUILD_DIR "${PROJECT_BINARY_DIR}/python" PARENT_SCOPE)
set(_package_dir "${PROJECT_BINARY_DIR}/python/auger")
pybind11_add_module(auger_python MODULE NO_EXTRAS
  module.cpp errors.cpp reduced.cpp doe_rsm.cpp discrepancy.cpp dem_records.cpp)
target_link_libraries(auger_python PRIVATE auger::pipeline auger::calib auger::stats auger::reduced auger::io auger::core
                                           auger_project_options)
set_target_properties(auger_python PROPERTIES OUTPUT_NAME _auger LIBRARY_OUTPUT_DIRECTORY "${_package_dir}"
                                              CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# The pure-Python part, copied beside the extension at build time.
file(GLOB _py_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/auger/*.py")
set(_py_outputs)
foreach(src IN LISTS _py_sources)
  get_filename_component(name "${src}" NAME)
  add_custom_command(OUTPUT "${_package_dir}/${name}" COMMAND ${CMAKE_COMMAND} -E copy "${src}" "${_package_dir}/${name}"
                     DEPENDS "${src}" VERBATIM)
  list(APPEND _py_outputs "${_package_dir}/${name}")
endforeach()
add_custom_target(auger_python_sources ALL DEPENDS ${_py_outputs})
add_dependencies(auger_python auger_python_sources)

# cmake --install: PREFIX/lib/python3/dist-packages/auger (Debian's path for modules of /usr/bin/python3 under
# /usr; for another prefix add PREFIX/lib/python3/dist-packages to PYTHONPATH). Component `python`, not in the .debs.
set(AUGER_INSTALL_PYTHONDIR "lib/python3/dist-packages" CACHE STRING "Install directory of the auger Python package")
install(TARGETS auger_python LIBRARY DESTINATION "${AUGER_INSTALL_PYTHONDIR}/auger" COMPONENT python)
install(FILES ${_py_sources} DESTINATION "${AUGER_INSTALL_PYTHONDIR}/auger" COMPONENT python)

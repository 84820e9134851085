# cmake -DBUILD_DIR=... -DWORK=... -P install_prefix.cmake: installs the build tree into WORK/prefix (made afresh)
# with `cmake --install` and checks that each part of the layout of docs/install.md is there.
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${WORK}/prefix"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${WORK}/prefix failed (${rc}):\n${out}\n${err}")
endif()
foreach(f bin/auger share/auger/models/studies/wheat_flour_reference/study.toml
          share/auger/models/reduced/wheat_flour_dem.toml share/doc/auger/README.md share/doc/auger/install.md
          include/auger/core/error.hpp include/auger/stats/distributions.hpp)
  if(NOT EXISTS "${WORK}/prefix/${f}")
    message(FATAL_ERROR "cmake --install did not install ${f} under ${WORK}/prefix")
  endif()
endforeach()
foreach(f augerConfig.cmake augerConfigVersion.cmake augerTargets.cmake FindLibCSV.cmake libauger_core.a libauger_pipeline.a)
  file(GLOB_RECURSE found "${WORK}/prefix/${f}")
  if(NOT found)
    message(FATAL_ERROR "cmake --install did not install ${f} under ${WORK}/prefix")
  endif()
endforeach()

# cmake -DWORK=... -DCONSUMER_SOURCE=... -DGENERATOR=... -DCXX=... -DCC=... -P consumer.cmake: configures, builds
# and runs the downstream project CONSUMER_SOURCE against the prefix WORK/prefix (install_prefix.cmake) with
# find_package(auger); the package must come from that prefix.
set(build "${WORK}/consumer-build")
file(REMOVE_RECURSE "${build}")
execute_process(COMMAND "${CMAKE_COMMAND}" -S "${CONSUMER_SOURCE}" -B "${build}" -G "${GENERATOR}"
                        "-DCMAKE_PREFIX_PATH=${WORK}/prefix" "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_C_COMPILER=${CC}"
                        -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed (${rc}):\n${out}\n${err}")
endif()
file(STRINGS "${build}/CMakeCache.txt" auger_dir REGEX "^auger_DIR:")
string(FIND "${auger_dir}" "${WORK}/prefix/" at)
if(NOT at GREATER -1)
  message(FATAL_ERROR "find_package(auger) did not use the installed prefix ${WORK}/prefix: ${auger_dir}")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" --build "${build}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND "${build}/consumer" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer failed (${rc}):\n${out}\n${err}")
endif()
message(STATUS "${out}")

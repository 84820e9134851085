# cmake -DWORK=... -P relocated_study.cmake: copies the installed prefix WORK/prefix to a fresh directory outside
# the build tree, runs the copy's `bin/auger study --reanalysis-only` from there with AUGER_MODELS_DIR unset and
# checks the report. Then, with the copy's share/auger/models moved aside, auger must fail and name the places it
# searched: so the report came from the copy's cards, and neither the build tree's nor the source tree's were used.
set(tmp "$ENV{TMPDIR}")
if(NOT tmp)
  set(tmp "/tmp")
endif()
string(RANDOM LENGTH 8 tag)
set(copy "${tmp}/auger-relocated-${tag}")
file(REMOVE_RECURSE "${copy}")
file(MAKE_DIRECTORY "${copy}")
file(COPY "${WORK}/prefix/" DESTINATION "${copy}/opt-auger")
set(auger "${copy}/opt-auger/bin/auger")

execute_process(COMMAND "${CMAKE_COMMAND}" -E env --unset=AUGER_MODELS_DIR "${auger}" study --reanalysis-only
                        --out "${copy}/report"
                WORKING_DIRECTORY "${copy}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS "${copy}/report/summary.md" OR NOT EXISTS "${copy}/report/study.json")
  file(REMOVE_RECURSE "${copy}")
  message(FATAL_ERROR "the relocated auger study --reanalysis-only failed (${rc}) or wrote no report:\n${out}\n${err}")
endif()

file(RENAME "${copy}/opt-auger/share/auger/models" "${copy}/models-aside")
execute_process(COMMAND "${CMAKE_COMMAND}" -E env --unset=AUGER_MODELS_DIR "${auger}" study --reanalysis-only
                        --out "${copy}/report2"
                WORKING_DIRECTORY "${copy}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "no directory of model cards found" said)
string(FIND "${err}" "${copy}/opt-auger/share/auger/models" named)
file(REMOVE_RECURSE "${copy}")
if(NOT rc EQUAL 2 OR said EQUAL -1 OR named EQUAL -1)
  message(FATAL_ERROR "without its share/auger/models the relocated auger should fail with exit code 2 naming the "
                      "places searched; it exited ${rc}:\n${out}\n${err}")
endif()

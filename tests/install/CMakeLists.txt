# Installation (docs/install.md): `cmake --install` into a scratch prefix of the build tree (fixture), a downstream
# project built against it with find_package(auger), and the installed executable run from a copy of the prefix.
set(_auger_install_work "${PROJECT_BINARY_DIR}/install-test")
add_test(NAME Install.PrefixHasTheLayout
         COMMAND "${CMAKE_COMMAND}" "-DBUILD_DIR=${PROJECT_BINARY_DIR}" "-DWORK=${_auger_install_work}"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/install_prefix.cmake")
add_test(NAME Install.ConsumerFindsThePackage
         COMMAND "${CMAKE_COMMAND}" "-DWORK=${_auger_install_work}" "-DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer"
                 "-DGENERATOR=${CMAKE_GENERATOR}" "-DCXX=${CMAKE_CXX_COMPILER}" "-DCC=${CMAKE_C_COMPILER}"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer.cmake")
add_test(NAME Install.RelocatedPrefixRunsTheStudy
         COMMAND "${CMAKE_COMMAND}" "-DWORK=${_auger_install_work}" -P "${CMAKE_CURRENT_SOURCE_DIR}/relocated_study.cmake")
set_tests_properties(Install.PrefixHasTheLayout PROPERTIES FIXTURES_SETUP auger_installed LABELS validation TIMEOUT 300)
set_tests_properties(Install.ConsumerFindsThePackage Install.RelocatedPrefixRunsTheStudy PROPERTIES
                     FIXTURES_REQUIRED auger_installed LABELS validation TIMEOUT 300)
# cpack -G DEB and the auger package's Depends against the libraries the executable links (tests/install/deb_depends.sh).
add_test(NAME Install.DebDependsOnTheLinkedLibraries
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/deb_depends.sh" "${PROJECT_BINARY_DIR}" "${PROJECT_BINARY_DIR}/deb-test")
set_tests_properties(Install.DebDependsOnTheLinkedLibraries PROPERTIES LABELS validation TIMEOUT 300)

# cmake --install: the `auger` executable, the model cards, the docs, the public headers and the static libraries
# with an exported CMake package, so that a downstream project can `find_package(auger)` and link auger::<module>.
# Layout (GNUInstallDirs, relative to the prefix; docs/install.md):
#   bin/auger                      finds its cards at ../share/auger/models (src/pipeline/models_dir.cpp)
#   share/auger/models/            the model cards (models/)
#   share/doc/auger/               README.md and docs/
#   include/auger/<module>/        public headers
#   lib/<multiarch>/libauger_<module>.a, lib/<multiarch>/cmake/auger/  libraries and the package's config files
include(CMakePackageConfigHelpers)

set(AUGER_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/auger")
get_property(_auger_modules GLOBAL PROPERTY AUGER_MODULES)

install(TARGETS auger RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT runtime)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/models/" DESTINATION "${AUGER_INSTALL_MODELSDIR}" COMPONENT runtime)
install(FILES "${PROJECT_SOURCE_DIR}/README.md" DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT runtime)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/docs/" DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT runtime)

install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/auger" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" COMPONENT development)
install(TARGETS ${_auger_modules} EXPORT augerTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development
        INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(EXPORT augerTargets NAMESPACE auger:: FILE augerTargets.cmake DESTINATION "${AUGER_INSTALL_CMAKEDIR}"
        COMPONENT development)

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/augerConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/augerConfig.cmake" INSTALL_DESTINATION "${AUGER_INSTALL_CMAKEDIR}")
# 0.x: a minor version may break the interface, so only the same minor version is compatible.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/augerConfigVersion.cmake" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/augerConfig.cmake" "${PROJECT_BINARY_DIR}/augerConfigVersion.cmake"
              "${PROJECT_SOURCE_DIR}/cmake/FindLibCSV.cmake"  # libcsv-dev ships no CMake config
        DESTINATION "${AUGER_INSTALL_CMAKEDIR}" COMPONENT development)

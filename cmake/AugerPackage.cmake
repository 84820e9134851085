# CPack: `cpack -G DEB` in the build tree makes two Debian packages of the install rules (cmake/AugerInstall.cmake),
# prefix /usr (docs/install.md):
#   auger      the executable, the model cards and the docs (install component `runtime`);
#   auger-dev  the headers, static libraries and CMake package (component `development`).
# auger's Depends are computed by dpkg-shlibdeps from the executable's shared libraries (Debian's own rule: the
# shlibs/symbols files of the packages that ship each library, with their minimum versions), so the list follows
# what the binary links (VTK, SUNDIALS, GSL, libcsv, toml++, OpenMPI, libgomp, libstdc++, ...). The programs auger
# starts rather than links go into Recommends: without them the study still runs, without charts (gnuplot) or
# snapshots (Xvfb with Mesa's llvmpipe). auger-dev depends on the -dev packages whose CMake packages
# augerConfig.cmake finds (cmake/augerConfig.cmake.in).
set(CPACK_PACKAGE_NAME auger)
set(CPACK_PACKAGE_VENDOR "auger developers")
set(CPACK_PACKAGE_CONTACT "auger developers <auger@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_COMPONENTS_ALL runtime development)

set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME auger)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "gnuplot-nox, xvfb, libgl1-mesa-dri")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME auger-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
    "auger (= ${PROJECT_VERSION}), libeigen3-dev (>= 3.4), nlohmann-json3-dev (>= 3.10), libtomlplusplus-dev (>= 3), libcsv-dev, libvtk9-dev, libgsl-dev, libsundials-dev (>= 6), libopenmpi-dev, cmake (>= 3.25)")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "the auger executable, its model cards and documentation")
set(CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION "auger's headers, static libraries and CMake package (find_package(auger))")
include(CPack)

# Unit tests: one directory per module, one executable per test_*.cpp (see cmake/AugerHelpers.cmake).
foreach(module core io stats dem reduced calib lammps pipeline cli install python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
if(AUGER_FUZZ)
  add_subdirectory(fuzz)
endif()

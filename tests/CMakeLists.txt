# one test binary per module; a module's folder under tests/ holds its own CMakeLists.txt
foreach(module core nn sim bullet policies replay detector baselines bench python fuzz chaos mpi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

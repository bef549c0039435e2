# one benchmark binary per module; each file here is bench_<module>.cc
foreach(module core nn sim policies replay detector baselines bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

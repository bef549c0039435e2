# The headers nearly every test file includes (gtest, gmock, Eigen, nlohmann/json and the standard
# library's), parsed once into a precompiled header instead of in each of the ~75 test files: a
# third of the suite's compile time (CI build, AMD Zen 5). fdb_test_pch(TARGET) gives a test
# binary the shared one; fdb_test_pch(TARGET OWN) a copy of its own, for binaries built without
# OpenMP (Eigen's headers read _OPENMP, so the two kinds cannot share one).
set(FDB_TEST_PCH_HEADERS <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp>
    <algorithm> <cmath> <filesystem> <fstream> <functional> <map> <set> <sstream> <string> <vector>)
# its host is an executable (a main() alone), so that it is compiled as the test binaries are (-fPIE)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cc "int main() { return 0; }  // hosts the tests' shared precompiled header\n")
add_executable(fdb_test_pch ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cc)
target_link_libraries(fdb_test_pch PRIVATE fdb::nn GTest::gtest GTest::gmock nlohmann_json::nlohmann_json)
target_precompile_headers(fdb_test_pch PRIVATE ${FDB_TEST_PCH_HEADERS})
function(fdb_test_pch target)
  if(ARGN STREQUAL "OWN")
    target_precompile_headers(${target} PRIVATE ${FDB_TEST_PCH_HEADERS})
  else()
    target_precompile_headers(${target} REUSE_FROM fdb_test_pch)
  endif()
endfunction()

# one test binary per module; a module's folder under tests/ holds its own CMakeLists.txt
foreach(module core nn sim bullet policies replay detector baselines bench python fuzz chaos mpi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

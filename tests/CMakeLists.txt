# Test binaries compile in unity batches of 4 files (each batch parses gtest, gmock, Eigen and
# nlohmann/json once and instantiates their templates once: the tests' compile CPU in the CI
# build went from 477 to 332 s, AMD Zen 5; under the sanitizers, where code generation dominates,
# it stayed the same) on top of one precompiled header of those headers (alone it saved about
# 1 %). fdb_test_pch(TARGET) gives a test binary both with the shared header;
# fdb_test_pch(TARGET PLAIN) with the shared header of the binaries built without OpenMP (Eigen's
# headers read _OPENMP and -fopenmp defines _REENTRANT, so the two kinds cannot share one: GCC
# ignores a header built the other way, with a -Winvalid-pch warning); fdb_test_pch(TARGET NONE)
# unity batches only. Helpers that test files share live in the modules' test_util.h (a batch is one
# translation unit: two files' same-named helpers in anonymous namespaces would collide).
set(FDB_TEST_PCH_HEADERS <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp>
    <algorithm> <cmath> <filesystem> <fstream> <functional> <map> <set> <sstream> <string> <vector>)
# the shared header's host is an executable (a main() alone), compiled as test binaries are (-fPIE)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cc "int main() { return 0; }  // hosts the tests' shared precompiled header\n")
add_executable(fdb_test_pch ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cc)
target_link_libraries(fdb_test_pch PRIVATE fdb::nn GTest::gtest GTest::gmock nlohmann_json::nlohmann_json)
target_precompile_headers(fdb_test_pch PRIVATE ${FDB_TEST_PCH_HEADERS})
add_executable(fdb_test_pch_plain ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cc)
target_link_libraries(fdb_test_pch_plain PRIVATE fdb::core GTest::gtest GTest::gmock nlohmann_json::nlohmann_json)
target_precompile_headers(fdb_test_pch_plain PRIVATE ${FDB_TEST_PCH_HEADERS})
function(fdb_test_pch target)
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
  if(ARGN STREQUAL "PLAIN")
    target_precompile_headers(${target} REUSE_FROM fdb_test_pch_plain)
  elseif(NOT ARGN STREQUAL "NONE")
    target_precompile_headers(${target} REUSE_FROM fdb_test_pch)
  endif()
endfunction()

# one test binary per module; a module's folder under tests/ holds its own CMakeLists.txt
foreach(module core nn sim bullet policies replay detector baselines bench python fuzz chaos mpi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

cmake_minimum_required(VERSION 3.25)
project(fdbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FDB_BUILD_TESTS "Build the test suite" ON)
option(FDB_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(FDB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FDB_FUZZ "libFuzzer targets under ASan + UBSan (clang; tests/fuzz, scripts/fuzz.sh)" OFF)
option(FDB_BUILD_PYTHON "Build the fdbench Python module (needs pybind11-dev)" ON)
option(FDB_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)

add_compile_options(-Wall -Wextra)
if(FDB_NATIVE AND NOT FDB_SANITIZE)
  # AVX-512 matters for the hand-written networks in nn/. GCC 12 reports a false
  # -Wmaybe-uninitialized inside avx512fintrin.h when Eigen's packet code is inlined with
  # -march=native; that diagnostic alone is silenced for native builds.
  add_compile_options(-march=native)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
if(FDB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FDB_FUZZ needs clang: CC=clang CXX=clang++ cmake -DFDB_FUZZ=ON (scripts/fuzz.sh)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FDB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # a sanitizer build targets x86-64-v3 (AVX2 + FMA) where the build machine has it and
  # FDB_NATIVE is on, so it runs nn/'s AVX2 kernels instead of the SSE2 ones (a generic Release
  # build took about ten times as long as the native one over the tiny paper) and the long
  # tests finish under ASan (docs/reliability.md). -DFDB_NATIVE=OFF keeps a generic x86-64
  # sanitizer build.
  if(FDB_NATIVE)
    include(CheckCXXSourceRuns)
    check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\") ? 0 : 1; }"
      FDB_HOST_HAS_X86_64_V3)
    if(FDB_HOST_HAS_X86_64_V3)
      add_compile_options(-march=x86-64-v3)
    endif()
  endif()
endif()

# where the binaries find assets/ at run time (overridable with FDB_ASSETS)
set(FDB_SOURCE_ASSETS "${CMAKE_CURRENT_SOURCE_DIR}/assets")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

# the commit for provenance blocks, refreshed on every build (cmake/git_version.cmake)
add_custom_target(fdb_git_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/fdb_git_version.h
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/fdb_git_version.h
  COMMENT "provenance: git commit")

if(FDB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # tests with their own timeout get 10 times as long under the sanitizers (the tiny paper run
  # and the tiny policy's training run about 10 times slower there): fdb_timeout(VAR SECONDS)
  if(FDB_SANITIZE)
    set(FDB_TIMEOUT_SCALE 10)
  else()
    set(FDB_TIMEOUT_SCALE 1)
  endif()
  function(fdb_timeout var seconds)
    math(EXPR t "${seconds} * ${FDB_TIMEOUT_SCALE}")
    set(${var} ${t} PARENT_SCOPE)
  endfunction()
endif()
if(FDB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# modules in dependency order (DESIGN.md); each folder holds its own CMakeLists.txt
foreach(module core nn sim policies detector baselines bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(FDB_BUILD_PYTHON AND NOT FDB_SANITIZE AND NOT FDB_FUZZ)
  add_subdirectory(python)
endif()

if(FDB_BUILD_TESTS)
  add_subdirectory(tests)
elseif(FDB_FUZZ)
  add_subdirectory(tests/fuzz)  # the libFuzzer binaries without the test suite
endif()
if(FDB_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# install rules and the CMake package config (find_package(fdbench)), when present
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/install.cmake)
  include(cmake/install.cmake)
endif()

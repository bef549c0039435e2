# fdb::core: the shared vocabulary (DESIGN.md, "core").
add_library(fdb_core STATIC
  dataset.cc
  dir_lock.cc
  episode.cc
  error.cc
  files.cc
  framed.cc
  npy.cc
  progress.cc
  random.cc
  thread_pool.cc
)
add_library(fdb::core ALIAS fdb_core)
target_include_directories(fdb_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(fdb_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
# Determinism across thread counts (STYLE.md / the brief): Eigen's default GEMM blocking picks a
# smaller depth block kc when it runs on several threads, which changes the order of the sums
# and so the last bits of every product. Fixed blocking sizes give the same kc (and bits) on any
# number of threads. kc = 960 is close to what Eigen's single-thread heuristic picks for the long
# products here (dWx over thousands of windows); measured on this machine it is also faster on two
# threads than Eigen's multi-thread cap of 320 (bench_nn: 4096-input LSTM step 570 vs 616 ms,
# 1024 GEMM 271 vs 223 GFLOP/s). M / N bound the panels as the heuristic does for these shapes.
# Every translation unit that instantiates Eigen's products must see the same values, so they
# travel with fdb::core (and its installed package).
set(FDB_GEMM_KC 960 CACHE STRING "Depth block of Eigen's GEMMs (same on every thread count)")
target_compile_definitions(fdb_core PUBLIC
  EIGEN_TEST_SPECIFIC_BLOCKING_SIZES=1
  EIGEN_TEST_SPECIFIC_BLOCKING_SIZE_K=${FDB_GEMM_KC}
  EIGEN_TEST_SPECIFIC_BLOCKING_SIZE_M=1024
  EIGEN_TEST_SPECIFIC_BLOCKING_SIZE_N=256)
target_compile_features(fdb_core PUBLIC cxx_std_20)

# fdb::core: the shared vocabulary (DESIGN.md, "core").
add_library(fdb_core STATIC
  dataset.cc
  episode.cc
  error.cc
  files.cc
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
# number of threads; 320 is the depth Eigen itself uses with threads, M / N bound the panels to
# what its single-thread heuristic picks for this project's shapes. Every translation unit that
# instantiates Eigen's products must see the same values, so they travel with fdb::core.
target_compile_definitions(fdb_core PUBLIC
  EIGEN_TEST_SPECIFIC_BLOCKING_SIZES=1
  EIGEN_TEST_SPECIFIC_BLOCKING_SIZE_K=320
  EIGEN_TEST_SPECIFIC_BLOCKING_SIZE_M=1024
  EIGEN_TEST_SPECIFIC_BLOCKING_SIZE_N=256)
target_compile_features(fdb_core PUBLIC cxx_std_20)

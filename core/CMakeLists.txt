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
target_compile_features(fdb_core PUBLIC cxx_std_20)

# fdb::baselines: every comparison method of the paper as a detector::FailureScorer, in one
# registry (DESIGN.md, "baselines"; docs/baselines.md).
add_library(fdb_baselines STATIC
  common.cc
  embedding_distance.cc
  learned_ood.cc
  registry.cc
  safe.cc
  sampling.cc
  token.cc
)
add_library(fdb::baselines ALIAS fdb_baselines)
set_target_properties(fdb_baselines PROPERTIES EXPORT_NAME baselines)
target_include_directories(fdb_baselines PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(fdb_baselines PUBLIC fdb::detector fdb::nn fdb::core nlohmann_json::nlohmann_json)

# fdb::detector: Hide-and-Seek, the FailureScorer interface, thresholds, metrics and the
# streaming Monitor (DESIGN.md, "detector").
add_library(fdb_detector STATIC
  conformal.cc
  field_metrics.cc
  hide_and_seek.cc
  metrics.cc
  monitor.cc
  scorer.cc
  synthetic.cc
)
add_library(fdb::detector ALIAS fdb_detector)
set_target_properties(fdb_detector PROPERTIES EXPORT_NAME detector)
target_include_directories(fdb_detector PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(fdb_detector PUBLIC fdb::nn fdb::core nlohmann_json::nlohmann_json)

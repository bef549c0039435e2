add_executable(detector_test
  conformal_test.cc
  field_metrics_test.cc
  hide_and_seek_test.cc
  metrics_test.cc
  monitor_test.cc
  synthetic_validation_test.cc
)
target_link_libraries(detector_test PRIVATE fdb::detector GTest::gtest_main)
fdb_test_pch(detector_test)
gtest_discover_tests(detector_test DISCOVERY_TIMEOUT 60)

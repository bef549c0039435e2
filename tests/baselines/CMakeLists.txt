add_executable(baselines_test
  embedding_distance_test.cc
  registry_test.cc
  safe_test.cc
  sampling_test.cc
  token_test.cc
)
target_link_libraries(baselines_test PRIVATE fdb::baselines GTest::gtest_main)
fdb_test_pch(baselines_test)
gtest_discover_tests(baselines_test TEST_PREFIX "baselines." DISCOVERY_TIMEOUT 60)

add_executable(policies_test learned_test.cc)
target_link_libraries(policies_test PRIVATE fdb::policy_registry fdb::learned GTest::gtest_main)
fdb_test_pch(policies_test)
gtest_discover_tests(policies_test DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "FDB_ASSETS=${FDB_SOURCE_ASSETS}")

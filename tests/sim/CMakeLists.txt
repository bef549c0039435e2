add_executable(sim_test
  fixture.cc world_test.cc controller_test.cc task_test.cc render_test.cc)
target_link_libraries(sim_test PRIVATE fdb::sim GTest::gtest_main GTest::gmock)
gtest_discover_tests(sim_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "FDB_ASSETS=${FDB_SOURCE_ASSETS}")

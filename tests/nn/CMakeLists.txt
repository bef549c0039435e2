add_executable(nn_test nn_test.cc layers_test.cc heads_test.cc)
target_link_libraries(nn_test PRIVATE fdb::nn GTest::gtest_main)
fdb_test_pch(nn_test)
gtest_discover_tests(nn_test DISCOVERY_TIMEOUT 60)

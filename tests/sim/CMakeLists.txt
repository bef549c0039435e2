file(GLOB FDB_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(sim_test fixture.cc ${FDB_SIM_TESTS})
target_link_libraries(sim_test PRIVATE fdb::sim GTest::gtest_main GTest::gmock)
gtest_discover_tests(sim_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "FDB_ASSETS=${FDB_SOURCE_ASSETS}")

add_executable(bullet_test xarm_test.cc cube_test.cc seam_test.cc engine_shift_test.cc)
target_link_libraries(bullet_test PRIVATE fdb::sim fdb::policies GTest::gmock GTest::gtest_main)
fdb_test_pch(bullet_test PLAIN)  # built without OpenMP
gtest_discover_tests(bullet_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "FDB_ASSETS=${FDB_SOURCE_ASSETS}")
target_compile_options(bullet_test PRIVATE -Wno-missing-field-initializers)

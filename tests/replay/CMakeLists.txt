# replay_test: the replay adapter, and the converter (scripts/convert_safe.py) driven through
# $FDB_PYTHON or /usr/bin/python3 on inputs that tests/replay/make_inputs.py writes
add_executable(replay_test replay_test.cc)
target_link_libraries(replay_test PRIVATE fdb::replay GTest::gtest GTest::gmock GTest::gtest_main)
fdb_test_pch(replay_test NONE)  # one file, built without OpenMP
target_compile_definitions(replay_test PRIVATE FDB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(replay_test TEST_PREFIX "replay." DISCOVERY_TIMEOUT 60)

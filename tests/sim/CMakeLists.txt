# the video test decodes what it wrote with OpenCV
find_package(OpenCV REQUIRED COMPONENTS core videoio)
file(GLOB FDB_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(sim_test fixture.cc ${FDB_SIM_TESTS})
target_link_libraries(sim_test PRIVATE fdb::sim GTest::gtest_main GTest::gmock ${OpenCV_LIBS})
target_include_directories(sim_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
fdb_test_pch(sim_test PLAIN)  # fdb::sim is built without OpenMP
gtest_discover_tests(sim_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "FDB_ASSETS=${FDB_SOURCE_ASSETS}")

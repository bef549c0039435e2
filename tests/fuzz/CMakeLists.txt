# Fuzz targets (issue 21; docs/reliability.md). Every build compiles the targets into the replay
# test, which feeds them the committed corpora and regressions; -DFDB_FUZZ=ON (clang, ASan +
# UBSan; scripts/fuzz.sh) also builds one libFuzzer binary per target.
add_library(fdb_fuzz_targets STATIC targets.cc)
target_link_libraries(fdb_fuzz_targets PUBLIC fdb::bench)
target_include_directories(fdb_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(fuzz_seeds fuzz_seeds.cc)
target_link_libraries(fuzz_seeds PRIVATE fdb_fuzz_targets)

if(FDB_BUILD_TESTS)
  add_executable(fuzz_replay_test replay_test.cc)
  target_link_libraries(fuzz_replay_test PRIVATE fdb_fuzz_targets GTest::gtest_main)
  target_compile_definitions(fuzz_replay_test PRIVATE FDB_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  fdb_timeout(fuzz_timeout 600)
  gtest_discover_tests(fuzz_replay_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "FDB_ASSETS=${FDB_SOURCE_ASSETS}" TIMEOUT ${fuzz_timeout})
endif()

if(FDB_FUZZ)
  foreach(t npy manifest init-states detector hns-checkpoint policy-file score-csv score-export table-json cli)
    string(REPLACE "-" "_" _n ${t})
    add_executable(fuzz_${_n} fuzz_main.cc)
    target_compile_definitions(fuzz_${_n} PRIVATE FDB_FUZZ_TARGET="${t}")
    target_link_libraries(fuzz_${_n} PRIVATE fdb_fuzz_targets)
    target_link_options(fuzz_${_n} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# fdb::replay: the replay adapter for exported real-VLA rollouts (issue 7). It needs only core,
# so it builds without the simulator.
add_library(fdb_replay STATIC replay.cc)
add_library(fdb::replay ALIAS fdb_replay)
target_include_directories(fdb_replay PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(fdb_replay PUBLIC fdb::core)

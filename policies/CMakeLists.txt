add_library(fdb_policies STATIC embedding.cc scripted.cc registry.cc)
add_library(fdb::policies ALIAS fdb_policies)
target_include_directories(fdb_policies PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(fdb_policies PUBLIC fdb::sim fdb::core Eigen3::Eigen)
# the replay adapter for exported real-VLA rollouts (issue 7) lives in its own target
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/replay/CMakeLists.txt)
  add_subdirectory(replay)
endif()

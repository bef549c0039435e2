# one file per skill controller; skills/skills.cc maps each sim::Skill to its controller
file(GLOB FDB_SKILL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/skills/*.cc)
# the stochastic stand-ins of issue 3 (docs/policies.md)
set(FDB_STANDIN_SOURCES standins/competence.cc standins/openvla.cc standins/pi0.cc)
add_library(fdb_policies STATIC embedding.cc scripted.cc ${FDB_SKILL_SOURCES}
            ${FDB_STANDIN_SOURCES})
add_library(fdb::policies ALIAS fdb_policies)
target_include_directories(fdb_policies PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(fdb_policies PUBLIC fdb::sim fdb::core Eigen3::Eigen)
# the replay adapter for exported real-VLA rollouts (issue 7) lives in its own target
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/replay/CMakeLists.txt)
  add_subdirectory(replay)
endif()
# the learned behaviour-cloned policies (issue 15) live in their own target on nn/
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/learned/CMakeLists.txt)
  add_subdirectory(learned)
endif()
# the registry of every policy spans fdb::policies and fdb::learned (policies/registry.h)
add_library(fdb_policy_registry STATIC registry.cc)
add_library(fdb::policy_registry ALIAS fdb_policy_registry)
target_include_directories(fdb_policy_registry PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(fdb_policy_registry PUBLIC fdb::learned fdb::policies fdb::sim fdb::core)

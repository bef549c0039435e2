# the learned VLA-like policies (behaviour cloning on nn/): network, policy files, trainer
add_library(fdb_learned STATIC inputs.cc learned_policy.cc model.cc policy_file.cc train.cc)
add_library(fdb::learned ALIAS fdb_learned)
target_include_directories(fdb_learned PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(fdb_learned PUBLIC fdb::policies fdb::nn fdb::core)

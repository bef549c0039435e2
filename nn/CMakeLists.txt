# fdb::nn: small dense networks with hand-written forward and backward passes (DESIGN.md, "nn").
add_library(fdb_nn STATIC
  action_codec.cc
  adamw.cc
  conv.cc
  dense.cc
  gemm.cc
  gradcheck.cc
  gru.cc
  heads.cc
  layers.cc
  lstm.cc
  params.cc
  threads.cc
  transformer.cc
)
add_library(fdb::nn ALIAS fdb_nn)
set_target_properties(fdb_nn PROPERTIES EXPORT_NAME nn)
target_include_directories(fdb_nn PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(fdb_nn PUBLIC fdb::core Eigen3::Eigen)
# Eigen parallelises its GEMMs through OpenMP (nn::SetThreads); without it everything is serial
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(fdb_nn PUBLIC OpenMP::OpenMP_CXX)
endif()
# Eigen's alignment (and so the layout of its types) depends on the ISA flags: code that links
# these libraries must be compiled with the same ones, so they travel with the target.
if(FDB_NATIVE AND NOT FDB_SANITIZE)
  target_compile_options(fdb_nn INTERFACE -march=native)
endif()

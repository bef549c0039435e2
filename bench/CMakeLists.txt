# plot.cc reads rollout videos and composes episode strips with OpenCV
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
# fdbench export --format libero-hdf5 (Debian's libhdf5-dev)
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(fdb_bench STATIC rollout.cc collect.cc closed_loop.cc merge.cc plan.cc latent.cc demos.cc train_policy_cli.cc provenance.cc cli.cc cluster.cc work_items.cc
  table.cc plot.cc report.cc protocol.cc experiment.cc score_files.cc export_hdf5.cc paper.cc)
add_library(fdb::bench ALIAS fdb_bench)
target_include_directories(fdb_bench PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
add_dependencies(fdb_bench fdb_git_version)
target_include_directories(fdb_bench PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(fdb_bench PUBLIC fdb::policy_registry fdb::learned fdb::baselines fdb::detector fdb::replay fdb::policies fdb::sim fdb::core PRIVATE ${OpenCV_LIBS} HDF5::HDF5)
target_include_directories(fdb_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(fdbench main.cc)
target_link_libraries(fdbench PRIVATE fdb::bench)
set_target_properties(fdbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# the pipeline over MPI ranks (bench/cluster.h): Debian's libopenmpi-dev, when present
option(FDB_MPI "Build the MPI work distribution when MPI is found" ON)
if(FDB_MPI)
  find_package(MPI COMPONENTS C)
endif()
if(FDB_MPI AND MPI_C_FOUND)
  target_compile_definitions(fdb_bench PRIVATE FDB_HAVE_MPI=1)
  target_link_libraries(fdb_bench PRIVATE MPI::MPI_C)
  message(STATUS "fdbench: MPI ${MPI_C_VERSION} (mpirun -n R fdbench paper|eval|collect)")
else()
  message(STATUS "fdbench: built without MPI")
endif()

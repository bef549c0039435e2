# Debian's mujoco CMake package names a qhull include folder that only libqhull-dev creates;
# the library itself needs nothing beyond its own header and shared object.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
# the second platform (issue 17, sim/bullet/): the xArm 6 on Bullet's Featherstone multibodies,
# from Debian's double-precision build through pkg-config (its BulletConfig.cmake has relative
# paths); it lives in fdb::sim so that the suites' registry and the engine seam see both engines
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# videos: FFmpeg's MP4 muxer and libx264 directly (sim/video.cc says why not OpenCV's writer)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil)

# one source file per task (STYLE.md 1): a new task's file is picked up by the glob, and
# one line in its suite's registry.cc lists it
file(GLOB FDB_TASK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tasks/*/*.cc)
add_library(fdb_sim STATIC
  world.cc controller.cc scene.cc task.cc predicates.cc env.cc init_states.cc registry.cc failure.cc
  render.cc video.cc
  bullet/xarm.cc bullet/xarm_env.cc bullet/cube_tasks.cc bullet/kitchen_tasks.cc bullet/spec_mujoco.cc
  ${FDB_TASK_SOURCES})
add_library(fdb::sim ALIAS fdb_sim)
target_include_directories(fdb_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_definitions(fdb_sim PRIVATE FDB_SOURCE_ASSETS="${FDB_SOURCE_ASSETS}")
target_link_libraries(fdb_sim PUBLIC fdb::core ${MUJOCO_LIBRARY} Eigen3::Eigen PkgConfig::BULLET
  PRIVATE ${OpenCV_LIBS} ${OSMESA_LIBRARY} PkgConfig::LIBAV)
target_include_directories(fdb_sim PRIVATE ${OpenCV_INCLUDE_DIRS})
target_include_directories(fdb_sim SYSTEM PUBLIC ${MUJOCO_INCLUDE_DIR})
# task specs are written with designated initializers that leave defaulted fields out on
# purpose; GCC 12 would flag every omitted field
target_compile_options(fdb_sim PRIVATE -Wno-missing-field-initializers)
# the xArm's Cartesian controller without auto-vectorization: how GCC groups its loops' products
# into vectors depends on the vector width, and with it their rounding (an AVX2 build's xArm
# rollouts differed from an AVX-512 one's; issue 21, docs/reliability.md)
set_source_files_properties(bullet/xarm.cc PROPERTIES COMPILE_OPTIONS -fno-tree-vectorize)

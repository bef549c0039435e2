# The `fdbench` Python module (issue 19; docs/python.md): pybind11 over the C++ libraries, built
# beside the executable into build/python/ (PYTHONPATH=build/python imports it) and installed
# where Debian's python3 finds it.
# Debian's interpreter (where python3-numpy lives), not one first on PATH (pyenv and the like)
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python3_FOUND)
  message(STATUS "fdbench: Python module off (pybind11-dev or python3-dev missing; scripts/install-deps.sh installs them)")
  return()
endif()

# NO_EXTRAS: no link-time optimisation over the static libraries (it only slows the link)
pybind11_add_module(fdbench_python MODULE NO_EXTRAS module.cc)
set_target_properties(fdbench_python PROPERTIES OUTPUT_NAME fdbench LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(fdbench_python PRIVATE fdb::bench)
target_include_directories(fdbench_python PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_compile_definitions(fdbench_python PRIVATE FDB_VERSION="${PROJECT_VERSION}")
add_dependencies(fdbench_python fdb_git_version)

# Debian's python3 looks in /usr/lib/python3/dist-packages for the system prefix and in
# PREFIX/lib/python3.X/dist-packages for /usr/local (and other prefixes on its path)
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_fdb_py_default lib/python3/dist-packages)
else()
  set(_fdb_py_default lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(FDB_PYTHON_INSTALL_DIR ${_fdb_py_default} CACHE STRING "where cmake --install puts the fdbench Python module (relative to the prefix)")
install(TARGETS fdbench_python LIBRARY DESTINATION ${FDB_PYTHON_INSTALL_DIR})
set(FDB_PYTHON_MODULE ON PARENT_SCOPE)
set(FDB_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)

# The Python module's tests and examples (docs/python.md), with the module from build/python and
# the executable they compare against. Present only when the module is built.
if(NOT FDB_PYTHON_MODULE)
  message(STATUS "fdbench: Python tests off (no Python module)")
  return()
endif()
set(_fdb_py_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "FDBENCH=$<TARGET_FILE:fdbench>" "FDB_ASSETS=${FDB_SOURCE_ASSETS}")
add_test(NAME python.module COMMAND ${FDB_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_module.py)
add_test(NAME python.example_numpy
  COMMAND ${FDB_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/numpy_detector.py --synthetic --check)
# the PyTorch example runs where torch imports (Debian 12 has no python3-torch); elsewhere it
# exits 77, which ctest reports as skipped, not passed
add_test(NAME python.example_torch
  COMMAND ${FDB_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/torch_detector.py --synthetic --check)
set_tests_properties(python.module python.example_numpy python.example_torch PROPERTIES ENVIRONMENT "${_fdb_py_env}" TIMEOUT 600)
set_tests_properties(python.example_torch PROPERTIES SKIP_RETURN_CODE 77)

# A separate project, built against an installed fdbench: how a robot team links the Monitor.
cmake_minimum_required(VERSION 3.20)
project(fdbench_monitor_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(fdbench REQUIRED)
add_executable(monitor_example main.cc)
target_link_libraries(monitor_example PRIVATE fdb::detector)

# A downstream project that uses an installed memtube through find_package (ctest install.package).
cmake_minimum_required(VERSION 3.22)
project(memtube_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(memtube 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE memtube::memtube_analysis memtube::memtube_io)

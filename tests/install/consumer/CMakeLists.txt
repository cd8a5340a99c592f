# A downstream project using the installed snaprom package (tests/install/find_package_integration_test.cc).
cmake_minimum_required(VERSION 3.19)
project(snaprom_consumer LANGUAGES C CXX)
find_package(snaprom REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE snaprom::snaprom)

# Standalone example: build against an installed rclrc.
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<rclrc install prefix> && cmake --build build-examples
cmake_minimum_required(VERSION 3.22)
project(rclrc_examples LANGUAGES CXX)

find_package(rclrc REQUIRED)

add_executable(panda_dynamics panda_dynamics.cpp)
target_link_libraries(panda_dynamics PRIVATE rclrc::rclrc)

add_executable(adaptive_control_loop adaptive_control_loop.cpp)
target_link_libraries(adaptive_control_loop PRIVATE rclrc::rclrc)

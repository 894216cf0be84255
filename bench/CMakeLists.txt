# rclrc_bench: one Google Benchmark binary; every bench/*.cpp is part of it (bench_main.cpp holds main).
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)

file(GLOB RCLRC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM RCLRC_BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/step_profile.cpp)  # its own main, below
# tests/test_helpers.cpp provides the random chains (chainN robots) of the scaling benchmarks.
add_executable(rclrc_bench ${RCLRC_BENCH_SOURCES} ${PROJECT_SOURCE_DIR}/tests/test_helpers.cpp)
target_include_directories(rclrc_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
target_include_directories(rclrc_bench SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(rclrc_bench PRIVATE rclrc::rclrc benchmark::benchmark ${orocos_kdl_LIBRARIES} mujoco::mujoco)
target_compile_options(rclrc_bench PRIVATE ${RCLRC_WARNINGS})
set_target_properties(rclrc_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# rclrc_step_profile: the control step in steady state (window full, no re-warming), for perf (step_profile.cpp).
add_executable(rclrc_step_profile step_profile.cpp control_record.cpp)
target_link_libraries(rclrc_step_profile PRIVATE rclrc::rclrc)
target_compile_options(rclrc_step_profile PRIVATE ${RCLRC_WARNINGS})
set_target_properties(rclrc_step_profile PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# rclrc_bench: one Google Benchmark binary; every bench/*.cpp is part of it (bench_main.cpp holds main).
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(mujoco REQUIRED)
# Debian's libmujoco-dev 2.2.2 exports /usr/include/libqhull_r/ in mujoco::mujoco although it does not ship it
# (the public headers do not need it); drop the missing directories so the target can be used.
get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mj_inc_ok)
foreach(dir ${_mj_inc})
  if(EXISTS ${dir})
    list(APPEND _mj_inc_ok ${dir})
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_inc_ok}")

file(GLOB RCLRC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(rclrc_bench ${RCLRC_BENCH_SOURCES})
target_include_directories(rclrc_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(rclrc_bench SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(rclrc_bench PRIVATE rclrc::rclrc benchmark::benchmark ${orocos_kdl_LIBRARIES} mujoco::mujoco)
target_compile_options(rclrc_bench PRIVATE ${RCLRC_WARNINGS})
set_target_properties(rclrc_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

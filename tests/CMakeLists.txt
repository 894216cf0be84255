find_package(GTest REQUIRED)
add_library(rclrc_test_helpers STATIC test_helpers.cpp)
target_link_libraries(rclrc_test_helpers PUBLIC rclrc::rclrc)
file(GLOB RCLRC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(FILTER RCLRC_TEST_SOURCES EXCLUDE REGEX "test_helpers.cpp$")
foreach(src ${RCLRC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rclrc_test_helpers GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE RCLRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()

# Install into a temporary prefix, build examples/ against it with find_package(rclrc) and run the example.
add_test(NAME install_and_example
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_and_example PROPERTIES TIMEOUT 600 LABELS install)

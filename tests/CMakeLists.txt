find_package(GTest REQUIRED)
add_library(rclrc_test_helpers STATIC test_helpers.cpp)
target_link_libraries(rclrc_test_helpers PUBLIC rclrc::rclrc)
target_compile_options(rclrc_test_helpers PRIVATE ${RCLRC_WARNINGS})
file(GLOB RCLRC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(FILTER RCLRC_TEST_SOURCES EXCLUDE REGEX "test_helpers.cpp$")
foreach(src ${RCLRC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rclrc_test_helpers GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # -Wno-null-dereference: GCC 12 reports "potential null pointer dereference" inside Eigen's assignment and
  # redux kernels on dynamic-size test expressions (maxCoeff of a VectorX difference, VectorX -> Vec3), e.g.
  # test_dynamics.cpp:45, test_base_parameters.cpp:47, test_mujoco_oracle.cpp:62 (false positives: sizes are
  # checked, the data pointers are never null). Which lines it picks shifts with inlining.
  target_compile_options(${name} PRIVATE ${RCLRC_WARNINGS} -Wno-null-dereference)
  target_compile_definitions(${name} PRIVATE RCLRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # A GTEST_SKIP (e.g. the AVX2 kernel tests on a CPU without AVX2) is reported by ctest as skipped, not passed.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endforeach()

# Independent-implementation oracles (test-only dependencies).
find_package(orocos_kdl REQUIRED)
if(TARGET test_kdl_oracle)
  target_include_directories(test_kdl_oracle SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(test_kdl_oracle PRIVATE ${orocos_kdl_LIBRARIES})
endif()
# The CLI's process helper is compiled into its test directly (the CLI is an executable, not a library).
target_sources(test_run_process PRIVATE ${PROJECT_SOURCE_DIR}/apps/run_process.cpp)
target_include_directories(test_run_process PRIVATE ${PROJECT_SOURCE_DIR}/apps)
if(TARGET test_mujoco_oracle)
  target_link_libraries(test_mujoco_oracle PRIVATE mujoco::mujoco)
endif()

# Install into a temporary prefix, build examples/ against it with find_package(rclrc) and run the example.
add_test(NAME install_and_example
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_and_example PROPERTIES TIMEOUT 600 LABELS install)

# A short run of the main job: CSV/JSON schema, figures, identity residuals.
add_test(NAME reproduce_short COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_test.py $<TARGET_FILE:rclrc_cli>)
set_tests_properties(reproduce_short PROPERTIES TIMEOUT 600)
add_test(NAME reproduce_payload COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_payload_test.py $<TARGET_FILE:rclrc_cli>)
set_tests_properties(reproduce_payload PROPERTIES TIMEOUT 600)

# `rclrc sweep` on a tiny grid: job list, table schema and values, a failing run as a row, grid errors, figure.
add_test(NAME sweep_tiny COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.py $<TARGET_FILE:rclrc_cli>)
add_test(NAME estimate_bias COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/estimate_bias_test.py
  $<TARGET_FILE:rclrc_cli> ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(sweep_tiny PROPERTIES TIMEOUT 300)

if(RCLRC_BUILD_PYTHON)  # both also check through the Python module
  # Identification from logs: on the study's own simulated log (always), and on the real Panda log (skipped by
  # ctest, exit 77, when ../shared/data/real/ or $RCLRC_REAL_LOG does not have it).
  add_test(NAME identify_sim COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/identify_sim_test.py
    $<TARGET_FILE:rclrc_cli> ${PROJECT_BINARY_DIR}/python)
  set_tests_properties(identify_sim PROPERTIES TIMEOUT 600 ENVIRONMENT "${RCLRC_PYTHON_TEST_ENV}")
  add_test(NAME identify_real COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/identify_real_test.py
    $<TARGET_FILE:rclrc_cli> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/python)
  set_tests_properties(identify_real PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 ENVIRONMENT "${RCLRC_PYTHON_TEST_ENV}")
endif()
# A short run on each built-in arm whose study is stable (see README "The study on the other arms").
add_test(NAME reproduce_iiwa14 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_arm_test.py
  $<TARGET_FILE:rclrc_cli> iiwa14 7 69)
set_tests_properties(reproduce_iiwa14 PROPERTIES TIMEOUT 600)
add_test(NAME reproduce_gen3 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_arm_test.py
  $<TARGET_FILE:rclrc_cli> gen3 7 64)
set_tests_properties(reproduce_gen3 PROPERTIES TIMEOUT 600)
# UR5e: diverged within 0.6 s with a uniform Gamma (the light wrist 3; models/ur5e.yaml).
add_test(NAME reproduce_ur5e COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_arm_test.py
  $<TARGET_FILE:rclrc_cli> ur5e 6 54)
set_tests_properties(reproduce_ur5e PROPERTIES TIMEOUT 600)
# Bad and hostile command lines (issue 13): options, outputs, exit codes, the plot child.
add_test(NAME cli_cases COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py $<TARGET_FILE:rclrc_cli>)
set_tests_properties(cli_cases PROPERTIES TIMEOUT 600)

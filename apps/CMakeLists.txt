find_package(CLI11 REQUIRED)
file(GLOB RCLRC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(rclrc_cli ${RCLRC_APP_SOURCES})
set_target_properties(rclrc_cli PROPERTIES OUTPUT_NAME rclrc)
target_link_libraries(rclrc_cli PRIVATE rclrc::rclrc CLI11::CLI11 yaml-cpp)  # yaml-cpp: sweep grid files
target_compile_options(rclrc_cli PRIVATE ${RCLRC_WARNINGS})
target_compile_definitions(rclrc_cli PRIVATE RCLRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RCLRC_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/rclrc")
find_package(Threads REQUIRED)
target_link_libraries(rclrc_cli PRIVATE Threads::Threads)
install(TARGETS rclrc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

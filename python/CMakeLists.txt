# Python module `rclrc` (pybind11). Always Debian's interpreter: the first python3 on PATH may be a pyenv build
# without numpy/PyKDL, and the extension suffix must match the interpreter that imports it.
set(RCLRC_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for and tested with")
set(PYTHON_EXECUTABLE ${RCLRC_PYTHON} CACHE FILEPATH "" FORCE)  # pybind11 classic FindPythonInterp
set(Python_EXECUTABLE ${RCLRC_PYTHON} CACHE FILEPATH "" FORCE)  # FindPython, if PYBIND11_FINDPYTHON is on
find_package(pybind11 2.10 CONFIG REQUIRED)

file(GLOB RCLRC_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no LTO (its serial-LTRANS linker warning) and no stripping; the module is thin glue.
pybind11_add_module(rclrc_py NO_EXTRAS ${RCLRC_PY_SOURCES})
set_target_properties(rclrc_py PROPERTIES OUTPUT_NAME rclrc LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(rclrc_py PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rclrc_py PRIVATE rclrc::rclrc)
target_compile_options(rclrc_py PRIVATE ${RCLRC_WARNINGS})
target_compile_definitions(rclrc_py PRIVATE RCLRC_VERSION="${PROJECT_VERSION}")

# Debian layout: /usr -> lib/python3/dist-packages, any other prefix -> lib/python3.X/dist-packages
# (both are on Debian's sys.path).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_rclrc_py_dir lib/python3/dist-packages)
else()
  set(_rclrc_py_dir lib/python${PYTHON_VERSION_MAJOR}.${PYTHON_VERSION_MINOR}/dist-packages)
endif()
set(RCLRC_PYTHON_INSTALL_DIR ${_rclrc_py_dir} CACHE STRING "Install directory of the Python module")
# Relative RUNPATH to librclrc, so the install also works under `cmake --install --prefix`.
file(RELATIVE_PATH _rclrc_py_to_lib /${RCLRC_PYTHON_INSTALL_DIR} /${CMAKE_INSTALL_LIBDIR})
set_target_properties(rclrc_py PROPERTIES INSTALL_RPATH "$ORIGIN/${_rclrc_py_to_lib}")
install(TARGETS rclrc_py LIBRARY DESTINATION ${RCLRC_PYTHON_INSTALL_DIR})

if(RCLRC_BUILD_TESTS)
  add_test(NAME python_tests COMMAND ${RCLRC_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set(_rclrc_py_env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "RCLRC_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    ${RCLRC_PYTHON_TEST_ENV})
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT "${_rclrc_py_env}")
endif()

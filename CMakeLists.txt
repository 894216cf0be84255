cmake_minimum_required(VERSION 3.22)
project(rclrc VERSION 0.1.0 LANGUAGES CXX
  DESCRIPTION "Recursive composite learning robot control (BSD-3-Clause, see LICENSE)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RCLRC_BUILD_TESTS "Build the tests" ON)
option(RCLRC_BUILD_BENCH "Build the benchmarks" ON)
option(RCLRC_BUILD_PYTHON "Build the Python module" ON)
option(RCLRC_BUILD_APPS "Build the command-line tool" ON)
# Sanitizer builds (.ci/run): runtimes to preload into Debian's uninstrumented Python for the tests that load the
# instrumented module, e.g. "/usr/lib/gcc/x86_64-linux-gnu/12/libasan.so /usr/lib/.../libubsan.so". Empty: none.
set(RCLRC_TEST_PRELOAD "" CACHE STRING "sanitizer runtimes preloaded into the Python tests")
set(RCLRC_PYTHON_TEST_ENV "")
if(RCLRC_TEST_PRELOAD)
  # The interpreter's own allocations are not ours to leak-check; everything else is reported and fatal.
  set(RCLRC_PYTHON_TEST_ENV "LD_PRELOAD=${RCLRC_TEST_PRELOAD};ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;PYTHONMALLOC=malloc")
endif()

include(GNUInstallDirs)
# Installed executables find librclrc next to them (relocatable prefix; without it bin/rclrc fails to start
# outside the system library paths).
if(NOT DEFINED CMAKE_INSTALL_RPATH)
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)

set(RCLRC_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
    -Wunused -Woverloaded-virtual -Wconversion -Wno-sign-conversion -Wdouble-promotion
    -Wformat=2 -Wimplicit-fallthrough)

# MuJoCo: the second plant (simulation/mujoco_plant), the oracle tests and the benchmarks. Debian's
# libmujoco-dev 2.2.2 exports /usr/include/libqhull_r/ in mujoco::mujoco although it does not ship it (the public
# headers do not need it): drop missing directories so the imported target can be linked.
find_package(mujoco REQUIRED)
get_target_property(_mujoco_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_inc_ok "")
foreach(dir ${_mujoco_inc})
  if(EXISTS "${dir}")
    list(APPEND _mujoco_inc_ok "${dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_inc_ok}")

file(GLOB_RECURSE RCLRC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/models/panda.yaml PANDA_YAML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/models/panda.yaml)
configure_file(cmake/panda_model_text.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/panda_model_text.hpp @ONLY)
# The other built-in robots: models/<name>.urdf and its sidecar models/<name>.yaml, compiled in.
foreach(robot ur5e iiwa14 gen3)
  string(TOUPPER ${robot} R)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/models/${robot}.urdf ${R}_URDF)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/models/${robot}.yaml ${R}_YAML)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
    ${CMAKE_CURRENT_SOURCE_DIR}/models/${robot}.urdf ${CMAKE_CURRENT_SOURCE_DIR}/models/${robot}.yaml)
endforeach()
configure_file(cmake/builtin_models_text.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_models_text.hpp @ONLY)
# A build for this machine's CPU alone (-march=native: AVX2, FMA, AVX-512 where it has them, in all code, Eigen's
# included); off by default, so that the default build runs on any x86-64. What it takes to stay sound next to
# Debian's SSE2-built KDL and PyKDL (the earlier AVX build crashed there, issue #12):
# - Eigen's static alignment stays 16 bytes (EIGEN_MAX_ALIGN_BYTES=16), the layout of fixed-size members;
# - with AVX, Eigen 3.4 allocates dynamic matrices through its own 64-byte aligned, offset-storing allocator,
#   where KDL's instantiations use malloc: inline functions are hidden (-fvisibility-inlines-hidden), so that a
#   call from rclrc's code never lands in KDL's copy of an Eigen template (its resize, say) whose allocation
#   rclrc's inline destructor would then free the other way;
# - -march=native and the alignment cap are public: a program using a native rclrc must be compiled alike (the
#   layout and the allocator of every Eigen member of rclrc's types).
option(RCLRC_NATIVE "Compile for this machine's CPU (-march=native); the binaries run only on CPUs like it" OFF)
if(RCLRC_NATIVE)
  add_compile_options(-march=native -fvisibility-inlines-hidden)
  add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)
  # GCC 12's AVX-512 headers warn about their own _mm512_undefined_pd() (GCC bug 105593, fixed in 13).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    list(APPEND RCLRC_WARNINGS -Wno-maybe-uninitialized)
  endif()
endif()
# Runtime-dispatched AVX2 + FMA kernels (src/learning/kernels.hpp): one Eigen-free file built for AVX2, chosen at
# load time when the CPU has it; the rest of the build stays baseline x86-64.
option(RCLRC_SIMD_DISPATCH "AVX2 + FMA variants of the hot learning kernels, chosen at run time" ON)
set(_rclrc_avx2_src ${CMAKE_CURRENT_SOURCE_DIR}/src/learning/kernels_avx2.cpp)
set(_rclrc_avx2_exact_src ${CMAKE_CURRENT_SOURCE_DIR}/src/learning/kernels_avx2_exact.cpp)  # filter passes, no FMA
set(_rclrc_avx512_src ${CMAKE_CURRENT_SOURCE_DIR}/src/learning/kernels_avx512.cpp)  # rank update, filter passes
set(_rclrc_aba_avx2_src ${CMAKE_CURRENT_SOURCE_DIR}/src/dynamics/aba_avx2.cpp)  # the plant's forward dynamics
set(_rclrc_products_avx2_src ${CMAKE_CURRENT_SOURCE_DIR}/src/regressors/products_avx2.cpp)  # the step's Y W, Yᵀe_s
set(_rclrc_sweep_avx2_src ${CMAKE_CURRENT_SOURCE_DIR}/src/regressors/sweep_avx2.cpp)  # the momentum sweep, unfused
if(RCLRC_SIMD_DISPATCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(${_rclrc_avx2_src} ${_rclrc_aba_avx2_src} ${_rclrc_products_avx2_src}
    PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  # -ffp-contract=off: the unfused kernels (filters' passes, mat-vec) must round as their generic loops do.
  set_source_files_properties(${_rclrc_avx2_exact_src} ${_rclrc_sweep_avx2_src}
    PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
  set_source_files_properties(${_rclrc_avx512_src} PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;-ffp-contract=off")
  set(_rclrc_avx2 ON)
else()
  list(REMOVE_ITEM RCLRC_SOURCES ${_rclrc_avx2_src} ${_rclrc_avx2_exact_src} ${_rclrc_avx512_src}
       ${_rclrc_aba_avx2_src} ${_rclrc_products_avx2_src} ${_rclrc_sweep_avx2_src})
  set(_rclrc_avx2 OFF)
endif()
# The regressors zero a few rows below each joint per column: GCC turns those short loops into memset calls
# (2–3 % of a control step), so not in this file.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/regressors/regressors.cpp
    PROPERTIES COMPILE_OPTIONS "-fno-tree-loop-distribute-patterns")
endif()
# The generic variants of the unfused kernels, unfused in the native build too (which has FMA).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/learning/kernels.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
add_library(rclrc SHARED ${RCLRC_SOURCES})
if(_rclrc_avx2)
  target_compile_definitions(rclrc PRIVATE RCLRC_AVX2_KERNELS RCLRC_AVX512_KERNELS)
  target_link_libraries(rclrc PRIVATE mvec)  # glibc's vector sin, cos, tanh (libc6), for the AVX2 plant pass
endif()
add_library(rclrc::rclrc ALIAS rclrc)
target_include_directories(rclrc PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(rclrc PUBLIC Eigen3::Eigen PRIVATE yaml-cpp ${urdfdom_LIBRARIES} Threads::Threads mujoco::mujoco)
target_include_directories(rclrc SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_features(rclrc PUBLIC cxx_std_20)
if(RCLRC_NATIVE)
  target_compile_options(rclrc PUBLIC -march=native)  # for the installed package's users too
  target_compile_definitions(rclrc PUBLIC EIGEN_MAX_ALIGN_BYTES=16)
endif()
target_compile_options(rclrc PRIVATE ${RCLRC_WARNINGS})
target_compile_definitions(rclrc PRIVATE RCLRC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
set_target_properties(rclrc PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

if(RCLRC_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(RCLRC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RCLRC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(RCLRC_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# Install: headers, library, exported package (find_package(rclrc) -> rclrc::rclrc), models.
install(DIRECTORY include/rclrc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES models/panda.yaml models/ur5e.urdf models/ur5e.yaml models/iiwa14.urdf models/iiwa14.yaml
  models/gen3.urdf models/gen3.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/rclrc/models)
# BSD-3-Clause: the license travels with every install (share/doc/rclrc/LICENSE).
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(PROGRAMS scripts/plot_study.py scripts/plot_identify.py scripts/plot_sweep.py DESTINATION ${CMAKE_INSTALL_DATADIR}/rclrc)
install(FILES scripts/plot_gate.py DESTINATION ${CMAKE_INSTALL_DATADIR}/rclrc)  # imported by the two above
install(TARGETS rclrc EXPORT rclrcTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT rclrcTargets NAMESPACE rclrc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rclrc)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/rclrcConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/rclrcConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rclrc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rclrcConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rclrcConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/rclrcConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rclrc)

# gripd: joint UKF estimator of sideslip, lateral tyre forces and road friction
# for Linux gateway ECUs, with its simulator and tests.
cmake_minimum_required(VERSION 3.18)
project(gripd VERSION 0.1.0 DESCRIPTION "Sideslip, tyre force and friction estimator" LANGUAGES C)

include(GNUInstallDirs)

set(GRIPD_REAL "double" CACHE STRING "Scalar type of the estimator core: double or float")
set_property(CACHE GRIPD_REAL PROPERTY STRINGS double float)
option(GRIPD_WERROR "Treat compiler warnings as errors" OFF)
option(GRIPD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRIPD_FUZZ "Build the libFuzzer targets of tests/tools/fuzz (clang, with GRIPD_SANITIZE)" OFF)
option(GRIPD_BUILD_TESTS "Build the test suite" ON)
set(GRIPD_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "The shared/ folder beside the clone (real-car data used by the tests)")
set(GRIPD_PYTHON "" CACHE FILEPATH "Python interpreter with cantools, for the cross-check tests")

if(NOT GRIPD_REAL STREQUAL "double" AND NOT GRIPD_REAL STREQUAL "float")
  message(FATAL_ERROR "GRIPD_REAL must be double or float, not '${GRIPD_REAL}'")
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(cmake/GripdWarnings.cmake)

add_subdirectory(src)
add_subdirectory(sim)
include(cmake/GripdInstall.cmake)

if(GRIPD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

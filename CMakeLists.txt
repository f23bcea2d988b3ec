cmake_minimum_required(VERSION 3.25)
project(softpinch VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Stability analysis and parameter study of 3-D pinching by two soft-tipped fingers")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SOFTPINCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SOFTPINCH_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer on everything built here; any finding aborts
# (CI: .ci/run, with the suppressions of cmake/sanitizers/).
option(SOFTPINCH_SANITIZE "Build with -fsanitize=address,undefined -fno-sanitize-recover=all" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(NOT CMAKE_BUILD_TYPE MATCHES "Release|RelWithDebInfo")
  message(WARNING "softpinch: CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}'; the simulator and benchmarks are "
                  "meant to be built optimised (Release).")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

include(GNUInstallDirs)
add_compile_options(-Wall -Wextra -Wpedantic)
if(SOFTPINCH_SANITIZE)
  set(SOFTPINCH_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${SOFTPINCH_SANITIZE_FLAGS})
  add_link_options(${SOFTPINCH_SANITIZE_FLAGS})
endif()

include(cmake/softpinchPython.cmake)   # SOFTPINCH_WITH_PYTHON, before the libraries (PIC)
include(cmake/softpinchLibrary.cmake)  # softpinch_add_library: one layer's target
add_subdirectory(src)
add_subdirectory(analysis)
add_subdirectory(io)
add_subdirectory(studies)
add_subdirectory(app)
if(SOFTPINCH_PYTHON)
  add_subdirectory(python)
endif()

if(SOFTPINCH_BUILD_TESTS)
  # A default time limit per test that `ctest --timeout N` replaces (a TIMEOUT test
  # property would take precedence over the command line).
  set(DART_TESTING_TIMEOUT 300 CACHE STRING "Default time limit of one test [s]")
  include(CTest)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SOFTPINCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

include(CMakePackageConfigHelpers)
include(cmake/softpinchDependencies.cmake)  # SOFTPINCH_FIND_DEPENDENCIES for the config file
install(EXPORT softpinchTargets NAMESPACE softpinch:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/softpinch)
configure_package_config_file(cmake/softpinchConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/softpinchConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/softpinch)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/softpinchConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/softpinchConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/softpinchConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/softpinch)

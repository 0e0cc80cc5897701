cmake_minimum_required(VERSION 3.25)

# The version lives in one place, framework/include/imrl/version.hpp; read it from there.
file(STRINGS framework/include/imrl/version.hpp imrl_version_lines REGEX "#define IMRL_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(line IN LISTS imrl_version_lines)
  string(REGEX MATCH "IMRL_VERSION_([A-Z]+) ([0-9]+)" _ "${line}")
  set(imrl_version_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
endforeach()
project(imrl VERSION ${imrl_version_MAJOR}.${imrl_version_MINOR}.${imrl_version_PATCH}
        DESCRIPTION "Plugin framework for intrinsically motivated reinforcement learning"
        LANGUAGES CXX)

option(IMRL_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(IMRL_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(IMRL_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# The host, libimrl, the registry and the conformance suite compile as unity builds: a few combined
# sources each, which parse the headers and instantiate the templates that their files share
# (nlohmann::json, fmt, CLI11) once instead of once per file. OFF compiles each file on its own,
# which is what shows a file that misses an #include.
option(IMRL_UNITY_BUILD "Compile the host and its libraries as unity builds" ON)
set(IMRL_UNITY_BATCH 0 CACHE STRING "Files per combined source of a unity build (0: all of a target's)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
# The host finds its plugins at <bin>/../${IMRL_PLUGIN_RELDIR}, in the build tree and when installed.
set(IMRL_PLUGIN_RELDIR ${CMAKE_INSTALL_LIBDIR}/imrl/plugins)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(IMRL_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/${IMRL_PLUGIN_RELDIR})

add_library(imrl_warnings INTERFACE)
# The SDK's structs grow trailing fields with defaults in minor ABI versions (observation::active in
# 1.1), so that `observation{state, features}` keeps compiling; -Wextra's missing-field-initializers
# would turn every such addition into a break of the plugins that build with warnings as errors.
target_compile_options(imrl_warnings INTERFACE -Wall -Wextra -Wshadow -Wnon-virtual-dtor
                       -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
                       -Wno-missing-field-initializers
                       $<$<BOOL:${IMRL_WARNINGS_AS_ERRORS}>:-Werror>)

# Code off the agent loop's path (the host's commands, manifests, loading, result files, the
# registry, the conformance suite) compiles with -O1 in the optimised builds: in about two thirds of
# the time that -O3 takes, and it runs as fast as it needs to. The agent loop (libimrl's runner and
# signal combination, the plugins) keeps the build type's optimisation.
set(imrl_off_loop_options $<$<CONFIG:Release,RelWithDebInfo>:-O1>)

find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
# Python and pybind11, for the `imrl` Python package (python/) and imrl/python-v1, a motivation
# signal written in Python: both are built when both are found. Debian's interpreter is the
# project's Python; another python3 first on PATH would give CMake another one's headers.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.11 COMPONENTS Interpreter Development.Module Development.Embed)
if(Python_FOUND)
  find_package(pybind11 2.10 CONFIG)
endif()
if(Python_FOUND AND pybind11_FOUND)
  set(IMRL_WITH_PYTHON ON)
else()
  set(IMRL_WITH_PYTHON OFF)
  message(STATUS "imrl: no Python with pybind11 (Debian: python3-dev pybind11-dev): the Python package and "
                 "imrl/python-v1 are not built")
endif()

include(cmake/ImrlPlugin.cmake)

if(IMRL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(framework)
add_subdirectory(registry)
# The conformance suite is a library under tests/ that the host's `imrl check` links.
add_subdirectory(tests/conformance)
# The host before the plugins, whose builds run it: Ninja starts the work it can do in the order
# it is declared, so the host's compiling, the long pole of a build, begins early.
add_subdirectory(host)
add_subdirectory(plugins)
if(IMRL_WITH_PYTHON)
  add_subdirectory(python)
endif()

# `cmake --build <build> --target paper` builds what the paper's experiment (manifests/playworld.json)
# runs, and only that: the host, the plugins the manifest names and the figure scripts. This is what
# scripts/quickstart.sh paper builds; a later plain `cmake --build` builds the rest.
add_custom_target(paper)
add_dependencies(paper imrl imrl_playworld imrl_options imrl_salient_novelty imrl_plot_script imrl_compare_script)
if(IMRL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(IMRL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The CMake package: the SDK headers, imrl::sdk and imrl_add_plugin() for out-of-tree plugins, the
# host (imrl::imrl) and the conformance suite (imrl::conformance) with the libraries it needs.
include(CMakePackageConfigHelpers)
install(TARGETS imrl_sdk imrl_nn EXPORT imrl-targets)
if(TARGET imrl_conformance)
  set(IMRL_PACKAGE_NEEDS_GTEST ON)
else()
  set(IMRL_PACKAGE_NEEDS_GTEST OFF)
endif()
install(EXPORT imrl-targets NAMESPACE imrl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imrl)
configure_package_config_file(cmake/imrl-config.cmake.in ${PROJECT_BINARY_DIR}/imrl-config.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imrl)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/imrl-config-version.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/imrl-config.cmake ${PROJECT_BINARY_DIR}/imrl-config-version.cmake
              cmake/ImrlPlugin.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imrl)

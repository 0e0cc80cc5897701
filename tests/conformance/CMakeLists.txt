# The conformance suite: the checks every plugin must pass, as a library that the host's
# `imrl check` and plugin authors' own GoogleTest programs both use.
#   imrl_conformance_suite  (imrl::conformance_suite) the checks and the child processes that run
#                           them; what the host links
#   imrl_conformance        (imrl::conformance) the same checks as GoogleTest tests
# Both install with the CMake package, with the runtime and registry they need.
file(GLOB conformance_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM conformance_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/gtest.cpp)
add_library(imrl_conformance_suite STATIC ${conformance_sources})
add_library(imrl::conformance_suite ALIAS imrl_conformance_suite)
set_target_properties(imrl_conformance_suite PROPERTIES EXPORT_NAME conformance_suite)
set_target_properties(imrl_conformance_suite PROPERTIES UNITY_BUILD ${IMRL_UNITY_BUILD}
                      UNITY_BUILD_BATCH_SIZE ${IMRL_UNITY_BATCH})
target_compile_options(imrl_conformance_suite PRIVATE ${imrl_off_loop_options})
target_include_directories(imrl_conformance_suite
                           PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(imrl_conformance_suite PUBLIC imrl::registry imrl::runtime
                      PRIVATE fmt::fmt Threads::Threads ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:imrl_warnings>)
install(TARGETS imrl_conformance_suite EXPORT imrl-targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/imrl/conformance/suite.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/imrl/conformance)

if(NOT TARGET GTest::gtest)
  find_package(GTest QUIET)
endif()
if(TARGET GTest::gtest)
  add_library(imrl_conformance STATIC src/gtest.cpp)
  add_library(imrl::conformance ALIAS imrl_conformance)
  set_target_properties(imrl_conformance PROPERTIES EXPORT_NAME conformance)
  target_link_libraries(imrl_conformance PUBLIC imrl_conformance_suite GTest::gtest
                        PRIVATE imrl::registry fmt::fmt $<BUILD_INTERFACE:imrl_warnings>)
  # Where register_tests() looks for the environments of the learner checks by default: the
  # plugin folder of the build tree, or of the installation the program is built against.
  target_compile_definitions(imrl_conformance INTERFACE
      $<BUILD_INTERFACE:IMRL_BUILTIN_PLUGIN_DIR="${IMRL_PLUGIN_OUTPUT_DIR}">
      $<INSTALL_INTERFACE:IMRL_BUILTIN_PLUGIN_DIR="$<INSTALL_PREFIX>/${IMRL_PLUGIN_RELDIR}">)
  install(TARGETS imrl_conformance EXPORT imrl-targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES include/imrl/conformance/gtest.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/imrl/conformance)
endif()

if(IMRL_BUILD_TESTS)
  add_subdirectory(tests)
endif()

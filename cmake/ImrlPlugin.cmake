# imrl_add_plugin(NAME <name> KIND environment|learner|motivation|representation
#                 ENTRY <file> [SOURCES <file>...] [TESTS <file>...] [LIBRARIES <target>...]
#                 [CONFORMANCE <file>...] [CHECK_PARAMS <json>])
#
# Builds a plugin the way the host expects it:
#   imrl_<name>_impl  a static library of SOURCES (when given), which unit tests and static builds link;
#   imrl_<name>       the MODULE library (ENTRY + the static library): hidden visibility, so the
#                     IMRL_PLUGIN entry alias is its only exported symbol, and no undefined symbols;
#                     once linked, the host checks its descriptor (the plugin.* and params.defaults
#                     checks of the conformance suite, and that it declares KIND), and a plugin that
#                     fails them fails its build.
# TESTS, when given and tests are on, become one GoogleTest executable linked to the static library.
# A plugin small enough to live in its ENTRY file alone needs no SOURCES.
# When tests are on, the plugin's conformance test <name>.conformance is registered with CTest:
# CONFORMANCE, when given, is a GoogleTest program linked with imrl::conformance, which sees the
# plugin library's path as IMRL_PLUGIN_FILE (see imrl/conformance/gtest.hpp); without it, the test
# runs `imrl check` on the plugin library, with CHECK_PARAMS (a JSON object) as its --params when
# the defaults alone cannot make an object (a parameter that names a file, say), and with
# IMRL_CHECK_TIMEOUT (seconds, when set) as each check's time limit instead of its 10 s.
include_guard(GLOBAL)

# GCC marks some libstdc++ template statics (e.g. std::to_string's digit table) STB_GNU_UNIQUE,
# and glibc never unloads a library holding one: without this a plugin stays mapped for the
# life of the process, whatever its objects' lifetimes.
set(imrl_plugin_compile_options $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)

function(imrl_add_plugin)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "NAME;KIND;ENTRY;CHECK_PARAMS" "SOURCES;TESTS;LIBRARIES;CONFORMANCE")
  if(NOT arg_NAME OR NOT arg_ENTRY)
    message(FATAL_ERROR "imrl_add_plugin: NAME and ENTRY are required")
  endif()
  if(NOT arg_KIND MATCHES "^(environment|learner|motivation|representation)$")
    message(FATAL_ERROR "imrl_add_plugin(${arg_NAME}): KIND must be environment, learner, motivation or representation, not '${arg_KIND}'")
  endif()

  set(module imrl_${arg_NAME})
  add_library(${module} MODULE ${arg_ENTRY})
  if(arg_SOURCES)
    set(impl imrl_${arg_NAME}_impl)
    add_library(${impl} STATIC ${arg_SOURCES})
    target_link_libraries(${impl} PUBLIC imrl::sdk ${arg_LIBRARIES})
    target_include_directories(${impl} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    set_target_properties(${impl} PROPERTIES POSITION_INDEPENDENT_CODE ON
                          CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
    if(TARGET imrl_warnings)
      target_link_libraries(${impl} PRIVATE imrl_warnings)
    endif()
    target_compile_options(${impl} PRIVATE ${imrl_plugin_compile_options})
  else()
    set(impl imrl::sdk ${arg_LIBRARIES})
  endif()
  target_link_libraries(${module} PRIVATE ${impl})
  target_compile_options(${module} PRIVATE ${imrl_plugin_compile_options})
  set_target_properties(${module} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
                        VISIBILITY_INLINES_HIDDEN ON)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    target_link_options(${module} PRIVATE -Wl,--no-undefined)
    # libstdc++ declares namespace std with default visibility, so its inline template statics and
    # type_infos stay exported despite hidden visibility; a version script makes the entry the
    # only exported symbol for certain.
    set(exports ${CMAKE_BINARY_DIR}/imrl-plugin-exports.map)
    file(CONFIGURE OUTPUT ${exports} CONTENT "{\n  global: imrl_plugin_entry;\n  local: *;\n};\n")
    target_link_options(${module} PRIVATE -Wl,--version-script=${exports})
    set_property(TARGET ${module} APPEND PROPERTY LINK_DEPENDS ${exports})
  endif()
  if(TARGET imrl_warnings)
    target_link_libraries(${module} PRIVATE imrl_warnings)
  endif()
  if(DEFINED IMRL_PLUGIN_OUTPUT_DIR)
    set_target_properties(${module} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IMRL_PLUGIN_OUTPUT_DIR})
    install(TARGETS ${module} LIBRARY DESTINATION ${IMRL_PLUGIN_RELDIR})
    set_property(GLOBAL APPEND PROPERTY IMRL_IN_TREE_PLUGINS ${module})
  endif()
  # The host that checks the plugin: this tree's, or the installed package's.
  if(DEFINED IMRL_PLUGIN_OUTPUT_DIR)
    set(host imrl)
  elseif(TARGET imrl::imrl)
    set(host imrl::imrl)
  else()
    set(host "")
  endif()
  if(host)
    # The descriptor is checked as soon as the library is built: one the host would refuse, or a
    # malformed one, fails the build with the reason.
    add_custom_command(TARGET ${module} POST_BUILD
                       COMMAND ${host} check --quiet --kind ${arg_KIND} --only plugin.load --only plugin.descriptor
                               --only plugin.id --only params.defaults $<TARGET_FILE:${module}>
                       VERBATIM)
  endif()

  if(arg_TESTS AND (NOT DEFINED IMRL_BUILD_TESTS OR IMRL_BUILD_TESTS))
    find_package(GTest REQUIRED)
    include(GoogleTest)
    add_executable(${module}_tests ${arg_TESTS})
    target_link_libraries(${module}_tests PRIVATE ${impl} GTest::gtest GTest::gtest_main)
    if(TARGET imrl_warnings)
      target_link_libraries(${module}_tests PRIVATE imrl_warnings)
    endif()
    gtest_discover_tests(${module}_tests TEST_PREFIX "${arg_NAME}." DISCOVERY_TIMEOUT 60)
  endif()

  if(NOT DEFINED IMRL_BUILD_TESTS OR IMRL_BUILD_TESTS)
    if(arg_CONFORMANCE)
      find_package(GTest REQUIRED)
      add_executable(${module}_conformance ${arg_CONFORMANCE})
      target_link_libraries(${module}_conformance PRIVATE imrl::conformance)
      target_compile_definitions(${module}_conformance PRIVATE IMRL_PLUGIN_FILE="$<TARGET_FILE:${module}>")
      add_dependencies(${module}_conformance ${module})
      add_test(NAME ${arg_NAME}.conformance COMMAND ${module}_conformance)
    elseif(host)
      set(check_params)
      if(arg_CHECK_PARAMS)
        set(check_params --params ${arg_CHECK_PARAMS})
      endif()
      # A sanitizer build runs the checks several times slower than the 10 s each is given.
      if(IMRL_CHECK_TIMEOUT)
        list(APPEND check_params --timeout ${IMRL_CHECK_TIMEOUT})
      endif()
      add_test(NAME ${arg_NAME}.conformance COMMAND ${host} check ${check_params} $<TARGET_FILE:${module}>)
    endif()
    if(DEFINED IMRL_PLUGIN_OUTPUT_DIR AND TEST ${arg_NAME}.conformance)
      # In the tree, learners are checked with the environments built here, and nothing else.
      set_tests_properties(${arg_NAME}.conformance PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=")
    endif()
  endif()
endfunction()

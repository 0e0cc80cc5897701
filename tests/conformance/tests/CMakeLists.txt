# The suite's own tests. Fixture plugins, good ones and ones broken on purpose, are built as
# MODULE libraries the way imrl_add_plugin builds a plugin; each broken one must fail exactly the
# check it breaks, with the message that says why.
set(fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
# The search path of the learner.environments tests: two good worlds and nothing else.
set(worlds_dir ${CMAKE_CURRENT_BINARY_DIR}/worlds)

file(GLOB fixture_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/*.cpp)
# The version script imrl_add_plugin links with, which exports the entry alone.
set(exports ${CMAKE_BINARY_DIR}/imrl-plugin-exports.map)
file(CONFIGURE OUTPUT ${exports} CONTENT "{\n  global: imrl_plugin_entry;\n  local: *;\n};\n")
set(fixture_targets)
foreach(source IN LISTS fixture_sources)
  get_filename_component(name ${source} NAME_WE)
  set(target conformance_fixture_${name})
  add_library(${target} MODULE ${source})
  target_link_libraries(${target} PRIVATE imrl::sdk imrl_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${CMAKE_CURRENT_SOURCE_DIR}/../src)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${name} LIBRARY_OUTPUT_DIRECTORY ${fixture_dir}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
  target_link_options(${target} PRIVATE -Wl,--no-undefined)
  if(NOT name STREQUAL "visible_world")
    target_link_options(${target} PRIVATE -Wl,--version-script=${exports})
  endif()
  list(APPEND fixture_targets ${target})
endforeach()
# visible_world is broken by how it is built: default visibility, and no version script.
set_target_properties(conformance_fixture_visible_world PROPERTIES CXX_VISIBILITY_PRESET default
                      VISIBILITY_INLINES_HIDDEN OFF)
foreach(name good_world wide_world)
  add_custom_command(TARGET conformance_fixture_${name} POST_BUILD
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${worlds_dir}
                     COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:conformance_fixture_${name}> ${worlds_dir}
                     VERBATIM)
endforeach()

add_executable(conformance_tests suite_test.cpp check_command_test.cpp isolation_test.cpp)
target_link_libraries(conformance_tests PRIVATE imrl::conformance_suite GTest::gtest GTest::gtest_main imrl_warnings)
target_include_directories(conformance_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
target_compile_definitions(conformance_tests PRIVATE FIXTURE_DIR="${fixture_dir}" WORLDS_DIR="${worlds_dir}"
                           IMRL_HOST="$<TARGET_FILE:imrl>")
add_dependencies(conformance_tests ${fixture_targets} imrl)
gtest_discover_tests(conformance_tests TEST_PREFIX "conformance." DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=")

# The GoogleTest adapter, as a plugin's own conformance program uses it: on a good plugin every
# test passes; on a broken one exactly the broken check's test fails, with the suite's message.
add_executable(conformance_gtest_program gtest_program.cpp)
target_link_libraries(conformance_gtest_program PRIVATE imrl::conformance imrl_warnings)
add_dependencies(conformance_gtest_program ${fixture_targets})
add_test(NAME conformance.gtest_adapter_good COMMAND conformance_gtest_program ${fixture_dir}/good_signal.so)
add_test(NAME conformance.gtest_adapter_broken COMMAND conformance_gtest_program ${fixture_dir}/infinite_signal.so)
set_tests_properties(conformance.gtest_adapter_broken PROPERTIES
                     PASS_REGULAR_EXPRESSION "expected: a finite reward for every transition.*\\[  FAILED  \\] conformance\\.motivation_finite[^\n]*\n+ 1 FAILED TEST")
